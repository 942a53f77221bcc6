#pragma once
/// The trade-off panel's background sweep: one worker thread runs
/// eval/sweep.h's runSweep, never the UI thread. Starting a sweep while one
/// runs cancels it first; cancel() stops it between the tiles of the render
/// in flight. The worker owns everything it traces (the workbench hands it a
/// deep copy of the graph), so nothing is shared with the UI thread except
/// the status below, behind a mutex.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "app/gui/background_job.h"
#include "eval/sweep.h"

namespace specula::gui {

enum class SweepState { Idle, Running, Done, Cancelled, Failed };
const char* toString(SweepState s);

struct SweepStatus {
    SweepState state = SweepState::Idle;
    uint64_t id = 0;  // which start() this describes
    int rendersDone = 0, rendersTotal = 0;
    std::string message;                        // the last progress line, or the error
    std::shared_ptr<const SweepResult> result;  // Done: the rows
};

class SweepRunner {
public:
    SweepRunner() = default;
    ~SweepRunner();  // cancels and joins
    SweepRunner(const SweepRunner&) = delete;
    SweepRunner& operator=(const SweepRunner&) = delete;

    /// Starts `opt` on the worker (cancelling and joining a running sweep first).
    uint64_t start(SweepOptions opt);
    void cancel();
    /// Cancels, joins and forgets the last result (a new scene was opened).
    void reset();
    /// Blocks until the worker is done (true) or the timeout passes (false).
    bool wait(double timeoutSeconds);
    SweepStatus status() const;
    bool running() const;
    /// Called from the worker when the status changes (wake a waiting UI).
    void setWakeCallback(std::function<void()> wake) { m_wake = std::move(wake); }

private:
    void set(const std::function<void(SweepStatus&)>& f);

    mutable std::mutex m_mutex;
    SweepStatus m_status;
    BackgroundJob m_worker;
    uint64_t m_nextId = 1;
    std::function<void()> m_wake;
};

}  // namespace specula::gui
