#pragma once
/// The GL reference image of a scene: what OSG's own pipeline draws
/// (glview::GlSceneView, the workbench's GL view) from the camera, background
/// and headlight the tracer uses for `settings`, read back as the
/// framebuffer's 8-bit bytes with the depth buffer's coverage.
#include <cstdint>
#include <osg/Node>
#include <vector>

#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula::glview {

struct GlReference {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;       // 8-bit RGB, row 0 at the top: the GL framebuffer's encoding
    std::vector<uint8_t> coverage;  // 1 where the depth buffer holds geometry (depth < 1)
};

/// Draws `root` — the graph `scene` was extracted from — at
/// settings.width x settings.height from scene.camera (scene frame at
/// scene.origin) at `simulationTime` seconds. Needs a current GL context
/// (OffscreenContext, or the workbench's). Throws specula::Error when the
/// framebuffer cannot be read back.
GlReference renderGlReference(osg::Node* root, const RenderScene& scene, const RenderSettings& settings,
                              double simulationTime);

}  // namespace specula::glview
