#pragma once
/// The timings panel's benchmark: eval/bench.h's runBench (the table
/// `specula bench` writes: chosen accelerators and thread counts, warm-up,
/// interleaved repeats, median and min-max of every stage) on a deep copy
/// of the graph being edited, with the live settings and camera, on one
/// worker thread. Cancel stops it after the run in flight.
#include <memory>
#include <string>

#include "app/gui/background_job.h"
#include "eval/bench.h"

namespace specula::gui {

using BenchState = JobState;

struct BenchStatus {
    BenchState state = BenchState::Idle;
    uint64_t id = 0;
    int runsDone = 0, runsTotal = 0;            // warm-ups included
    std::string message;                        // the last progress line, or the error
    std::shared_ptr<const BenchReport> report;  // Done
};

class BenchRunner : public JobRunner<BenchStatus> {
public:
    /// Starts `opt` (cancelling and joining a running bench first).
    uint64_t start(BenchOptions opt);
};

}  // namespace specula::gui
