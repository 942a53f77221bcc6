#pragma once
/// The render settings: edits AppState::edit (a copy of the live
/// RenderSettings); the application applies it when it differs. Presets,
/// resolution, depth, samples, accelerator, mip mode, threads, models.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::render_settings_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::render_settings_panel
