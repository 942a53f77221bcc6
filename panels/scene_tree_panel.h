#pragma once
/// The scene-graph tree: every node with its name, node type, drawables and
/// triangle counts; clicking selects (the GL view highlights the selection).
#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::scene_tree_panel {

void draw(AppState& app, Commands& cmd);

}  // namespace specula::gui::scene_tree_panel
