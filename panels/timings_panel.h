#pragma once
/// Timings of every render pass: stage times, ray counts, Mrays/s, BVH
/// reuse, edit-to-image latency, a history plot, export as Markdown/CSV/JSON.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::timings_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::timings_panel
