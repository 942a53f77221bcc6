// A slow GL view waits for the traced image: when the GL view's last redraw
// took longer than WorkbenchOptions::slowGlRedraw, an edit's traced image
// reaches the screen before the GL view draws the edited graph, and the GL
// view draws it in the frames after. With the threshold out of reach the GL
// view draws in the edit's own frame, as before.
#include <gtest/gtest.h>

#include <cstdlib>

#include "app/gui/workbench.h"
#include "core/scene/graph_edits.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

struct EditFrames {
    int glDrawsBeforeImage = 0;  // GL redraws between the edit and the traced image on screen
    bool imageShown = false;
    int glDrawsAfterImage = 0;  // within the frames after it
};

EditFrames editAndWatch(double slowGlRedraw) {
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = 160;
    o.settings.height = 90;
    o.windowWidth = 1280;
    o.windowHeight = 720;
    o.waitWhenIdle = false;
    o.slowGlRedraw = slowGlRedraw;
    Workbench wb(o);
    EditFrames r;
    if (!test::runUntilDone(wb)) return r;
    for (int i = 0; i < 20 && wb.glView().pendingRedraw(); ++i) wb.frame();
    AppState& app = wb.session().state();
    for (const LightNode& l : findLights(app.doc->root.get()))
        if (osg::Light* light = l.source->getLight()) light->setDiffuse(light->getDiffuse() * 0.5f);
    wb.commands().sceneEdited(EditScope::Shading);
    const int gl0 = wb.glView().framesDrawn();
    const uint64_t job0 = wb.session().lastJob();
    // Shown: every pixel of the edit's job uploaded (one full-resolution pass).
    const uint64_t pixels0 = wb.resultView().uploadedPixels(), all = uint64_t(o.settings.width) * o.settings.height;
    for (int i = 0; i < 2000 && !r.imageShown; ++i) {
        wb.frame();
        r.imageShown = wb.session().lastJob() != job0 && wb.resultView().uploadedPixels() - pixels0 >= all;
    }
    r.glDrawsBeforeImage = wb.glView().framesDrawn() - gl0;
    const int gl1 = wb.glView().framesDrawn();
    for (int i = 0; i < 5; ++i) wb.frame();
    r.glDrawsAfterImage = wb.glView().framesDrawn() - gl1;
    EXPECT_FALSE(wb.glView().pendingRedraw());
    EXPECT_EQ(wb.glDeferrals() > 0, slowGlRedraw <= 0);
    return r;
}

TEST(GuiGlDefer, ASlowGlViewDrawsTheEditAfterItsTracedImage) {
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)";
    // Every redraw counts as slow: the traced image comes first.
    const EditFrames slow = editAndWatch(0.0);
    ASSERT_TRUE(slow.imageShown);
    EXPECT_EQ(slow.glDrawsBeforeImage, 0) << "the GL view redrew before the edit's traced image was shown";
    EXPECT_GE(slow.glDrawsAfterImage, 1) << "the GL view never drew the edited graph";
    // No redraw is slow: the GL view draws in the edit's frame.
    const EditFrames fast = editAndWatch(1e9);
    ASSERT_TRUE(fast.imageShown);
    EXPECT_GE(fast.glDrawsBeforeImage, 1);
}

}  // namespace
}  // namespace specula::gui
