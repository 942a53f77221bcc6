#pragma once
/// The trade-off panel: runs `specula sweep`'s code (core/sweep.h)
/// in the background on the scene being edited, and plots render time
/// against error (RMSE against the reference) with one point per row, the
/// Pareto front highlighted and joined. Clicking a point (or its row in the
/// table) applies that row's settings to the render settings; the session
/// then re-renders with them.
///
/// State it needs (owned by the application): TradeoffState in AppState.
/// The session starts and cancels the sweep (Commands startSweep /
/// cancelSweep) on its SweepRunner thread and copies the runner's status
/// into TradeoffState::status every frame. No Embree or GL header here.
#include "app/gui/sweep_runner.h"
#include "core/sweep.h"

#include <memory>
#include <string>
#include <vector>

namespace specula::gui {
struct AppState;
class Commands;
}  // namespace specula::gui

namespace specula::gui::tradeoff_panel {

struct PlotPoint {
    size_t row = 0;           // index into SweepResult::rows
    double time = 0;          // the row's median render time [s]
    double rmse = 0;          // the row's RMSE against the reference
    bool pareto = false;      // on the front (SweepRow::pareto)
    float sx = -1, sy = -1;   // where draw() put it last frame (screen pixels)
};

/// One point per row, in row order, and the front: the indices of the
/// Pareto points sorted by time (then RMSE), as the polyline is drawn.
struct Plot {
    std::vector<PlotPoint> points;
    std::vector<size_t> front;
};
Plot plotOf(const SweepResult& r);

struct TradeoffState {
    // In: one KEY=V1,V2,... per line (the keys of `specula sweep --vary`), repeats per row.
    std::string axes = "depth=1,2,4\nspp=1,4";
    int repeat = 1;
    std::string error;  // why the last start was refused
    // From the session, every frame.
    SweepStatus status;
    std::shared_ptr<const SweepResult> plotted;  // the result `plot` was made from
    Plot plot;
    int hovered = -1;  // out: the point under the mouse this frame
    int applied = -1;  // the point last applied
    float plotX0 = 0, plotY0 = 0, plotX1 = 0, plotY1 = 0;  // the plot area last frame (screen pixels)
};

/// Takes the runner's status; rebuilds the plot when the result changed.
void setStatus(TradeoffState& t, const SweepStatus& status);
/// Applies point k's row settings to AppState::edit (the camera stays as
/// the user put it); the session applies and re-renders on its next update.
bool applyPoint(AppState& app, size_t k);

/// Draws the "Trade-off" window. `open` as ImGui::Begin takes it.
void draw(AppState& app, Commands& cmd, bool* open = nullptr);

}  // namespace specula::gui::tradeoff_panel
