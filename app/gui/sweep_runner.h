#pragma once
/// The trade-off panel's background sweep: one worker thread runs
/// eval/sweep.h's runSweep, never the UI thread. Starting a sweep while one
/// runs cancels it first; cancel() stops it between the tiles of the render
/// in flight. The worker owns everything it traces (the workbench hands it a
/// deep copy of the graph), so nothing is shared with the UI thread except
/// the status below, behind a mutex.
#include <memory>
#include <string>

#include "app/gui/background_job.h"
#include "eval/sweep.h"

namespace specula::gui {

using SweepState = JobState;

struct SweepStatus {
    SweepState state = SweepState::Idle;
    uint64_t id = 0;  // which start() this describes
    int rendersDone = 0, rendersTotal = 0;
    std::string message;                        // the last progress line, or the error
    std::shared_ptr<const SweepResult> result;  // Done: the rows
};

class SweepRunner : public JobRunner<SweepStatus> {
public:
    /// Starts `opt` on the worker (cancelling and joining a running sweep first).
    uint64_t start(SweepOptions opt);
};

}  // namespace specula::gui
