// The layout under X (Xvfb + Mesa): panels tile the window at two screen
// sizes, follow a resize until the user moves one, stay reachable when the
// ini file puts them off-screen, and their main controls are on screen.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "app/gui/workbench.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)"

const char* const kPanels[] = {"Scene",   "Material", "Ray inspector", "GL View",         "Result",
                               "Timings", "Log",      "Lights",        "Render Settings", "Transform"};
// The controls the panels report as their main ones (noteControl).
const char* const kControls[] = {"render progress", "Restart render", "Cancel render", "timing figures", "Add light"};

WorkbenchOptions options(int w, int h) {
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = 160;
    o.settings.height = 90;
    o.windowWidth = w;
    o.windowHeight = h;
    o.waitWhenIdle = false;
    return o;
}

ImGuiWindow* windowNamed(const std::string& name) {
    if (ImGuiWindow* w = ImGui::FindWindowByName(name.c_str())) return w;
    return ImGui::FindWindowByName(("###" + name).c_str());
}

bool inside(ImVec2 min, ImVec2 max, ImVec2 boxMin, ImVec2 boxMax) {
    return min.x >= boxMin.x - 0.5f && min.y >= boxMin.y - 0.5f && max.x <= boxMax.x + 0.5f && max.y <= boxMax.y + 0.5f;
}

/// Frames until ImGui's display is w x h (a resize reaches GLFW asynchronously).
void framesAt(Workbench& wb, int w, int h) {
    for (int i = 0; i < 200; ++i) {
        wb.frame();
        ImVec2 d = ImGui::GetIO().DisplaySize;
        if (int(d.x) == w && int(d.y) == h) break;
    }
    for (int i = 0; i < 4; ++i) wb.frame();  // tiling, then a settled frame
    ASSERT_EQ(int(ImGui::GetIO().DisplaySize.x), w);
    ASSERT_EQ(int(ImGui::GetIO().DisplaySize.y), h);
}

/// Every panel's title bar and body inside the viewport (below the menu bar),
/// and every main control visible inside its window and the viewport.
void expectReachable(const std::string& when) {
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    const float top = ImGui::GetFrameHeight();
    for (const char* name : kPanels) {
        ImGuiWindow* w = windowNamed(name);
        ASSERT_NE(w, nullptr) << name;
        ASSERT_TRUE(w->WasActive) << name << " not drawn " << when;
        ImRect title = w->TitleBarRect();
        EXPECT_TRUE(inside(title.Min, title.Max, ImVec2(0, top), d))
            << name << "'s title bar at " << title.Min.x << "," << title.Min.y << " - " << title.Max.x << ","
            << title.Max.y << " is not inside " << d.x << "x" << d.y << " " << when;
        EXPECT_TRUE(inside(w->Pos, ImVec2(w->Pos.x + w->Size.x, w->Pos.y + w->Size.y), ImVec2(0, top), d))
            << name << " at " << w->Pos.x << "," << w->Pos.y << " size " << w->Size.x << "x" << w->Size.y
            << " leaves the viewport " << when;
    }
    for (const char* c : kControls) {
        auto it = notedControls().find(c);
        ASSERT_NE(it, notedControls().end()) << c << " was not drawn " << when;
        const ControlRect& r = it->second;
        EXPECT_TRUE(inside(r.min, r.max, r.clipMin, r.clipMax))
            << c << " (" << r.min.x << "," << r.min.y << " - " << r.max.x << "," << r.max.y
            << ") is scrolled or cut out of " << r.window << " (visible " << r.clipMin.x << "," << r.clipMin.y << " - "
            << r.clipMax.x << "," << r.clipMax.y << ") " << when;
        EXPECT_TRUE(inside(r.min, r.max, ImVec2(0, 0), d)) << c << " is off-screen " << when;
    }
    // No label cut at the right edge: the settings panels' content is no
    // wider than the window.
    for (const char* name : {"Render Settings", "Lights", "Timings"}) {
        ImGuiWindow* w = windowNamed(name);
        EXPECT_LE(w->ContentSize.x, w->ContentRegionRect.GetWidth() + 1.f)
            << name << "'s content is " << w->ContentSize.x << " wide in " << w->ContentRegionRect.GetWidth()
            << " (something is cut at the right edge) " << when;
    }
}

/// The untouched panels tile the viewport: the right column ends at its right edge.
void expectTiled(const char* name) {
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    const float top = ImGui::GetFrameHeight();
    ImGuiWindow* w = windowNamed(name);
    ASSERT_NE(w, nullptr);
    LayoutRect t = tileFor(name, d, top);
    EXPECT_FLOAT_EQ(w->Pos.x, t.x) << name;
    EXPECT_FLOAT_EQ(w->Pos.y, t.y) << name;
    EXPECT_FLOAT_EQ(w->SizeFull.x, t.w) << name;
    EXPECT_FLOAT_EQ(w->SizeFull.y, t.h) << name;
}

