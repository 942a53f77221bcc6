#pragma once
/// The one way the workbench runs work off the UI thread (AOVs, sweeps): a
/// worker thread at lowered priority, a cancel flag the work checks between
/// tiles, and start() that cancels and joins the job in flight before the
/// next begins. The render controller keeps its own long-lived thread (it
/// restarts a frame many times a second) but lowers its priority the same way.
#include <atomic>
#include <functional>
#include <thread>

namespace specula::gui {

/// Lowers the calling thread's priority by SPECULA_RENDER_NICE (default 5,
/// at most 19), so the UI thread keeps the CPU; pool workers started from it
/// inherit the priority.
void lowerWorkerPriority();

class BackgroundJob {
public:
    BackgroundJob() = default;
    ~BackgroundJob();  // cancels and joins
    BackgroundJob(const BackgroundJob&) = delete;
    BackgroundJob& operator=(const BackgroundJob&) = delete;

    /// Cancels and joins the job in flight, clears the cancel flag, then runs
    /// `work(cancel)` on a new worker thread at lowered priority.
    void start(std::function<void(const std::atomic<bool>& cancel)> work);
    /// Asks the job to stop (it checks the flag between tiles).
    void cancel() { m_cancel = true; }
    /// Waits for the worker to end (no-op when none runs).
    void join();
    /// The flag a job passes on to the renderer (RenderControl::cancel).
    const std::atomic<bool>& cancelFlag() const { return m_cancel; }

private:
    std::thread m_thread;
    std::atomic<bool> m_cancel{false};
};

}  // namespace specula::gui
