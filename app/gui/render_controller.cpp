#include "app/gui/render_controller.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#include "app/gui/background_job.h"
#include "core/base/error.h"
#include "core/render/tracer.h"
#include "eval/budget.h"
#include "eval/format.h"

namespace specula::gui {

namespace {

int ceilDiv(int a, int b) {
    return (a + b - 1) / b;
}

}  // namespace

const char* toString(RenderState s) {
    switch (s) {
        case RenderState::Idle:
            return "idle";
        case RenderState::Building:
            return "building BVH";
        case RenderState::Rendering:
            return "rendering";
        case RenderState::Done:
            return "done";
        case RenderState::Cancelled:
            return "cancelled";
        case RenderState::Failed:
            return "failed";
    }
    return "?";
}

RenderController::RenderController() {
    m_thread = std::thread([this] { threadMain(); });
}

RenderController::~RenderController() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_quit = true;
        m_cancel = true;
    }
    m_wake.notify_all();
    m_thread.join();
    // The pool's workers end here, on the UI thread; the retired lists and
    // the accelerator are released as members go.
    m_pool.reset();
}

uint64_t RenderController::submit(RenderJob job) {
    auto shared = std::make_shared<const RenderJob>(std::move(job));
    std::shared_ptr<const RenderJob> replaced;
    uint64_t id;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        replaced = std::move(m_pending);  // a job that never started; released below, on this thread
        m_pending = shared;
        id = m_pendingId = m_nextId++;
        m_cancel = true;
    }
    m_wake.notify_all();
    return id;
}

void RenderController::cancel() {
    std::shared_ptr<const RenderJob> replaced;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        replaced = std::move(m_pending);
        m_cancel = true;
    }
    m_wake.notify_all();
}

bool imageDelivered(const RenderProgress& p, uint64_t job, bool tilesWaiting) {
    if (p.job != job || tilesWaiting) return false;
    if (p.state == RenderState::Done || p.state == RenderState::Cancelled || p.state == RenderState::Failed)
        return true;
    return p.state == RenderState::Rendering && p.passScale == 1 && p.tilesTotal > 0 && p.tilesDone >= p.tilesTotal;
}

RenderProgress RenderController::progressLocked() const {
    RenderProgress p = m_progress;
    p.tilesDone = m_tilesDone.load();
    return p;
}

RenderProgress RenderController::progress() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return progressLocked();
}

bool RenderController::busy() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_running || m_pending;
}

bool RenderController::waitIdle(double timeoutSeconds) const {
    std::unique_lock<std::mutex> lock(m_mutex);
    return m_idle.wait_for(lock, std::chrono::duration<double>(timeoutSeconds),
                           [&] { return !m_running && !m_pending; });
}

std::vector<PassReport> RenderController::takeReports() {
    std::lock_guard<std::mutex> lock(m_mutex);
    std::vector<PassReport> r;
    r.swap(m_reports);
    return r;
}

bool RenderController::takeDirty(Image& image, std::vector<TileRect>& rects, RenderProgress* progress) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (progress) *progress = progressLocked();
    if (m_resized || image.width != m_image.width || image.height != m_image.height) {
        image = m_image;
        rects.push_back({0, 0, m_image.width, m_image.height});
        m_resized = false;
        m_dirty.clear();
        return true;
    }
    if (m_dirty.empty()) return false;
    for (const TileRect& t : m_dirty) {
        for (int y = t.y0; y < t.y1; ++y)
            std::copy(&m_image.at(t.x0, y), &m_image.at(t.x0, y) + (t.x1 - t.x0), &image.at(t.x0, y));
        rects.push_back(t);
    }
    m_dirty.clear();
    return true;
}

AccelSnapshot RenderController::snapshot() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return {m_accel, m_accelScene, m_accelGeneration, m_accelKind};
}

void RenderController::releaseRetired() {
    std::vector<std::shared_ptr<const RenderJob>> jobs;
    std::vector<std::shared_ptr<const Accelerator>> accels;
    std::vector<std::shared_ptr<const RenderScene>> scenes;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        jobs.swap(m_retiredJobs);
        accels.swap(m_retiredAccels);
        scenes.swap(m_retiredScenes);
    }
    // Accelerators first: the OSG ones restore the graph of their scene.
    accels.clear();
    scenes.clear();
    jobs.clear();
}

