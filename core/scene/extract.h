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

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

struct ExtractOptions {
    bool headlight = true;
    CameraOverride camera;
    int width = 510, height = 302;  // for the aspect ratio of OSG's home position
    /// Refuse textures larger than this many texels (memory budget).
    size_t maxTextureTexels = size_t(16384) * 16384;
};

/// Extracts `root` (kept alive by the result). Throws specula::Error, naming
/// `sourceFile` and the node path, for input the tracer cannot render
/// faithfully: non-finite vertices, indices past the vertex array, a scene
/// with no triangles. Recoverable oddities go to `warnings`.
RenderScene extractScene(osg::Node* root, const std::string& sourceFile, const ExtractOptions& options,
                         std::vector<std::string>& warnings);

/// Whether a LightSource follows its node path (RELATIVE_RF), read without
/// OSG's enum-typed getter: a corrupt .ive can store a value outside the
/// enum, and loading that as the enum is undefined behaviour (UBSan reports
/// it). Every other value is absolute, as in osgUtil::CullVisitor.
bool lightSourceIsRelative(const osg::LightSource& ls);

}  // namespace specula
