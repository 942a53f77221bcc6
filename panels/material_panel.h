#pragma once
/// The material inspector for the selected node: the osg::Material in effect
/// (components, shininess, colour mode) and the node's Photorealism keys
/// (mirror colour, castShadow, refractive index, transmissive colour).
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::material_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::material_panel
