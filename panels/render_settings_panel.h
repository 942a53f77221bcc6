#pragma once
/// The render settings: edits AppState::edit (a copy of the live
/// RenderSettings); the application applies it when it differs. Presets,
/// resolution, depth, samples, accelerator, mip mode, threads, models.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::render_settings_panel {

void draw(AppState& app, Commands& cmd);

/// The note shown beside the specular model: what AppState::phongSpecularNote
/// says, in short, while the edited model is phong; empty otherwise.
std::string specularNote(const AppState& app);
/// The note shown beside "lighting at": what AppState::perPixelLightingNote
/// says, while the edited lighting is pixel; empty otherwise.
std::string lightingNote(const AppState& app);
/// The note shown beside "mip mode": what AppState::mipFilterNote says,
/// while the edited mode is off; empty otherwise.
std::string mipNote(const AppState& app);
/// The note shown beside "viewer": what AppState::localViewerNote says,
/// while the edited viewer is local; empty otherwise.
std::string viewerNote(const AppState& app);
/// The note shown beside "texgen at": what AppState::texgenNote says, while
/// the edited texgen is hit; empty otherwise.
std::string texgenNote(const AppState& app);

}  // namespace specula::gui::render_settings_panel
