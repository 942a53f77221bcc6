#pragma once
/// The light inspector: every osg::Light parameter of every LightSource,
/// enabling and disabling at the root, adding and removing lights, the headlight.
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::light_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::light_panel
