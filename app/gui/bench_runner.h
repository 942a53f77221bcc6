#pragma once
/// The timings panel's benchmark: eval/bench.h's runBench (the table
/// `specula bench` writes: chosen accelerators and thread counts, warm-up,
/// interleaved repeats, median and min-max of every stage) on a deep copy
/// of the graph being edited, with the live settings and camera, on one
/// worker thread. Cancel stops it after the run in flight.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "app/gui/background_job.h"
#include "eval/bench.h"

namespace specula::gui {

enum class BenchState { Idle, Running, Done, Cancelled, Failed };
const char* toString(BenchState s);

struct BenchStatus {
    BenchState state = BenchState::Idle;
    uint64_t id = 0;
    int runsDone = 0, runsTotal = 0;            // warm-ups included
    std::string message;                        // the last progress line, or the error
    std::shared_ptr<const BenchReport> report;  // Done
};

class BenchRunner {
public:
    BenchRunner() = default;
    ~BenchRunner();
    BenchRunner(const BenchRunner&) = delete;
    BenchRunner& operator=(const BenchRunner&) = delete;

    /// Starts `opt` (cancelling and joining a running bench first).
    uint64_t start(BenchOptions opt);
    void cancel() { m_worker.cancel(); }
    bool wait(double timeoutSeconds);
    BenchStatus status() const;
    bool running() const;
    void setWakeCallback(std::function<void()> wake) { m_wake = std::move(wake); }

private:
    void set(const std::function<void(BenchStatus&)>& f);

    mutable std::mutex m_mutex;
    BenchStatus m_status;
    BackgroundJob m_worker;
    uint64_t m_nextId = 1;
    std::function<void()> m_wake;
};

}  // namespace specula::gui
