// Discoverability under X (Xvfb + Mesa): the Help menu opens with the
// controls and the ray colours, `--debug-ui` alone brings the ImGui demo,
// and the result view shows the depth hint on the glass scene.
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <cstdlib>

#include "app/gui/workbench.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)"

WorkbenchOptions options(const std::string& scene = test::defaultScene()) {
    WorkbenchOptions o;
    o.scene = scene;
    o.settings.width = 160;
    o.settings.height = 90;
    o.windowWidth = 1280;
    o.windowHeight = 720;
    o.waitWhenIdle = false;
    return o;
}

using test::click;

TEST(XDiscover, HelpMenuShowsTheControlsAndTheRayColours) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(test::runUntilDone(wb));
    wb.frame();
    EXPECT_EQ(notedTexts().count("Help.controls"), 0u) << "the Help menu is open before it was clicked";
    auto it = notedControls().find("Help menu");
    std::string noted;
    for (const auto& [name, rect] : notedControls()) noted += " '" + name + "'";
    ASSERT_NE(it, notedControls().end()) << "no Help menu in the menu bar; noted:" << noted;
    click(wb, it->second);
    ASSERT_EQ(notedTexts().count("Help.controls"), 1u) << "clicking Help did not open it";
    const std::string controls = notedTexts().at("Help.controls");
    for (const char* word : {"orbit", "pan", "zoom", "wipe", "buffers", "pick", "undo"})
        EXPECT_NE(controls.find(word), std::string::npos) << "the Help menu does not mention " << word;
    const std::string legend = notedTexts().at("Help.legend");
    for (auto [type, name] :
         {std::pair{RaySegment::Type::Primary, "primary ray"}, std::pair{RaySegment::Type::Reflection, "reflection"},
          std::pair{RaySegment::Type::Refraction, "refraction (glass)"},
          std::pair{RaySegment::Type::ShadowLit, "shadow ray, light reached"},
          std::pair{RaySegment::Type::ShadowBlocked, "shadow ray, blocked"}}) {
        const osg::Vec4 c = rayColour(type);
        char line[96];
        std::snprintf(line, sizeof line, "%s %.2f %.2f %.2f\n", name, c.r(), c.g(), c.b());
        EXPECT_NE(legend.find(line), std::string::npos) << "the legend lacks '" << line << "' (the GL view's colour)";
    }
}

bool demoShown() {
    ImGuiWindow* w = ImGui::FindWindowByName("Dear ImGui Demo");
    return w && w->WasActive;
}

TEST(XDiscover, TheImGuiDemoNeedsDebugUi) {
    REQUIRE_DISPLAY();
    for (bool debug : {false, true}) {
        WorkbenchOptions o = options("");
        o.debugMenu = debug;
        Workbench wb(o);
        wb.session().state().panels.demo = true;  // as an ini file or the View menu would
        for (int i = 0; i < 4; ++i) wb.frame();
        EXPECT_EQ(demoShown(), debug) << (debug ? "--debug-ui did not show the demo"
                                                : "the demo shows without --debug-ui");
    }
}

TEST(XDiscover, TheResultViewHintsAtTheDepthThatShowsTheGlass) {
    REQUIRE_DISPLAY();
    WorkbenchOptions o = options(std::string(SPECULA_SOURCE_DIR) + "/scenes/glass.osgt");
    o.settings.depth = 2;
    Workbench wb(o);
    ASSERT_TRUE(test::runUntilDone(wb));
    for (int i = 0; i < 2; ++i) wb.frame();
    AppState& app = wb.session().state();
    ASSERT_TRUE(app.depthHint);
    const int suggested = app.depthHint->suggested;
    EXPECT_NE(wb.resultView().hint.find("raise depth to " + std::to_string(suggested)), std::string::npos)
        << "result view shows: '" << wb.resultView().hint << "'";
    app.edit.depth = suggested;  // what the hint's "Set depth" button does
    wb.frame();
    ASSERT_TRUE(test::runUntilDone(wb));
    for (int i = 0; i < 2; ++i) wb.frame();
    EXPECT_EQ(app.live.depth, suggested);
    EXPECT_EQ(wb.resultView().hint, "") << "the hint stays at the depth it suggested";
}

}  // namespace
}  // namespace specula::gui
