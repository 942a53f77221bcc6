// Every panel draws for several frames in an ImGui context with no window,
// with and without a scene, expanded and collapsed.
#include "app/gui/scene_edits.h"
#include "panels/inspector_panel.h"
#include "panels/light_panel.h"
#include "panels/log_panel.h"
#include "panels/material_panel.h"
#include "panels/render_settings_panel.h"
#include "panels/scene_tree_panel.h"
#include "panels/timings_panel.h"
#include "tests/gui/gui_test_util.h"

#include <gtest/gtest.h>
#include <imgui.h>

namespace specula::gui {
namespace {

struct PanelInfo {
    const char* window;
    void (*draw)(AppState&, Commands&);
};

const PanelInfo kPanels[] = {
    {"Scene", scene_tree_panel::draw},     {"Lights", light_panel::draw},   {"Material", material_panel::draw},
    {"Render Settings", render_settings_panel::draw}, {"Timings", timings_panel::draw}, {"###Log", log_panel::draw},
};

void drawAll(test::HeadlessImGui& ui, AppState& app, Commands& cmd, int frames, bool collapsed = false) {
    for (int f = 0; f < frames; ++f)
        ui.frame([&] {
            for (const PanelInfo& p : kPanels) {
                ImGui::SetNextWindowCollapsed(collapsed, ImGuiCond_Always);
                p.draw(app, cmd);
            }
            // The ray inspector (issue 7) takes its tree from the application.
            ImGui::SetNextWindowCollapsed(collapsed, ImGuiCond_Always);
            inspector_panel::draw(app.inspected.get(), app.inspectorView, &app.panels.inspector,
                                  app.inspectedBefore.get());
        });
    for (const PanelInfo& p : kPanels) EXPECT_TRUE(ui.windowDrawn(p.window)) << p.window;
    EXPECT_TRUE(ui.windowDrawn("Ray inspector"));
}

TEST(GuiPanels, DrawWithoutScene) {
    test::HeadlessImGui ui;
    Session s;
    Commands cmd;
    drawAll(ui, s.state(), cmd, 5);
    drawAll(ui, s.state(), cmd, 3, true);
    // With nothing loaded, no panel asks for work that needs a scene.
    for (const Command& c : cmd.list()) {
        EXPECT_NE(c.kind, Command::Kind::SceneEdited);
        EXPECT_NE(c.kind, Command::Kind::AddLight);
    }
}

TEST(GuiPanels, DrawWithSceneSelectionAndHistory) {
    test::HeadlessImGui ui;
    RenderSettings rs;
    rs.width = 96;
    rs.height = 54;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    Commands cmd;
    drawAll(ui, app, cmd, 5);

    // A selected drawable (the material panel's full form), a light, a picked pixel.
    for (const DrawableRecord& d : app.scene->drawables)
        if (d.pathString.find("Mirror") != std::string::npos) app.selection.set(d.nodePath);
    ASSERT_FALSE(app.selection.empty());
    app.revealSelection = true;
    s.pickPixel(48, 27);
    ASSERT_NE(app.inspected, nullptr);
    drawAll(ui, app, cmd, 5);
    std::vector<LightNode> lights = findLights(app.doc->root.get());
    ASSERT_FALSE(lights.empty());
    app.selection.set(lights[0].path);
    drawAll(ui, app, cmd, 3);
    drawAll(ui, app, cmd, 3, true);

    // A second render in the history, errors and warnings in the log.
    app.log.warning("a warning");
    app.log.error("an error");
    s.restart();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_GE(app.history.records().size(), 2u);
    drawAll(ui, app, cmd, 5);
    // Drawing alone edits nothing.
    for (const Command& c : cmd.list()) EXPECT_NE(c.kind, Command::Kind::SceneEdited);
    EXPECT_FALSE(app.doc->dirty);
}

TEST(GuiPanels, SceneTreeShowsTriangleCounts) {
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    const AppState& app = s.state();
    // The root's count is every triangle; each drawable's is its own.
    auto it = app.subtreeTriangles.find(app.doc->root.get());
    ASSERT_NE(it, app.subtreeTriangles.end());
    EXPECT_EQ(it->second, app.scene->triangleCount());
    for (const DrawableRecord& d : app.scene->drawables)
        EXPECT_EQ(app.subtreeTriangles.at(d.drawable.get()), d.triangleCount) << d.pathString;
}

}  // namespace
}  // namespace specula::gui
