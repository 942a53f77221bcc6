// The texture-units scene against OSG's GL rendering from the same camera:
// on the objects whose colour does not depend on shadows or mirrors (the
// cube-mapped sphere, REPLACE; the DOT3-bump-lit panel, unlit) the traced
// pixels match GL's within a tolerance that allows for GL's per-vertex
// texgen (the tracer evaluates REFLECTION_MAP per pixel) and filtering.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/gui/gl_viewport.h"
#include "core/render/renderer.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

TEST(GuiTexUnits, TracedTextureUnitsMatchGl) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    const std::string path = ::specula::test::sourcePath("scenes/texture-units.osgt");
    osg::ref_ptr<osg::Node> root = loadSceneFile(path);
    RenderSettings s;
    s.width = 320;
    s.height = 240;
    s.mip = MipMode::Trilinear;  // what GL does with the scene's LINEAR_MIPMAP_LINEAR
    s.depth = 0;
    s.camera.eye = Vec3d(0.3, -4.2, 2.0);  // closer than the home view: the objects fill the image
    s.camera.center = Vec3d(0.3, 0.6, 0.8);
    s.camera.up = Vec3(0, 0, 1);
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root.get(), path, extractOptionsFor(s), warnings);
    std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, scene);
    Tracer tracer(scene, *accel, s);

    GlViewport view(s.width, s.height);
    view.setScene(root.get(), scene.background);
    view.setHeadlight(s.headlight);
    view.setCamera(scene.camera);
    for (int i = 0; i < 3; ++i) {
        view.requestRedraw();
        view.render();
    }
    Image gl;
    ASSERT_TRUE(view.readColor(gl));
    view.dirtyOsgState();

    // Limits on the mean difference: the sphere's reflection map is per pixel here and per vertex
    // (48 x 24 quads) in GL; the DOT3 panel's coordinates are linear, so it matches closely.
    struct Stat {
        const char* drawable;
        double limit;
        double sum = 0;
        size_t n = 0, far = 0;
    } stats[] = {{"CubeSphere", 10.0}, {"BumpPanel", 3.0}};
    Image traced(s.width, s.height);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            Hit hit;
            if (!accel->intersect(tracer.primaryRay(x, y), hit)) continue;
            const std::string& at = scene.drawables[scene.triangleSource[hit.prim].drawable].pathString();
            for (Stat& st : stats) {
                if (at.find(st.drawable) == std::string::npos) continue;
                // Skip the silhouette: a pixel whose neighbours are not all the object.
                bool inside = x > 0 && y > 0 && x + 1 < s.width && y + 1 < s.height;
                for (int dy = -1; inside && dy <= 1; ++dy)
                    for (int dx = -1; inside && dx <= 1; ++dx) {
                        Hit h2;
                        inside = accel->intersect(tracer.primaryRay(x + dx, y + dy), h2) &&
                                 scene.triangleSource[h2.prim].drawable == scene.triangleSource[hit.prim].drawable;
                    }
                if (!inside) continue;
                RayCounts counts;
                const Vec3 t = tracer.tracePixel(x, y, counts);
                traced.at(x, y) = t;
                const Vec3 g = gl.at(x, y);
                const double d = (std::fabs(t.x - g.x) + std::fabs(t.y - g.y) + std::fabs(t.z - g.z)) / 3.0 * 255.0;
                st.sum += d;
                st.n += 1;
                st.far += d > 48;
            }
        }
    for (const Stat& st : stats) {
        ASSERT_GT(st.n, 200u) << st.drawable << " barely in view";
        const double mean = st.sum / double(st.n), farShare = double(st.far) / double(st.n);
        std::printf("[   info   ] %s: %zu pixels, mean |traced - GL| %.2f/255, %.2f%% beyond 48/255\n", st.drawable,
                    st.n, mean, 100 * farShare);
        EXPECT_LT(mean, st.limit) << st.drawable;
        EXPECT_LT(farShare, 0.04) << st.drawable;
    }
}

}  // namespace
}  // namespace specula::gui
