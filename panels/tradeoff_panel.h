#pragma once
/// The trade-off panel: runs `specula sweep`'s code (eval/sweep.h)
/// in the background on the scene being edited, and plots render time
/// against error (RMSE against the reference) with one point per row, the
/// Pareto front highlighted and joined. Clicking a point (or its row in the
/// table) applies that row's settings to the render settings; the session
/// then re-renders with them.
///
/// State it needs (owned by the application): TradeoffState (app/gui/tradeoff.h) in AppState.
/// The session starts and cancels the sweep (Commands startSweep /
/// cancelSweep) on its SweepRunner thread and copies the runner's status
/// into TradeoffState::status every frame. No Embree or GL header here.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::tradeoff_panel {

/// Draws the "Trade-off" window. `open` as ImGui::Begin takes it.
void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::tradeoff_panel
