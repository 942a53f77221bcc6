#pragma once
/// A moved transform whose subtree is traced only through instances, as a
/// cheap update of the render scene (docs/rendering-model.md, "Instances"):
/// the instances below it get their new local-to-world matrices, computed
/// exactly as extraction computes them, and what extraction derives from
/// the graph's placement (the bound, the home camera, the headlight) is
/// derived again. The result equals a full re-extraction of the edited graph
/// (tests/instance_moves_test.cpp compares the two), so an Embree BVH over
/// the old scene can be re-used with a new top level alone
/// (withMovedInstances, core/accel/accelerator.h).
#include <osg/Transform>
#include <string>

#include "core/scene/extract_options.h"
#include "core/scene/scene.h"
#include "core/scene/scene_graph_map.h"

namespace specula {

/// `scene` (extracted with `options` from `graph.root`) after `edited`'s
/// matrix changed in the graph, into `out`. False, with `why` naming the
/// reason and `out` untouched, when only a full re-extraction gives the right
/// scene: the scene has no instances; something below the node is not an
/// instance or depends on more than its matrix (flattened geometry, a light,
/// a billboard, text, points or lines, a camera, a node kind outside plain
/// groups, geodes, switches and editable transforms, an update callback);
/// the scene frame's origin moves; the home camera moves in a scene whose
/// extraction reads the view (billboards, text, absolute lights, points and
/// lines, texgen); or a new matrix is projective or not finite.
bool moveInstances(const RenderScene& scene, const SceneGraphBinding& graph, const osg::Transform& edited,
                   const ExtractOptions& options, RenderScene& out, std::string& why);

}  // namespace specula
