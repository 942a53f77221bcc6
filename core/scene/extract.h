#pragma once
/// Scene extraction: turns an OSG scene graph into a RenderScene the way the
/// GL view would draw it (docs/rendering-model.md, section 1): world-space triangles from
/// every primitive-set kind, per-vertex normals (computed where the file has
/// none), colours with their binding, unit-0 texture coordinates, one
/// Material per drawable from the inherited state (OVERRIDE / PROTECTED
/// honoured), the Photorealism flags, the lights and the camera.
#include <osg/LightSource>
#include <osg/Node>
#include <string>
#include <vector>

#include "core/scene/extract_options.h"
#include "core/scene/scene.h"
#include "core/scene/scene_graph_map.h"

namespace specula {

/// Extracts `root`. Throws specula::Error, naming `sourceFile` and the node
/// path, for input the tracer cannot render faithfully: non-finite vertices,
/// indices past the vertex array, a scene with no triangles. Recoverable
/// oddities go to `warnings`. When `graph` is given it receives the root and
/// each drawable's OSG object and node path (it keeps `root` alive; the
/// RenderScene does not refer to the graph).
RenderScene extractScene(osg::Node* root, const std::string& sourceFile, const ExtractOptions& options,
                         std::vector<std::string>& warnings, SceneGraphBinding* graph = nullptr);

/// Whether a LightSource follows its node path (RELATIVE_RF), read without
/// OSG's enum-typed getter: a corrupt .ive can store a value outside the
/// enum, and loading that as the enum is undefined behaviour (UBSan reports
/// it). Every other value is absolute, as in osgUtil::CullVisitor.
bool lightSourceIsRelative(const osg::LightSource& ls);

}  // namespace specula
