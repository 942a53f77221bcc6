#include "glview/gl_reference.h"

#include "core/base/error.h"
#include "glview/gl_scene_view.h"

namespace specula::glview {

GlReference renderGlReference(osg::Node* root, const RenderScene& scene, const RenderSettings& settings,
                              double simulationTime) {
    GlSceneView view(settings.width, settings.height);
    view.setSceneRoot(root, scene.background);
    view.setHeadlight(settings.headlight);
    view.setCamera(scene.camera, scene.origin);
    // The first frames create the FBO and its textures; the third is drawn
    // into complete ones.
    for (int i = 0; i < 3; ++i) view.drawFrame(simulationTime);
    GlReference r;
    r.width = view.width();
    r.height = view.height();
    std::vector<float> depth;
    if (!view.readColorBytes(r.rgb) || !view.readDepth(depth))
        throw Error("compare-gl: the GL view's framebuffer could not be read back");
    r.coverage.resize(depth.size());
    for (size_t i = 0; i < depth.size(); ++i) r.coverage[i] = depth[i] < 1.f ? 1 : 0;
    return r;
}

}  // namespace specula::glview
