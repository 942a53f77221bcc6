// Idle cost under X: with nothing changing and no render running, the
// workbench sleeps in glfwWaitEventsTimeout instead of drawing frames; an
// event (here an empty one, as the background jobs post) wakes it at once.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "app/gui/workbench.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

TEST(GuiIdle, NoRedrawForTwoSecondsWithoutInputAndAWakeDrawsAtOnce) {
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)";
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = 160;
    o.settings.height = 90;
    o.windowWidth = 1280;
    o.windowHeight = 720;
    o.waitWhenIdle = true;
    Workbench wb(o);
    ASSERT_TRUE(test::runUntilDone(wb));
    // The frames that settle after the render (uploads, GL view) come first.
    for (int i = 0; i < 200 && !wb.waitingForEvents(); ++i) wb.frame();
    ASSERT_TRUE(wb.waitingForEvents()) << "still drawing after the render finished";

    const uint64_t before = wb.framesDrawn();
    const double t0 = nowSeconds();
    static constexpr double kQuiet = 2.5;
    std::thread waker([] {
        std::this_thread::sleep_for(std::chrono::duration<double>(kQuiet));
        glfwPostEmptyEvent();
    });
    wb.frame();  // sleeps until the empty event, then draws one frame
    const double woke = wb.lastDrawStart();
    waker.join();
    EXPECT_EQ(wb.framesDrawn() - before, 1u);
    EXPECT_GE(woke - t0, 2.0) << "a frame was drawn " << woke - t0 << " s into the quiet period";
    EXPECT_LT(woke - t0, kQuiet + 1.0) << "the wake-up was not taken at once";

    // A render finishing wakes it too: a restart, then frames until done, then idle again.
    wb.commands().restartRender();
    ASSERT_TRUE(test::runUntilDone(wb));
    EXPECT_EQ(wb.session().state().progress.state, RenderState::Done);
}

}  // namespace
}  // namespace specula::gui
