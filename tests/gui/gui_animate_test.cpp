// The workbench traces the simulation time it shows: a new time (the GL
// view's slider, or Play) re-poses the graph, re-extracts and restarts the
// trace, whose image is then the engine's render at that time; the copied
// command line carries --time.
#include <gtest/gtest.h>

#include "app/gui/session.h"
#include "tests/animated_scene.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

TEST(GuiAnimation, TheTraceFollowsTheSimulationTime) {
    const RenderSettings rs = ::specula::test::animatedSceneSettings(0);
    Session s(rs);
    ASSERT_TRUE(s.openGraph(::specula::test::makeAnimatedScene(), "animated"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    std::string why;
    for (double t : {1.25, 0.75}) {
        SCOPED_TRACE("t = " + std::to_string(t));
        app.edit.time = t;  // what the slider sets
        s.update();
        ASSERT_TRUE(s.waitForRender(60));
        EXPECT_EQ(app.live.time, t);
        osg::ref_ptr<osg::Group> fresh = ::specula::test::makeAnimatedScene();
        EXPECT_TRUE(test::sameImage(app.result, test::engineRender(fresh.get(), "animated", app.live), &why)) << why;
    }
    EXPECT_NE(s.commandLine("out.png").find("--time 0.75"), std::string::npos) << s.commandLine("out.png");
}

}  // namespace
}  // namespace specula::gui
