#pragma once
/// The one way the workbench runs work off the UI thread (AOVs, sweeps, benches): a
/// worker thread at lowered priority, a cancel flag the work checks between
/// tiles, and start() that cancels and joins the job in flight before the
/// next begins. The render controller keeps its own long-lived thread (it
/// restarts a frame many times a second) but lowers its priority the same way.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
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

/// Where a study job (sweep, bench) is.
enum class JobState { Idle, Running, Done, Cancelled, Failed };
const char* toString(JobState s);

/// A study job on a BackgroundJob with the status the UI polls, behind a
/// mutex: the sweep and bench runners are this with their own start().
/// `Status` has `JobState state`, `uint64_t id` and `std::string message`.
template <class Status>
class JobRunner {
public:
    JobRunner() = default;
    ~JobRunner() {  // cancels and joins
        m_worker.cancel();
        m_worker.join();
    }
    JobRunner(const JobRunner&) = delete;
    JobRunner& operator=(const JobRunner&) = delete;

    void cancel() { m_worker.cancel(); }
    /// Cancels, joins and forgets the last result (a new scene was opened).
    void reset() {
        m_worker.cancel();
        m_worker.join();
        std::lock_guard<std::mutex> lock(m_mutex);
        m_status = Status{};
    }
    /// Blocks until the worker is done (true) or the timeout passes (false).
    bool wait(double timeoutSeconds) {
        auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
        while (running()) {
            if (std::chrono::steady_clock::now() > until) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        m_worker.join();
        return true;
    }
    Status status() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_status;
    }
    bool running() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_status.state == JobState::Running;
    }
    /// Called from the worker when the status changes (wake a waiting UI).
    void setWakeCallback(std::function<void()> wake) { m_wake = std::move(wake); }

protected:
    /// Cancels and joins the job in flight and marks a new one running; returns its id.
    uint64_t begin(const std::function<void(Status&)>& init) {
        m_worker.cancel();
        m_worker.join();
        const uint64_t id = m_nextId++;
        std::lock_guard<std::mutex> lock(m_mutex);
        m_status = Status{};
        m_status.state = JobState::Running;
        m_status.id = id;
        m_status.message = "starting";
        init(m_status);
        return id;
    }
    void set(const std::function<void(Status&)>& f) {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            f(m_status);
        }
        if (m_wake) m_wake();
    }
    /// The job ended by an exception: Cancelled when it was asked to stop, else Failed with the message.
    void fail(const std::atomic<bool>& cancel, const std::exception& e) {
        const bool cancelled = cancel.load();
        const std::string what = e.what();
        set([&](Status& s) {
            s.state = cancelled ? JobState::Cancelled : JobState::Failed;
            s.message = cancelled ? "cancelled" : what;
        });
    }

    BackgroundJob m_worker;

private:
    mutable std::mutex m_mutex;
    Status m_status;
    uint64_t m_nextId = 1;
    std::function<void()> m_wake;
};

}  // namespace specula::gui
