#pragma once
/// The trade-off panel's state: the sweep axes the user typed, the sweep
/// runner's status copied in every frame, and the plot of render time
/// against error (RMSE against the reference) made from a finished sweep,
/// one point per row with the Pareto front. The session owns it (AppState);
/// panels/tradeoff_panel.cpp only draws it.
#include <memory>
#include <string>
#include <vector>

#include "app/gui/sweep_runner.h"
#include "eval/sweep.h"

namespace specula::gui {

struct AppState;

/// A sweep row as the panel and the log name it: "depth=4 spp=1", or "base".
std::string variedText(const SweepRow& r);
/// A time or error figure, 4 significant digits.
std::string plotNumber(double v);

struct PlotPoint {
    size_t row = 0;          // index into SweepResult::rows
    double time = 0;         // the row's median render time [s]
    double rmse = 0;         // the row's RMSE against the reference
    bool pareto = false;     // on the front (SweepRow::pareto)
    float sx = -1, sy = -1;  // where draw() put it last frame (screen pixels)
    double error = 0;        // the row's value of the plot's metric (Plot::metric)
};

/// One point per row, in row order, and the front: the indices of the
/// Pareto points sorted by time (then RMSE), as the polyline is drawn.
struct Plot {
    std::vector<PlotPoint> points;
    std::vector<size_t> front;
    ErrorMetric metric = ErrorMetric::Rmse;  // what `error`, `pareto` and `front` are of
};
/// The plot on `metric` (the sweep's own when not given): the front is
/// marked afresh on it (higher PSNR and SSIM are better), the rows untouched.
Plot plotOf(const SweepResult& r);
Plot plotOf(const SweepResult& r, ErrorMetric metric);

struct TradeoffState {
    // In: one KEY=V1,V2,... per line (the keys of `specula sweep --vary`), repeats per row.
    std::string axes = "depth=1,2,4\nspp=1,4";
    int repeat = 1;
    std::string error;  // why the last start was refused
    // From the session, every frame.
    SweepStatus status;
    std::shared_ptr<const SweepResult> plotted;  // the result `plot` was made from
    Plot plot;
    int hovered = -1;                                      // out: the point under the mouse this frame
    int applied = -1;                                      // the point last applied
    float plotX0 = 0, plotY0 = 0, plotX1 = 0, plotY1 = 0;  // the plot area last frame (screen pixels)
    /// In: the error the front is taken on (`specula sweep --metric`); the
    /// next sweep uses it, and changing it re-plots the last one.
    ErrorMetric metric = ErrorMetric::Rmse;
};
/// Sets the metric and re-plots the shown sweep on it.
void setMetric(TradeoffState& t, ErrorMetric metric);

/// Takes the runner's status; rebuilds the plot when the result changed.
void setStatus(TradeoffState& t, const SweepStatus& status);
/// Applies point k's row settings to AppState::edit (the camera stays as
/// the user put it); the session applies and re-renders on its next update.
bool applyPoint(AppState& app, size_t k);

/// A row's varied settings as "key=value ...", "base" where none vary.
std::string variedText(const SweepRow& r);
/// A plotted figure (time, RMSE, PSNR) with four significant digits.
std::string plotNumber(double v);

}  // namespace specula::gui
