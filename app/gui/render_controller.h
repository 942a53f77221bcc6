#pragma once
/// The workbench's background renderer: one render thread that takes jobs,
/// builds or reuses the accelerator, and traces the image tile by tile
/// (centre first) on a ThreadPool; never on the UI thread. Submitting a job
/// cancels the one in flight (the flag is checked between tiles) and the new
/// one starts as soon as the tiles in progress finish. A job may ask for a
/// quick pass at 1/kLowResScale of the resolution first (camera moves).
///
/// Finished tiles are copied into a shared float image and their rectangles
/// queued as dirty; the UI thread takes them once a frame (takeDirty) and
/// uploads only those with glTexSubImage2D.
///
/// Threads: submit, cancel, progress, takeReports, takeDirty, snapshot and
/// releaseRetired are for the UI thread. The render thread never touches the
/// OSG graph and never destroys a job or an accelerator: finished jobs (whose
/// RenderScene holds osg::ref_ptrs) and replaced accelerators (the OSG ones
/// restore the graph when they go) are handed back to the UI thread, which
/// releases them in releaseRetired.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/memory.h"
#include "core/render/renderer.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"
#include "core/scene/scene_graph_map.h"

namespace specula::gui {

struct RenderJob {
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const SceneGraphBinding> graph;  // what the OSG accelerators trace
    RenderSettings settings;                         // the camera override is already in scene.camera
    uint64_t geometryGeneration = 0;                 // equal generations: identical triangles (sameGeometry)
    bool lowResFirst = false;
    std::string reason;  // "load", "edit", "camera", "settings", "restart"
    std::string sceneName;
    double editTime = 0;  // nowSeconds() when the edit was made
    StageTimes times;     // load and prepare, measured by the UI thread
    /// > 0: the settings are chosen for this render-time budget (eval/budget.h), and
    /// refinement stops when it is spent, keeping the best image so far.
    double budgetMs = 0;
    /// Equal to the accelerator's with a different geometryGeneration: only
    /// instance transforms differ (AppState::bottomLevelGeneration), so an
    /// Embree BVH gets a new top level over the same bottom levels.
    uint64_t bottomLevelGeneration = 0;
};

enum class RenderState { Idle, Building, Rendering, Done, Cancelled, Failed };
const char* toString(RenderState s);

struct RenderProgress {
    RenderState state = RenderState::Idle;
    uint64_t job = 0;  // the job this describes (0: none yet)
    int passScale = 1;
    size_t tilesDone = 0, tilesTotal = 0;
    double startTime = 0;   // nowSeconds() when the job started
    double finishTime = 0;  // when it stopped (Done, Cancelled, Failed)
    bool accelReused = false;
    std::string error;  // Failed: the specula::Error message
    /// A budget job: what was chosen and predicted, and whether the budget
    /// stopped the refinement (the image is then the preview with the full
    /// tiles finished in time over it).
    std::string budget;
    bool budgetStopped = false;
};

/// Whether job `job`'s image is all delivered: its full-resolution pass has
/// every tile in the view's image (the progress may still say Rendering for
/// a moment), or the job ended; `tilesWaiting`: tiles taken, not yet shown.
bool imageDelivered(const RenderProgress& p, uint64_t job, bool tilesWaiting);

/// One finished (or cancelled) pass of a job.
struct PassReport {
    uint64_t job = 0;
    std::string sceneName, reason;
    RenderSettings settings;  // width/height of this pass
    int threads = 0;
    int passScale = 1;
    bool completed = false;
    bool accelReused = false;
    StageTimes times;  // load/prepare/build on the job's first pass only
    RayCounts rays;
    double editTime = 0, finishTime = 0;
    std::string error;   // non-empty: the job failed (accelerator could not be built)
    MemoryUsage memory;  // bytes per part after the pass (frame buffers: the view's image and the pass's)
    /// What the job's accelerator step built (the accelerator's own count;
    /// zero when it was reused), on the job's first pass.
    AccelBuildCounts built;
};

/// The accelerator the render thread holds, for picking on the UI thread;
/// `scene` is the one it traces for the OSG accelerators (null for Embree,
/// which traces its own copy of the triangles).
struct AccelSnapshot {
    std::shared_ptr<const Accelerator> accel;
    std::shared_ptr<const RenderScene> scene;
    uint64_t geometryGeneration = 0;
    AccelKind kind = AccelKind::Embree;
};

class RenderController {
public:
    static constexpr int kLowResScale = 4;

