#pragma once
/// What the material panel lists for a group (a Transform, a Geode, the
/// whole scene): the render materials of the drawables under it, each with
/// the drawables that use it, so one can be picked for editing. Read from
/// the current extraction's drawable records (their node paths); the only
/// place the panels go from drawables to node paths for this.
#include <osg/Node>
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "core/scene/scene_graph_map.h"

namespace specula::gui {

struct SubtreeDrawable {
    osg::NodePath path;    // root .. drawable: what selecting it selects
    std::string pathText;  // "root/room/floor[Geometry]"
    uint32_t triangles = 0;
};

struct SubtreeMaterial {
    uint32_t index = 0;  // into RenderScene::materials
    Material material;
    std::vector<SubtreeDrawable> drawables;  // in extraction order
};

/// The materials of the drawables whose node path passes through `node`
/// (every drawable when `node` is null), in order of first use; `graph`
/// is the binding extracted with `scene`.
std::vector<SubtreeMaterial> subtreeMaterials(const RenderScene& scene, const SceneGraphBinding& graph,
                                              const osg::Node* node);

/// The nearest node on `path` before its last whose own Photorealism
/// strings set `key` ("reflectiveColor", ...), as a node path string
/// ("root/room/mirror[Geode]"); "" when none does.
std::string photorealismSource(const osg::NodePath& path, const std::string& key);

}  // namespace specula::gui
