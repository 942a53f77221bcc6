#pragma once
/// The distributed verbs, called by the CLI (app/cli) when a run is spread
/// over the ranks of an MPI job. Each returns the process's exit code; rank
/// 0 reports problems as specula::Error (one line, exit 1), the other ranks
/// end quietly with 1 when rank 0 stops the run, and with 1 and a message
/// when rank 0 falls silent. Without MPI in the build they throw the
/// message that says so.
#include <functional>
#include <string>

#include "core/render/settings.h"
#include "eval/bench.h"
#include "eval/bench_rows.h"
#include "eval/sweep.h"

namespace specula::dist {

struct RenderRequest {
    std::string scene, out, timings;  // timings: empty for none
    RenderSettings settings;
};
/// `specula render SCENE --out IMAGE --distributed`: the frame over the ranks;
/// rank 0 writes the image and the timings (with `ranks` and `distributed`).
int renderDistributed(const RenderRequest& request);

/// `specula sweep ...` over the ranks: the reference frame over tiles, then
/// the rows (and the reference's timed runs) from the work queue; rank 0
/// calls `write` with the gathered result.
int sweepDistributed(const SweepOptions& opt, const std::function<void(const SweepResult&)>& write);

/// `specula bench SCENE...` over the ranks: each rank measures whole
/// configurations (eval/bench_rows.h) from the work queue; rank 0 calls
/// `write` with the joined report and where each measured row ran.
int benchDistributed(const BenchOptions& opt,
                     const std::function<void(const BenchReport&, const std::vector<RowOrigin>& origins)>& write);

}  // namespace specula::dist
