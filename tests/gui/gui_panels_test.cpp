// Every panel draws for several frames in an ImGui context with no window,
// with and without a scene, expanded and collapsed.
#include <gtest/gtest.h>
#include <imgui.h>

#include <set>

#include "app/gui/scene_edits.h"
#include "panels/inspector_panel.h"
#include "panels/light_panel.h"
#include "panels/log_panel.h"
#include "panels/material_panel.h"
#include "panels/render_settings_panel.h"
#include "panels/scene_tree_panel.h"
#include "panels/timings_panel.h"
#include "panels/tradeoff_panel.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

struct PanelInfo {
    const char* window;
    void (*draw)(AppState&, Commands&);
};

const PanelInfo kPanels[] = {
    {"Scene", scene_tree_panel::draw},  {"Lights", light_panel::draw},
    {"Material", material_panel::draw}, {"Render Settings", render_settings_panel::draw},
    {"Timings", timings_panel::draw},   {"###Log", log_panel::draw},
};

void drawAll(test::HeadlessImGui& ui, AppState& app, Commands& cmd, int frames, bool collapsed = false) {
    for (int f = 0; f < frames; ++f)
        ui.frame([&] {
            for (const PanelInfo& p : kPanels) {
                ImGui::SetNextWindowCollapsed(collapsed, ImGuiCond_Always);
                p.draw(app, cmd);
            }
            // The ray inspector takes its tree from the application.
            ImGui::SetNextWindowCollapsed(collapsed, ImGuiCond_Always);
            inspector_panel::draw(app, cmd);
            // The trade-off panel, with or without a finished sweep.
            ImGui::SetNextWindowCollapsed(collapsed, ImGuiCond_Always);
            tradeoff_panel::draw(app, cmd);
        });
    for (const PanelInfo& p : kPanels) EXPECT_TRUE(ui.windowDrawn(p.window)) << p.window;
    EXPECT_TRUE(ui.windowDrawn("Ray inspector"));
    EXPECT_TRUE(ui.windowDrawn("Trade-off"));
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
    for (size_t i = 0; i < app.scene->drawables.size(); ++i)
        if (app.scene->drawables[i].pathString().find("Mirror") != std::string::npos)
            app.selection.set(app.graph->drawables[i].nodePath);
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

// Hovering a ray's node in the inspector's tree names that ray (and, over
// a light's row, that light) for the GL view to thicken; nothing elsewhere.
TEST(GuiPanels, HoveringAnInspectorNodeNamesItsRay) {
    test::HeadlessImGui ui(1280, 1000);
    RenderSettings rs;
    rs.width = 96;
    rs.height = 54;
    Session s(rs);
    test::loadAndRender(s, std::string(SPECULA_SOURCE_DIR) + "/scenes/two-mirrors.osgt");
    AppState& app = s.state();
    // A pixel with a secondary ray, so the tree has more than one node.
    for (int y = 0; y < rs.height && !(app.inspected && app.inspected->nodes.size() > 1); ++y)
        for (int x = 0; x < rs.width && !(app.inspected && app.inspected->nodes.size() > 1); ++x) s.pickPixel(x, y);
    ASSERT_NE(app.inspected, nullptr);
    ASSERT_GT(app.inspected->nodes.size(), 1u);
    const RayTree& tree = *app.inspected;
    std::set<int> rays, lightRows;
    ImGuiIO& io = ImGui::GetIO();
    Commands cmd;
    auto draw = [&] {
        ui.frame([&] {
            ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
            ImGui::SetNextWindowSize(ImVec2(1200, 1000), ImGuiCond_Always);
            inspector_panel::draw(app, cmd);  // draws app.inspected, the tree above
        });
    };
    draw();
    for (float x : {250.f, 450.f, 800.f})
        for (float y = 0; y < 1000; y += 3) {
            io.MousePos = ImVec2(x, y);
            draw();
            const auto& v = app.inspectorView;
            if (v.hoveredRay < 0) continue;
            ASSERT_LT(size_t(v.hoveredRay), tree.nodes.size());
            if (v.hoveredLight < 0)
                rays.insert(v.hoveredRay);
            else {
                ASSERT_LT(size_t(v.hoveredLight), tree.nodes[size_t(v.hoveredRay)].lights.size());
                lightRows.insert(v.hoveredRay);
            }
        }
    for (const RayNode& n : tree.nodes) EXPECT_TRUE(rays.count(n.id)) << "hovering never named ray " << n.id;
    EXPECT_FALSE(lightRows.empty()) << "hovering a light row never named its shadow ray";
    io.MousePos = ImVec2(1250, 990);  // outside the window
    draw();
    EXPECT_EQ(app.inspectorView.hoveredRay, -1);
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
    for (size_t i = 0; i < app.scene->drawables.size(); ++i)
        EXPECT_EQ(app.subtreeTriangles.at(app.graph->drawables[i].drawable.get()),
                  app.scene->drawables[i].triangleCount)
            << app.scene->drawables[i].pathString();
}

}  // namespace
}  // namespace specula::gui
