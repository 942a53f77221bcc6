#pragma once
/// The scene-graph tree: every node with its name, node type, drawables and
/// triangle counts; clicking selects (the GL view highlights the selection).
/// Above the tree, a collapsible "External references" section lists what the
/// scene's file referenced and what became of it (the read policy's report).
#include <osg/Node>
#include <string>
#include <vector>

#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::scene_tree_panel {

void draw(AppState& app, Commands& cmd);

/// The section's text, one entry per reference then per removed script
/// callback: a heading ("refused  payload.lua") and its detail lines
/// (resolved path, node path, reason), as the panel shows them.
struct ReferenceRow {
    std::string status;  // "loaded", "refused", "not found", "failed", "script removed"
    std::string heading;
    std::vector<std::string> details;
};
std::vector<ReferenceRow> referenceRows(const LoadReport& report);

/// The mark a tree row gets when its node is in the scene's `not_traced`
/// list (core/scene/not_traced.h): "  [not traced: glsl-program]", or "".
std::string notTracedMark(const AppState& app, const osg::NodePath& path);

}  // namespace specula::gui::scene_tree_panel