    RenderController();
    ~RenderController();
    RenderController(const RenderController&) = delete;
    RenderController& operator=(const RenderController&) = delete;

    /// Queues `job` (replacing any job not yet started), cancels the one in
    /// flight, and returns the new job's id.
    uint64_t submit(RenderJob job);
    void cancel();

    RenderProgress progress() const;
    bool busy() const;
    /// Blocks until no job is running or queued; false on timeout.
    bool waitIdle(double timeoutSeconds) const;
    std::vector<PassReport> takeReports();

    /// Copies the pixels of every tile finished since the last call into
    /// `image` and appends their rectangles to `rects`. When the render size
    /// changed, `image` is resized and one rectangle covers it all.
    /// Returns false when nothing changed.
    /// With `progress`, also the progress, read under the same lock: when it
    /// says Done, every tile of the job is in `image` (none still queued).
    bool takeDirty(Image& image, std::vector<TileRect>& rects, RenderProgress* progress = nullptr);

    AccelSnapshot snapshot() const;
    /// Releases the jobs and accelerators the render thread is done with.
    void releaseRetired();

    /// Called on the render thread whenever a pass ends (done or cancelled),
    /// so a UI waiting for events wakes at once. Set before the first submit.
    void setWakeCallback(std::function<void()> wake) { m_wakeUi = std::move(wake); }

    /// Number of accelerators built since construction (tests: reuse means no new build).
    uint64_t buildCount() const { return m_builds.load(); }

private:
    void threadMain();
    void run(const std::shared_ptr<const RenderJob>& job, uint64_t id);
    bool ensureAccelerator(const RenderJob& job, const std::shared_ptr<const RenderJob>& owner, bool& reused,
                           double& buildSeconds, std::string& error);
    void resizeImage(int w, int h);
    void copyTile(const Image& pass, const TileRect& t, int scale);
    void finish(uint64_t id, RenderState state, const std::string& error);
    /// The progress with the live tile count; the caller holds m_mutex.
    RenderProgress progressLocked() const;

    mutable std::mutex m_mutex;
    mutable std::condition_variable m_wake, m_idle;
    std::thread m_thread;
    bool m_quit = false;
    std::atomic<bool> m_cancel{false};

    std::shared_ptr<const RenderJob> m_pending;
    uint64_t m_pendingId = 0, m_nextId = 1;
    bool m_running = false;
    RenderProgress m_progress;
    std::atomic<size_t> m_tilesDone{0};
    std::vector<PassReport> m_reports;

    // The displayed image: tiles are copied in as they finish.
    Image m_image;
    std::vector<TileRect> m_dirty;
    bool m_resized = false;

    // Render thread only (m_accel* are also read under m_mutex by snapshot()).
    std::unique_ptr<ThreadPool> m_pool;
    std::shared_ptr<const Accelerator> m_accel;
    std::shared_ptr<const RenderScene> m_accelScene;
    uint64_t m_accelGeneration = 0;
    uint64_t m_accelBottomGeneration = 0;  // RenderJob::bottomLevelGeneration of m_accel
    AccelKind m_accelKind = AccelKind::Embree;
    std::atomic<uint64_t> m_builds{0};
    std::function<void()> m_wakeUi;

    std::vector<std::shared_ptr<const RenderJob>> m_retiredJobs;
    std::vector<std::shared_ptr<const Accelerator>> m_retiredAccels;
    std::vector<std::shared_ptr<const RenderScene>> m_retiredScenes;
};

using specula::sameGeometry;  // core/accel/accelerator.h

}  // namespace specula::gui
