#pragma once
/// The ray inspector panel: the RayTree of the picked pixel as an
/// expandable tree — every ray with its hit, material, per-light terms and
/// shadow verdicts, local terms and bounces, all numbers shown.
///
/// State it needs (owned by the application, not by the panel):
///  - `tree`: the RayTree of the picked pixel (AppState::picked), or null for
///    "No pixel picked". Make it with inspectPixel(scene, accel, live settings,
///    x, y) from core/inspect.h, and again after every finished render so the
///    pin survives re-renders; a RayTree owns copies of everything it shows,
///    so it may outlive the scene and accelerator it was traced on.
///  - `previous` (optional): the tree of the same pixel before the last edit;
///    the panel then shows how the colour changed.
///  - `view`: an InspectorView kept across frames. The panel writes the ray
///    (and light) under the mouse into it every frame, for the GL viewport to
///    highlight that segment (core/inspect.h raySegments gives the segments).
/// Includes only core/inspect.h and imgui.h: no Embree, GL or app/gui header.
#include "core/inspect.h"

namespace specula::gui::inspector_panel {

struct InspectorView {
    int hoveredRay = -1;    // out: RayNode id under the mouse this frame, -1 none
    int hoveredLight = -1;  // out: with hoveredRay, the index into RayNode::lights of a hovered shadow ray
    bool showOffLights = false;  // in/out: also list lights that are off for the hit's material
};

/// Draws the "Ray inspector" window. `open` as ImGui::Begin takes it.
void draw(const RayTree* tree, InspectorView& view, bool* open = nullptr, const RayTree* previous = nullptr);

}  // namespace specula::gui::inspector_panel
