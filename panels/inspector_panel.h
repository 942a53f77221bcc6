#pragma once
/// The ray inspector panel: the RayTree of the picked pixel as an
/// expandable tree — every ray with its hit, material, per-light terms and
/// shadow verdicts, local terms and bounces, all numbers shown.
///
/// State it needs (owned by the application, not by the panel):
///  - `tree`: the RayTree of the picked pixel (AppState::picked), or null for
///    "No pixel picked". Make it with inspectPixel(scene, accel, live settings,
///    x, y) from core/inspect/inspect.h, and again after every finished render so the
///    pin survives re-renders; a RayTree owns copies of everything it shows,
///    so it may outlive the scene and accelerator it was traced on.
///  - `previous` (optional): the tree of the same pixel before the last edit;
///    the panel then shows how the colour changed.
///  - `view`: an InspectorView kept across frames. The panel writes the ray
///    (and light) under the mouse into it every frame, for the GL viewport to
///    highlight that segment (core/inspect/inspect.h raySegments gives the segments).
/// Includes only core/inspect/inspect.h and imgui.h: no Embree, GL or app/gui header.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::inspector_panel {

/// Draws the "Ray inspector" window. `open` as ImGui::Begin takes it.
void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::inspector_panel
