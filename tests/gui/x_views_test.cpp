// The result view's exposure and the GL view's selection highlight, in the
// real window (Xvfb + Mesa).
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "app/gui/workbench.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

using test::runUntilDone;

WorkbenchOptions options() {
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = 160;
    o.settings.height = 90;
    o.waitWhenIdle = false;
    return o;
}

#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)"

// +1 EV shows every value doubled (then clamped to a byte) with one full
// re-upload; back at 0 EV the texture holds `specula render`'s bytes again.
TEST(GuiViews, ExposureScalesTheShownBytes) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    const Image img = app.result;
    std::vector<uint8_t> expected;
    for (const Vec3& v : img.pixels)
        for (float c : {v.x, v.y, v.z}) expected.push_back(toByte(2.f * c));
    const uint64_t rects = wb.resultView().uploadedRects();
    app.view.exposure = 1.f;
    wb.frame();
    EXPECT_EQ(wb.resultView().uploadedRects() - rects, 1u) << "an exposure change is one full upload";
    std::vector<uint8_t> tex;
    int w = 0, h = 0;
    ASSERT_TRUE(wb.resultView().readTexture(tex, w, h));
    wb.glView().dirtyOsgState();
    ASSERT_EQ(w, img.width);
    EXPECT_TRUE(tex == expected) << "+1 EV is not the doubled value";
    EXPECT_FALSE(tex == toRGB8(img));
    app.view.exposure = 0.f;
    wb.frame();
    ASSERT_TRUE(wb.resultView().readTexture(tex, w, h));
    wb.glView().dirtyOsgState();
    EXPECT_TRUE(tex == toRGB8(img));
}

// Selecting a node draws its drawables as a yellow wireframe over the GL
// view; clearing the selection gives back exactly the image before.
TEST(GuiViews, SelectionIsHighlightedInTheGlView) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    for (int i = 0; i < 3; ++i) wb.frame();
    Image before;
    ASSERT_TRUE(wb.glView().readColor(before));
    wb.glView().dirtyOsgState();
    const DrawableRecord* sphere = test::drawableNamed(app, "ShinySphere");
    ASSERT_NE(sphere, nullptr);
    app.selection.set(test::linkOf(app, sphere).nodePath);
    for (int i = 0; i < 2; ++i) wb.frame();
    Image selected;
    ASSERT_TRUE(wb.glView().readColor(selected));
    wb.glView().dirtyOsgState();
    size_t yellow = 0, changed = 0;
    for (size_t i = 0; i < selected.pixels.size(); ++i) {
        const Vec3 &a = before.pixels[i], &b = selected.pixels[i];
        if (a == b) continue;
        ++changed;
        if (std::fabs(b.x - 1.f) < 0.05f && std::fabs(b.y - 0.85f) < 0.05f && b.z < 0.2f) ++yellow;
    }
    EXPECT_GT(yellow, 20u) << "no highlight wireframe";
    EXPECT_EQ(yellow, changed) << "the highlight changed pixels to something else than its colour";
    app.selection.clear();
    for (int i = 0; i < 2; ++i) wb.frame();
    Image after;
    ASSERT_TRUE(wb.glView().readColor(after));
    wb.glView().dirtyOsgState();
    std::string why;
    EXPECT_TRUE(test::sameImage(before, after, &why)) << why;
}

// The layout is kept in the ini file: written when the workbench closes,
// and the position there of a window the user placed is where the next
// session puts it.
TEST(GuiViews, LayoutIsKeptInTheIniFile) {
    REQUIRE_DISPLAY();
    const std::string ini = test::tempDir("ini") + "/workbench.ini";
    WorkbenchOptions o = options();
    o.iniPath = ini;
    {
        Workbench wb(o);
        ASSERT_TRUE(runUntilDone(wb));
        for (int i = 0; i < 3; ++i) wb.frame();
    }
    std::stringstream text;
    text << std::ifstream(ini).rdbuf();
    std::string s = text.str();
    for (const char* w : {"[Window][Timings]", "[Window][GL View]", "[Window][Result]", "[Window][Ray inspector]"})
        EXPECT_NE(s.find(w), std::string::npos) << w << " not in " << ini;
    // Move the timings window in the file.
    std::regex timingsPos(R"((\[Window\]\[Timings\]\nPos=)-?\d+,-?\d+)");
    ASSERT_TRUE(std::regex_search(s, timingsPos)) << s;
    s = std::regex_replace(s, timingsPos, "$01123,456");
    // As if the user had placed it there (untouched panels follow the tiling).
    s += "\n[SpeculaLayout][Placed]\nTimings=1\n";
    std::ofstream(ini) << s;
    {
        Workbench wb(o);
        for (int i = 0; i < 3; ++i) wb.frame();
        ImGuiWindow* timings = ImGui::FindWindowByName("Timings");
        ASSERT_NE(timings, nullptr);
        EXPECT_EQ(timings->Pos.x, 123.f);
        EXPECT_EQ(timings->Pos.y, 456.f);
        ImGuiWindow* scene = ImGui::FindWindowByName("Scene");
        ASSERT_NE(scene, nullptr);
        EXPECT_FALSE(scene->Pos.x == 123.f && scene->Pos.y == 456.f);
    }
}

}  // namespace
}  // namespace specula::gui