void RenderController::threadMain() {
    lowerWorkerPriority();
    setFlushDenormals();
    for (;;) {
        std::shared_ptr<const RenderJob> job;
        uint64_t id = 0;
        {
            std::unique_lock<std::mutex> lock(m_mutex);
            m_wake.wait(lock, [&] { return m_quit || m_pending; });
            if (m_quit) break;
            job = std::move(m_pending);
            id = m_pendingId;
            // Cleared under the lock that submit() sets it under: a submit
            // after this point cancels the job taken here.
            m_cancel = false;
            m_running = true;
            m_progress = RenderProgress{};
            m_progress.job = id;
            m_progress.state = RenderState::Building;
            m_progress.startTime = nowSeconds();
            m_tilesDone = 0;
        }
        run(job, id);
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_retiredJobs.push_back(std::move(job));
            m_running = false;
        }
        m_idle.notify_all();
    }
    std::lock_guard<std::mutex> lock(m_mutex);
    m_running = false;
    m_idle.notify_all();
}

bool RenderController::ensureAccelerator(const RenderJob& job, const std::shared_ptr<const RenderJob>& owner,
                                         bool& reused, double& buildSeconds, std::string& error) {
    // Embree copies the vertices and indices into its own buffers, so its
    // BVH does not depend on the RenderScene object it was built from: any
    // later extraction with the same geometry can trace with it. The OSG
    // accelerators trace the graph of their own scene; they are rebuilt.
    AccelKind kind = job.settings.accel;
    if (m_accel && kind == AccelKind::Embree && m_accelKind == kind && m_accelGeneration == job.geometryGeneration) {
        reused = true;
        buildSeconds = 0;
        return true;
    }
    reused = false;
    double t0 = nowSeconds();
    std::shared_ptr<const Accelerator> accel;
    try {
        // Only instance transforms moved: a new top level over the bottom
        // levels of the BVH in use, which stays valid for whoever traces it.
        if (m_accel && kind == AccelKind::Embree && m_accelKind == kind &&
            m_accelBottomGeneration == job.bottomLevelGeneration)
            accel = withMovedInstances(*m_accel, *job.scene);
        if (!accel) accel = createAccelerator(kind, *job.scene, job.graph.get());
    } catch (const std::exception& e) {
        error = e.what();
        return false;
    }
    buildSeconds = nowSeconds() - t0;
    ++m_builds;
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_accel) m_retiredAccels.push_back(std::move(m_accel));
    if (m_accelScene) m_retiredScenes.push_back(std::move(m_accelScene));
    m_accel = std::move(accel);
    // Embree needs nothing of the scene after the build; the OSG
    // accelerators trace its graph, so it stays alive with them.
    m_accelScene = kind == AccelKind::Embree ? nullptr : owner->scene;
    m_accelGeneration = job.geometryGeneration;
    m_accelBottomGeneration = job.bottomLevelGeneration;
    m_accelKind = kind;
    return true;
}

void RenderController::resizeImage(int w, int h) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_image.width == w && m_image.height == h) return;
    m_image = Image(w, h);
    m_dirty.clear();
    m_resized = true;
}

void RenderController::copyTile(const Image& pass, const TileRect& t, int scale) {
    std::lock_guard<std::mutex> lock(m_mutex);
    TileRect d{t.x0 * scale, t.y0 * scale, std::min(t.x1 * scale, m_image.width),
               std::min(t.y1 * scale, m_image.height)};
    if (d.x0 >= d.x1 || d.y0 >= d.y1) return;
    for (int y = d.y0; y < d.y1; ++y)
        for (int x = d.x0; x < d.x1; ++x) m_image.at(x, y) = pass.at(x / scale, y / scale);
    // A UI that does not poll (tests, a minimised window) must not grow the
    // list without bound: past a few thousand rectangles, mark everything.
    if (m_dirty.size() > 4096) {
        m_dirty.clear();
        m_dirty.push_back({0, 0, m_image.width, m_image.height});
    } else if (!(m_dirty.size() == 1 && m_dirty[0].x1 - m_dirty[0].x0 == m_image.width &&
                 m_dirty[0].y1 - m_dirty[0].y0 == m_image.height)) {
        m_dirty.push_back(d);
    }
}

void RenderController::finish(uint64_t id, RenderState state, const std::string& error) {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_progress.state = state;
    m_progress.error = error;
    m_progress.finishTime = nowSeconds();
}

