// The GL view at a simulation time shows what the tracer traces at that time:
// the generated animated scene (tests/animated_scene.h: an AnimationPath, a
// Sequence, a callback-driven Switch), rendered by OSG's GL pipeline through
// the workbench's GlViewport and by the tracer from the same camera, at two
// times, agree in coverage and colour; the two times differ. The
// workbench's Play / Pause moves the time and holds it, and the trace
// follows the paused moment.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/gui/gl_viewport.h"
#include "app/gui/workbench.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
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

namespace specula::gui {
namespace {

/// Red (the mover) at world (x, 1.5) of an image of `s`.
bool redAt(const Image& img, const RenderSettings& s, double x) {
    const Vec3 c = img.at(::specula::test::pixelColumn(s, x), ::specula::test::pixelRow(s, 1.5));
    return c.x > 0.9f && c.y < 0.1f && c.z < 0.1f;
}

// The GL view's Play / Pause button, clicked as a pointer does: playing, the
// simulation time follows the frames and the GL view's pose moves with it;
// paused, the time stays where it was over further frames, and the trace
// that then completes is the committed animated scene (tests/animated.osgt)
// rendered by the engine alone at that time, with the mover where its path
// puts it by hand (x = -2 + 2t), as the GL view shows it.
TEST(GuiAnimation, PlayAdvancesPauseHoldsAndTheTraceShowsThePausedTime) {
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)";
    const std::string path = ::specula::test::sourcePath("tests/animated.osgt");
    WorkbenchOptions o;
    o.scene = path;
    o.settings = ::specula::test::animatedSceneSettings(0);
    o.windowWidth = 1280;
    o.windowHeight = 720;
    o.waitWhenIdle = false;
    Workbench wb(o);
    ASSERT_TRUE(test::runUntilDone(wb)) << wb.session().state().log.lastError();
    AppState& app = wb.session().state();
    ASSERT_EQ(app.live.time, 0.0);
    ASSERT_FALSE(app.view.playing);
    wb.frame();
    Image atStart;
    ASSERT_TRUE(wb.glView().readColor(atStart));
    wb.glView().dirtyOsgState();
    ASSERT_TRUE(redAt(atStart, app.live, ::specula::test::moverX(0)));

    auto button = [&] {
        auto it = notedControls().find("Play / Pause");
        EXPECT_NE(it, notedControls().end()) << "the GL view drew no Play / Pause button";
        return it == notedControls().end() ? ControlRect{} : it->second;
    };
    test::click(wb, button());
    ASSERT_TRUE(app.view.playing) << "clicking Play did not start playing";
    for (int i = 0; i < 600 && app.live.time < 0.4; ++i) wb.frame();
    const double played = app.live.time;
    ASSERT_GE(played, 0.4) << "600 frames of playing did not advance the simulation time to 0.4 s";
    wb.frame();
    wb.frame();
    EXPECT_GT(app.live.time, played) << "the time stopped while playing";
    Image moving;
    ASSERT_TRUE(wb.glView().readColor(moving));
    wb.glView().dirtyOsgState();
    // The mover (0.8 x 0.8 of the 9.7 x 7.3 view) leaves its place and covers another: about 1.8%.
    EXPECT_GT(differing(atStart, moving), 0.01) << "the GL view's pose did not change while playing";
    EXPECT_FALSE(redAt(moving, app.live, ::specula::test::moverX(0))) << "the GL view's mover did not move";

    test::click(wb, button());
    ASSERT_FALSE(app.view.playing) << "clicking Pause did not stop playing";
    const double paused = app.edit.time;
    for (int i = 0; i < 30; ++i) wb.frame();
    EXPECT_EQ(app.edit.time, paused) << "the time moved while paused";
    ASSERT_TRUE(test::runUntilDone(wb));
    EXPECT_EQ(app.edit.time, paused);
    ASSERT_EQ(app.live.time, paused) << "the trace is not of the paused time";
    std::printf("[   info   ] paused at t = %.4f s\n", paused);

    const RenderSettings& s = app.live;
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(loadSceneFile(path).get(), path, s), &why))
        << "the trace after Pause differs from the scene posed at t = " << paused << ": " << why;
    EXPECT_TRUE(redAt(app.result, s, ::specula::test::moverX(paused))) << "the traced mover is not at its path's x";
    EXPECT_FALSE(redAt(app.result, s, ::specula::test::moverX(0)));
    Image shown;
    ASSERT_TRUE(wb.glView().readColor(shown));
    wb.glView().dirtyOsgState();
    EXPECT_TRUE(redAt(shown, s, ::specula::test::moverX(paused))) << "the GL view's mover is not at its path's x";
    EXPECT_LT(differing(shown, app.result), 0.01) << "the GL view and the trace show different moments";
}

}  // namespace
}  // namespace specula::gui
