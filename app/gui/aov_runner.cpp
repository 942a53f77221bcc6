#include "app/gui/aov_runner.h"

#include "core/base/thread_pool.h"
#include "core/render/renderer.h"

namespace specula::gui {

AovRunner::~AovRunner() {
    reset();
}

void AovRunner::reset() {
    m_worker.cancel();
    m_worker.join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_job = AovJob{};
    m_done.reset();
    m_error.clear();
}

uint64_t AovRunner::start(AovJob job) {
    reset();
    m_job = std::move(job);
    const uint64_t id = ++m_lastId;
    m_running = true;
    // The worker reads m_job, which nobody changes until it is joined.
    m_worker.start([this](const std::atomic<bool>& cancel) {
        auto out = std::make_shared<AovBuffers>();
        std::string error;
        bool complete = false;
        try {
            ThreadPool pool(m_job.settings.threads);
            RenderControl control;
            control.cancel = &cancel;
            complete = computeAovs(*m_job.scene, *m_job.accel, m_job.settings, pool, *out, control);
        } catch (const std::exception& e) {
            error = e.what();
        }
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            if (complete) m_done = std::move(out);
            m_error = error;
        }
        m_running = false;
        if (m_wake) m_wake();
    });
    return id;
}

bool AovRunner::running() const {
    return m_running.load();
}

std::shared_ptr<const AovBuffers> AovRunner::take() {
    if (m_running.load()) return nullptr;
    m_worker.join();
    std::lock_guard<std::mutex> lock(m_mutex);
    m_job = AovJob{};
    return std::move(m_done);
}

std::string AovRunner::error() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_error;
}

}  // namespace specula::gui