struct Size {
    int w, h, w2, h2;
};

class GuiLayout : public ::testing::TestWithParam<Size> {};

TEST_P(GuiLayout, PanelsTileTheViewportFollowAResizeAndStayReachable) {
    REQUIRE_DISPLAY();
    const Size s = GetParam();
    Workbench wb(options(s.w, s.h));
    ASSERT_TRUE(test::runUntilDone(wb));
    framesAt(wb, s.w, s.h);
    expectReachable("at " + std::to_string(s.w) + "x" + std::to_string(s.h));
    for (const char* p : kPanels) expectTiled(p);
    ImGuiWindow* settings = ImGui::FindWindowByName("Render Settings");
    EXPECT_FLOAT_EQ(settings->Pos.x + settings->SizeFull.x, float(s.w));
    EXPECT_FLOAT_EQ(settings->Pos.y + settings->SizeFull.y, float(s.h));

    // The user moves the log far right and down (as a drag does, between frames).
    ImGui::SetWindowPos("###Log", ImVec2(float(s.w) - 200.f, float(s.h) - 150.f));
    wb.frame();
    EXPECT_TRUE(wb.layout().userPlaced("Log"));
    EXPECT_FALSE(wb.layout().userPlaced("Timings"));

    glfwSetWindowSize(wb.window(), s.w2, s.h2);
    framesAt(wb, s.w2, s.h2);
    const std::string after = "after a resize to " + std::to_string(s.w2) + "x" + std::to_string(s.h2);
    expectReachable(after);
    for (const char* p : kPanels)
        if (std::string(p) != "Log") expectTiled(p);
    // Where the user put it, but inside the smaller or larger viewport.
    ImGuiWindow* log = windowNamed("Log");
    EXPECT_LE(log->Pos.x + log->Size.x, float(s.w2)) << after;

    // View > Reset layout: the log is tiled again.
    wb.layout().reset();
    for (int i = 0; i < 3; ++i) wb.frame();
    EXPECT_FALSE(wb.layout().userPlaced("Log"));
    expectTiled("Log");
}

INSTANTIATE_TEST_SUITE_P(Screens, GuiLayout,
                         ::testing::Values(Size{1280, 720, 1920, 1080}, Size{1920, 1080, 1280, 720}),
                         [](const auto& info) {
                             return std::to_string(info.param.w) + "x" + std::to_string(info.param.h);
                         });

// An ini file with one panel the user placed off-screen and one off-screen
// panel it did not: both come back inside, the user's keeps its size.
TEST(GuiLayoutIni, OffScreenPanelsFromTheIniFileAreBroughtBack) {
    REQUIRE_DISPLAY();
    for (Size s : {Size{1280, 720, 0, 0}, Size{1920, 1080, 0, 0}}) {
        const std::string ini = test::tempDir("layout-ini") + "/workbench.ini";
        std::ofstream(ini) << "[Window][Timings]\nPos=5000,4000\nSize=420,260\nCollapsed=0\n\n"
                              "[Window][Lights]\nPos=-3000,-900\nSize=300,300\nCollapsed=0\n\n"
                              "[SpeculaLayout][Placed]\nTimings=1\n\n";
        WorkbenchOptions o = options(s.w, s.h);
        o.iniPath = ini;
        Workbench wb(o);
        ASSERT_TRUE(test::runUntilDone(wb));
        framesAt(wb, s.w, s.h);
        const std::string when =
            "after loading an ini with off-screen panels at " + std::to_string(s.w) + "x" + std::to_string(s.h);
        expectReachable(when);
        EXPECT_TRUE(wb.layout().userPlaced("Timings"));
        ImGuiWindow* timings = ImGui::FindWindowByName("Timings");
        EXPECT_FLOAT_EQ(timings->SizeFull.x, 420.f) << when;
        EXPECT_FLOAT_EQ(timings->Pos.x + 420.f, float(s.w)) << "pushed back just inside the right edge " << when;
        expectTiled("Lights");
    }
}

// With no size asked for, the window fits the monitor it opens on.
TEST(GuiLayoutIni, DefaultWindowFitsTheMonitor) {
    REQUIRE_DISPLAY();
    Workbench wb(options(0, 0));
    const GLFWvidmode* mode = glfwGetVideoMode(glfwGetPrimaryMonitor());
    ASSERT_NE(mode, nullptr);
    int w = 0, h = 0;
    glfwGetWindowSize(wb.window(), &w, &h);
    EXPECT_LE(w, mode->width);
    EXPECT_LE(h, mode->height);
    EXPECT_GE(w, mode->width / 2);
    EXPECT_GE(h, mode->height / 2);
}

}  // namespace
}  // namespace specula::gui
