// The result view's AOV buffers in the session, without a window: computed
// on the AovRunner's thread with the render's accelerator (Embree and the
// OSG kd-tree), equal to core/aov's buffers of the same graph and settings,
// recomputed after an edit, dropped when no buffer is selected, and stopped
// before a structural edit of the graph.
#include <gtest/gtest.h>

#include <osg/LightSource>

#include "app/gui/scene_edits.h"
#include "core/base/thread_pool.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

RenderSettings small(AccelKind accel = AccelKind::Embree) {
    RenderSettings s = test::sized(120, 68);
    s.accel = accel;
    return s;
}

std::vector<uint8_t> engineAov(osg::Node* root, const RenderSettings& s, AovKind kind) {
    PreparedScene ps = prepareSceneGraph(root, "engine", s);
    ThreadPool pool(s.threads);
    AovBuffers b;
    EXPECT_TRUE(computeAovs(ps.scene, *ps.accel, s, pool, b));
    return toRGB8(aovImage(b, kind, AovEncoding::Display));
}

class GuiAov : public ::testing::TestWithParam<AccelKind> {};

TEST_P(GuiAov, BuffersEqualTheEnginesAndFollowAnEdit) {
    Session s(small(GetParam()));
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    EXPECT_FALSE(app.aov.computing) << "an AOV pass with no buffer selected";
    for (AovKind k : {AovKind::Normal, AovKind::Rays, AovKind::ObjectId}) {
        SCOPED_TRACE(toString(k));
        app.view.buffer = k;
        ASSERT_TRUE(s.waitForAov(120)) << app.log.lastError();
        EXPECT_EQ(app.aov.scene, app.scene);
        EXPECT_EQ(app.aov.shownKind, k);
        EXPECT_TRUE(toRGB8(app.aov.shown) == engineAov(app.doc->root.get(), app.live, k));
    }
    // Switching buffers re-encodes the same computation.
    const AovBuffers* computed = app.aov.buffers.get();
    app.view.buffer = AovKind::Depth;
    s.update();
    EXPECT_EQ(app.aov.buffers.get(), computed);
    EXPECT_EQ(app.aov.shownKind, AovKind::Depth);

    // A light edit: a new extraction, so the rays buffer (shadow rays of a
    // light switched off are not cast) is computed again.
    app.view.buffer = AovKind::Rays;
    s.update();
    const std::vector<uint8_t> before = toRGB8(app.aov.shown);
    const uint64_t shadowBefore = app.aov.buffers->counts.shadow;
    setLightEnabledAtRoot(app.doc->root.get(), 1, false);
    s.sceneEdited(EditScope::Shading);
    EXPECT_FALSE(app.aovCurrent()) << "the buffers of the old extraction still count as current";
    ASSERT_TRUE(s.waitForAov(120));
    EXPECT_NE(app.aov.buffers.get(), computed);
    const std::vector<uint8_t> after = toRGB8(app.aov.shown);
    EXPECT_LT(app.aov.buffers->counts.shadow, shadowBefore) << "switching a light off cast as many shadow rays";
    EXPECT_FALSE(after == before) << "switching a light off did not change the rays buffer";
    EXPECT_TRUE(after == engineAov(app.doc->root.get(), app.live, AovKind::Rays));

    // Nothing selected: a computation in flight is dropped.
    s.sceneEdited(EditScope::Shading);
    ASSERT_TRUE(s.waitForRender(120));
    EXPECT_TRUE(app.aov.computing || app.aovCurrent());
    app.view.buffer.reset();
    s.update();
    EXPECT_FALSE(app.aov.computing);
    EXPECT_FALSE(s.aovRunner().running());
}

INSTANTIATE_TEST_SUITE_P(Accels, GuiAov, ::testing::Values(AccelKind::Embree, AccelKind::KdTree),
                         [](const auto& i) { return std::string(toString(i.param)); });

// Adding and removing lights while a buffer is being computed with the
// kd-tree accelerator (which traces the graph's drawables itself): no pass
// survives the edit and the buffers afterwards are the edited graph's.
// (Ran clean under the ThreadSanitizer build. The stop before the graph
// changes is not what this checks: the new render job stops the pass too,
// and with it alone TSan reported nothing either.)
TEST(GuiAovStructural, AddAndRemoveLightStopTheAovPassFirst) {
    Session s(small(AccelKind::KdTree));
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    app.view.buffer = AovKind::Rays;
    int inFlight = 0;
    for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE(s.waitForRender(120));  // its update() starts the AOV pass of this extraction
        const bool computing = app.aov.computing;
        inFlight += computing;
        Commands cmd;
        if (i % 2 == 0) {
            cmd.addLight();
        } else {
            osg::LightSource* last = nullptr;
            for (const LightNode& l : findLights(app.doc->root.get())) last = l.source.get();
            ASSERT_NE(last, nullptr);
            cmd.removeLight(last);
        }
        s.execute(cmd);
        EXPECT_EQ(app.log.errorCount(), 0u) << app.log.lastError();
        if (computing) EXPECT_FALSE(s.aovRunner().running()) << "the AOV pass still runs after the structural edit";
    }
    std::printf("AOV pass in flight at %d of 6 structural edits\n", inFlight);
    EXPECT_GT(inFlight, 0) << "no edit met an AOV pass in flight: the test did not test";
    ASSERT_TRUE(s.waitForAov(120));
    EXPECT_TRUE(toRGB8(app.aov.shown) == engineAov(app.doc->root.get(), app.live, AovKind::Rays));
}

}  // namespace
}  // namespace specula::gui
