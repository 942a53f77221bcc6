// The GL view at a simulation time shows what the tracer traces at that time:
// the generated animated scene (tests/animated_scene.h: an AnimationPath, a
// Sequence, a callback-driven Switch), rendered by OSG's GL pipeline through
// the workbench's GlViewport and by the tracer from the same camera, at two
// times, agree in coverage and colour; the two times differ.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app/gui/gl_viewport.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "tests/animated_scene.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

struct Views {
    Image gl, traced;
};

Views renderBoth(double t) {
    Views v;
    osg::ref_ptr<osg::Group> root = ::specula::test::makeAnimatedScene();
    const RenderSettings s = ::specula::test::animatedSceneSettings(t);
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root.get(), "animated", extractOptionsFor(s), warnings);
    v.traced = ::specula::test::renderGraph(root.get(), s);
    GlViewport view(s.width, s.height);
    view.setScene(root.get(), scene.background);
    view.setHeadlight(s.headlight);
    view.setCamera(scene.camera);
    view.setSimulationTime(t);
    for (int i = 0; i < 3; ++i) {
        view.requestRedraw();
        view.render();
    }
    EXPECT_TRUE(view.readColor(v.gl));
    view.dirtyOsgState();
    return v;
}

/// Share of pixels whose channels differ by more than 48/255 anywhere.
double differing(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return 1.0;
    size_t n = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        const Vec3 &p = a.pixels[i], &q = b.pixels[i];
        float d = std::max({std::fabs(p.x - q.x), std::fabs(p.y - q.y), std::fabs(p.z - q.z)});
        n += d > 48.f / 255.f;
    }
    return double(n) / double(a.pixels.size());
}

TEST(GuiAnimation, GlViewAndTracerShowTheSameMomentAtTwoTimes) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    Views early = renderBoth(0.0), late = renderBoth(1.25);
    for (const Views* v : {&early, &late}) {
        const double d = differing(v->gl, v->traced);
        std::printf("[   info   ] t = %s: GL and tracer differ on %.3f%% of pixels\n", v == &early ? "0" : "1.25",
                    100 * d);
        // Unlit quads: only the pixels along their edges may differ (rasterisation against the pixel centre).
        EXPECT_LT(d, 0.01) << "GL and tracer disagree at t = " << (v == &early ? "0" : "1.25");
        if (d >= 0.01) {
            writeImage(v->gl, test::tempDir("animate") + "/gl.png");
            writeImage(v->traced, test::tempDir("animate") + "/traced.png");
        }
    }
    // The two moments are different pictures, in both views.
    EXPECT_GT(differing(early.gl, late.gl), 0.02);
    EXPECT_GT(differing(early.traced, late.traced), 0.02);
}

}  // namespace
}  // namespace specula::gui
