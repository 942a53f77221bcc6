#pragma once
/// The log: load errors, extraction warnings, render results.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::log_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::log_panel