void RenderController::run(const std::shared_ptr<const RenderJob>& owner, uint64_t id) {
    const RenderJob& job = *owner;
    RenderSettings full = job.settings;
    if (!m_pool ||
        (full.threads > 0 ? m_pool->size() != full.threads : m_pool->size() != ThreadPool::hardwareThreads()))
        m_pool = std::make_unique<ThreadPool>(full.threads);

    bool reused = false;
    double buildSeconds = 0;
    std::string error;
    if (!ensureAccelerator(job, owner, reused, buildSeconds, error)) {
        PassReport r;
        r.job = id;
        r.sceneName = job.sceneName;
        r.reason = job.reason;
        r.settings = full;
        r.error = error;
        r.editTime = job.editTime;
        r.finishTime = nowSeconds();
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_reports.push_back(r);
        }
        finish(id, RenderState::Failed, error);
        if (m_wakeUi) m_wakeUi();
        return;
    }
    std::shared_ptr<const Accelerator> accel;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        accel = m_accel;
        m_progress.accelReused = reused;
        m_progress.state = RenderState::Rendering;
    }
    resizeImage(full.width, full.height);

    double deadline = 0;  // nowSeconds() when the budget is spent; 0: no budget
    if (job.budgetMs > 0) {
        // The calibration is cached per scene and settings: after the first
        // render of a scene it is a file read.
        try {
            // The preview below is part of the budget: its time is in the prediction.
            BudgetResult b =
                chooseForBudget(*job.scene, *accel, full, *m_pool, job.budgetMs, budgetCacheDir(), kLowResScale);
            full = b.settings;
            std::lock_guard<std::mutex> lock(m_mutex);
            m_progress.budget = candidateText(b.chosen) + ", predicted " + text::fmt("%.1f", b.predictedMs) +
                                " ms, RMSE " + text::fmt("%.4f", b.predictedError) +
                                (b.choice.fits ? std::string() : " (" + b.choice.warning + ")");
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_progress.budget = std::string("calibration failed, rendering as set: ") + e.what();
        }
        deadline = nowSeconds() + job.budgetMs * 1e-3;
    }
    std::vector<int> scales;
    // A budget job always starts with the preview, so stopping leaves a whole image.
    if ((job.lowResFirst || deadline > 0) && std::min(full.width, full.height) >= 2 * kLowResScale)
        scales.push_back(kLowResScale);
    scales.push_back(1);
    bool first = true, allDone = false, budgetStopped = false;
    for (int scale : scales) {
        if (m_cancel) break;
        RenderSettings s = full;
        s.width = ceilDiv(full.width, scale);
        s.height = ceilDiv(full.height, scale);
        // The low-resolution pass sees the same camera: PinholeCamera keeps
        // the field of view and the aspect (up to the rounding of the size).
        Tracer tracer(*job.scene, *accel, s);
        Image pass(s.width, s.height);
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_progress.passScale = scale;
            m_progress.tilesTotal = centreFirstTiles(s.width, s.height, s.tileSize).size();
            m_tilesDone = 0;
        }
        RenderControl control;
        control.cancel = &m_cancel;
        // Every pass after the first stops at the budget (checked as each tile ends).
        std::atomic<bool> stop{false};
        const bool budgeted = deadline > 0 && !first;
        if (budgeted) control.cancel = &stop;
        control.onTile = [&](const TileRect& t, int) {
            copyTile(pass, t, scale);
            ++m_tilesDone;
            if (budgeted && (m_cancel.load() || nowSeconds() > deadline)) stop = true;
        };
        if (budgeted && nowSeconds() > deadline) stop = true;
        RayCounts rays;
        double t0 = nowSeconds();
        bool completed = renderImage(tracer, *m_pool, s.tileSize, pass, rays, control);
        double t1 = nowSeconds();

        PassReport r;
        r.job = id;
        r.sceneName = job.sceneName;
        r.reason = job.reason;
        r.settings = s;
        r.threads = m_pool->size();
        r.passScale = scale;
        r.completed = completed;
        r.accelReused = reused;
        if (first) {
            r.times = job.times;
            r.times.build = buildSeconds;
            if (!reused) r.built = accel->buildCounts();
        }
        r.times.render = t1 - t0;
        r.rays = rays;
        r.editTime = job.editTime;
        r.finishTime = t1;
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            r.memory = measureMemory(*job.scene, *accel, imageBytes(pass) + imageBytes(m_image));
        }
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_reports.push_back(r);
        }
        if (m_wakeUi) m_wakeUi();
        first = false;
        if (!completed) {
            budgetStopped = budgeted && !m_cancel.load();
            break;
        }
        allDone = scale == 1;
    }
    accel.reset();  // m_accel still holds it: never the last reference here
    if (budgetStopped) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_progress.budgetStopped = true;
    }
    finish(id, allDone || budgetStopped ? RenderState::Done : RenderState::Cancelled, "");
}

}  // namespace specula::gui
