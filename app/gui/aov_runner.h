#pragma once
/// The result view's buffers (the AOVs of core/inspect/aov.h) computed off the UI
/// thread: one worker thread runs computeAovs on its own ThreadPool (niced
/// like the render thread) over the scene and accelerator the render
/// controller prepared. Starting a new computation cancels the one in
/// flight (checked between tiles); the worker never drops the last
/// reference to a scene or an accelerator (the OSG accelerators restore the
/// graph when they go): the inputs are kept here and released by the UI
/// thread (start, take, reset).
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>

#include "app/gui/background_job.h"
#include "core/accel/accelerator.h"
#include "core/inspect/aov.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula::gui {

struct AovJob {
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const Accelerator> accel;
    RenderSettings settings;
};

class AovRunner {
public:
    AovRunner() = default;
    ~AovRunner();  // cancels and joins
    AovRunner(const AovRunner&) = delete;
    AovRunner& operator=(const AovRunner&) = delete;

    /// Cancels and joins the computation in flight, then starts `job`. Returns its id.
    uint64_t start(AovJob job);
    /// Cancels and joins (the inputs are released here, on the caller's thread).
    void reset();
    bool running() const;
    /// The id of the last start() (0: none).
    uint64_t lastId() const { return m_lastId; }
    /// The buffers of the last start() once complete (moved out; null otherwise).
    /// Joins the finished worker and releases its inputs.
    std::shared_ptr<const AovBuffers> take();
    /// The worker's error, if computeAovs threw (then take() stays null).
    std::string error() const;
    /// Called from the worker when a computation ends.
    void setWakeCallback(std::function<void()> wake) { m_wake = std::move(wake); }

private:
    mutable std::mutex m_mutex;
    BackgroundJob m_worker;
    std::atomic<bool> m_running{false};
    AovJob m_job;  // the inputs of the computation in flight (released on the UI thread)
    std::shared_ptr<const AovBuffers> m_done;
    std::string m_error;
    uint64_t m_lastId = 0;
    std::function<void()> m_wake;
};

}  // namespace specula::gui
