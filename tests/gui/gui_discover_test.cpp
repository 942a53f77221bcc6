// Discoverability and selection, headless: the depth hint for glass the
// depth limit blacks out, the render settings' tooltips (each names a flag
// `specula render` accepts), a mirror inherited from a Geode shown with its
// source, and a group's materials listed to pick from.
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <osg/NodeVisitor>
#include <regex>
#include <set>

#include "app/cli/flags.h"
#include "app/gui/layout.h"
#include "app/gui/subtree_materials.h"
#include "core/inspect/inspect.h"
#include "core/scene/graph_checks.h"
#include "panels/material_panel.h"
#include "panels/render_settings_panel.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

std::string glassScene() {
    return std::string(SPECULA_SOURCE_DIR) + "/scenes/glass.osgt";
}

/// Of the sampled pixels whose primary ray hits glass, the fraction whose
/// see-through path (refraction, or total reflection) is still inside the
/// glass when a trace at `depth` stops: checked on trees traced at that
/// depth, not by counting bounces as the hint does.
double cutFraction(Session& s, int depth) {
    const AppState& app = s.state();
    AccelSnapshot snap = s.controller().snapshot();
    EXPECT_TRUE(snap.accel);
    if (!snap.accel) return -1;
    RenderSettings rs = app.live;
    rs.depth = depth;
    rs.spp = 1;
    int glass = 0, cut = 0;
    auto inGlass = [](const RayNode& n) { return n.hit && n.hit->material.refractiveIndex > 0; };
    for (int j = 0; j < kHintRows; ++j)
        for (int i = 0; i < kHintColumns; ++i) {
            const int x = int((i + 0.5) * rs.width / kHintColumns), y = int((j + 0.5) * rs.height / kHintRows);
            const RayTree t = inspectPixel(*app.scene, *snap.accel, rs, x, y);
            const RayNode* n = &t.root();
            if (!inGlass(*n)) continue;
            ++glass;
            while (n && inGlass(*n)) {
                const RayNode* next = nullptr;
                for (int c : n->children)
                    if (t.nodes[size_t(c)].kind == RayKind::Refraction ||
                        (!next && t.nodes[size_t(c)].kind == RayKind::Reflection))
                        next = &t.nodes[size_t(c)];
                if (!next) ++cut;
                n = next;
            }
        }
    return glass ? double(cut) / glass : 0.0;
}

void renderAtDepth(Session& s, int depth) {
    s.state().edit.depth = depth;
    s.update();  // applies the settings edit: a new render
    ASSERT_TRUE(s.waitForRender(120));
    ASSERT_EQ(s.state().live.depth, depth);
    ASSERT_EQ(s.state().progress.state, RenderState::Done);
}

TEST(GuiDepthHint, GlassCutByTheDepthLimitIsNamedWithTheDepthThatShowsIt) {
    RenderSettings rs;
    rs.width = 160;
    rs.height = 90;
    rs.depth = 1;
    Session s(rs);
    test::loadAndRender(s, glassScene());
    AppState& app = s.state();
    ASSERT_TRUE(app.depthHint) << "no hint at depth 1 on the glass scene";
    const DepthHint h1 = *app.depthHint;
    EXPECT_EQ(h1.depth, 1);
    EXPECT_GT(h1.suggested, 1);
    EXPECT_GT(h1.cutPixels, 0);
    EXPECT_EQ(h1.sampled, kHintColumns * kHintRows);
    EXPECT_FALSE(h1.glass.empty());
    EXPECT_NE(h1.text().find("raise depth to " + std::to_string(h1.suggested)), std::string::npos) << h1.text();

    renderAtDepth(s, 2);
    ASSERT_TRUE(app.depthHint) << "no hint at depth 2 (the prism is black there: scenes/README.md)";
    const int suggested = app.depthHint->suggested;
    EXPECT_GT(suggested, 2);
    EXPECT_LE(app.depthHint->cutPixels, h1.cutPixels);

    // One less than it suggests still cuts the glass (the suggestion is the
    // smallest depth that lets the glass pixels through), and says the same.
    if (suggested - 1 > 2) {
        renderAtDepth(s, suggested - 1);
        ASSERT_TRUE(app.depthHint) << "depth " << suggested - 1 << " already shows the glass";
        EXPECT_EQ(app.depthHint->suggested, suggested);
    }
    // Checked on the traces themselves: at the suggested depth at most 10 %
    // of the sampled glass pixels stop inside the glass, one less cuts more.
    EXPECT_LE(cutFraction(s, suggested), 0.1);
    EXPECT_GT(cutFraction(s, suggested - 1), 0.1);
    EXPECT_NE(h1.glass.find("rism"), std::string::npos) << "the glass named is not the prism: " << h1.glass;
    // At the depth it suggests, the hint goes: that depth shows what lies behind the glass.
    renderAtDepth(s, suggested);
    EXPECT_FALSE(app.depthHint) << app.depthHint->text();
    renderAtDepth(s, 2);
    EXPECT_TRUE(app.depthHint) << "the hint did not come back at depth 2";
}

TEST(GuiDepthHint, NoHintWithoutGlass) {
    RenderSettings rs;
    rs.width = 96;
    rs.height = 54;
    rs.depth = 0;  // mirrors cut at depth 0 are not glass
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    EXPECT_FALSE(s.state().depthHint);
}

/// The flags a tooltip names ("--width 320 --height 180").
std::vector<std::string> flagsIn(const std::string& tip) {
    std::vector<std::string> out;
    static const std::regex flag("--[a-z][a-z-]*");
    for (std::sregex_iterator it(tip.begin(), tip.end(), flag), end; it != end; ++it) out.push_back(it->str());
    return out;
}

TEST(GuiTooltips, EverySettingNamesAFlagOfTheRenderVerb) {
    test::HeadlessImGui ui(1000, 1400);
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    app.userCamera = true;  // the Home button shows too
    const cli::VerbSpec* render = cli::findVerb("render");
    ASSERT_NE(render, nullptr);
    Commands cmd;
    ImGuiIO& io = ImGui::GetIO();
    auto draw = [&] {
        clearNotedControls();
        ui.frame([&] {
            ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
            ImGui::SetNextWindowSize(ImVec2(900, 1400), ImGuiCond_Always);
            render_settings_panel::draw(app, cmd);
        });
        cmd.take();  // nothing the hover does is run
    };
    io.MousePos = ImVec2(-100, -100);
    draw();
    std::vector<TipRect> tips = notedTips();
    size_t settings = 0;
    for (const TipRect& t : tips) {
        if (t.text.empty()) continue;
        ++settings;
        const std::vector<std::string> flags = flagsIn(t.text);
        EXPECT_FALSE(flags.empty()) << "a setting's tooltip names no flag: " << t.text;
        for (const std::string& f : flags)
            EXPECT_NE(render->find(f), nullptr) << "'" << t.text << "' names " << f << ", which `specula render` lacks";
    }
    EXPECT_GE(settings, 13u) << "fewer settings with tooltips than the panel has";
    // Every interactive item under the mouse is a setting with its tooltip
    // shown, or a declared action: a new widget without either fails here.
    std::set<size_t> hoveredTips;
    int hoveredItems = 0;
    for (float y = 20; y < 700; y += 4)
        for (float x = 4; x < 900; x += 24) {
            io.MousePos = ImVec2(x, y);
            draw();
            ImGuiContext& g = *ImGui::GetCurrentContext();
            if (g.HoveredId == 0) continue;
            ++hoveredItems;
            int found = -1;
            const std::vector<TipRect>& now = notedTips();
            for (size_t i = 0; i < now.size(); ++i)
                if (x >= now[i].min.x && x <= now[i].max.x && y >= now[i].min.y && y <= now[i].max.y) found = int(i);
            ASSERT_GE(found, 0) << "the item under (" << x << ", " << y
                                << ") is neither a setting with a flag tooltip nor a declared action";
            if (now[size_t(found)].text.empty()) continue;
            hoveredTips.insert(size_t(found));
            EXPECT_EQ(shownTip(), now[size_t(found)].text) << "hovering a setting did not show its tooltip";
        }
    EXPECT_GT(hoveredItems, 50);
    EXPECT_EQ(hoveredTips.size(), settings) << "some settings were never reached by the mouse sweep";
}

TEST(GuiSelection, AMirrorSetOnAGeodeShowsOnTheDrawableWithItsSource) {
    test::HeadlessImGui ui(1000, 1200);
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableRecord* mirror = nullptr;
    for (const DrawableRecord& d : app.scene->drawables) {
        const osg::NodePath& p = test::linkOf(app, &d).nodePath;
        if (p.size() >= 2 && p[p.size() - 2]->getName() == "Mirror") mirror = &d;
    }
    ASSERT_NE(mirror, nullptr);
    // The key is on the Geode "Mirror" (scenes/generator), not on the drawable.
    const osg::NodePath& path = test::linkOf(app, mirror).nodePath;
    ASSERT_GE(path.size(), 2u);
    const osg::Node* geode = path[path.size() - 2];
    ASSERT_EQ(geode->getName(), "Mirror");
    const std::string expectedSource = nodePathString(osg::NodePath(path.begin(), path.end() - 1));
    EXPECT_EQ(photorealismSource(path, "reflectiveColor"), expectedSource);
    EXPECT_EQ(photorealismSource(path, "refractiveIndex"), "");
    app.selection.set(path);
    Commands cmd;
    clearNotedControls();
    for (int i = 0; i < 2; ++i)
        ui.frame([&] {
            ImGui::SetNextWindowSize(ImVec2(900, 1100), ImGuiCond_Always);
            material_panel::draw(app, cmd);
        });
    auto it = notedTexts().find("Material.reflectiveColor");
    ASSERT_NE(it, notedTexts().end()) << "the inherited mirror is not shown on the drawable";
    EXPECT_NE(it->second.find("0.85 0.85 0.85"), std::string::npos) << it->second;
    EXPECT_NE(it->second.find("inherited from " + expectedSource), std::string::npos) << it->second;
    EXPECT_TRUE(cmd.empty()) << "showing the material edited something";
}

/// Every drawable under `node`, walking the OSG graph itself.
struct DrawableCollector : osg::NodeVisitor {
    DrawableCollector() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    void apply(osg::Drawable& d) override { found.insert(&d); }
    std::set<const osg::Drawable*> found;
};

TEST(GuiSelection, ATransformListsItsSubtreesMaterialsToPickFrom) {
    test::HeadlessImGui ui(1000, 1200);
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableRecord* mirror = test::drawableNamed(app, "Mirror.xform");
    ASSERT_NE(mirror, nullptr);
    osg::NodePath xformPath;
    for (osg::Node* n : test::linkOf(app, mirror).nodePath) {
        xformPath.push_back(n);
        if (n->getName() == "Mirror.xform") break;
    }
    ASSERT_NE(dynamic_cast<osg::Transform*>(xformPath.back()), nullptr);
    // Expected: the render materials of the drawables found under it in the graph.
    DrawableCollector c;
    xformPath.back()->accept(c);
    std::set<uint32_t> materials;
    for (const DrawableRecord& d : app.scene->drawables)
        if (c.found.count(test::linkOf(app, &d).drawable.get())) materials.insert(d.material);
    ASSERT_FALSE(materials.empty());
    app.selection.set(xformPath);
    Commands cmd;
    auto draw = [&] {
        clearNotedControls();
        ui.frame([&] {
            ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_Always);
            ImGui::SetNextWindowSize(ImVec2(900, 1100), ImGuiCond_Always);
            material_panel::draw(app, cmd);
        });
    };
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(-100, -100);
    draw();
    draw();
    auto it = notedTexts().find("Material.subtree");
    ASSERT_NE(it, notedTexts().end()) << "a selected transform lists no materials";
    EXPECT_EQ(it->second, std::to_string(materials.size()));
    auto first = notedControls().find("subtree material 0");
    ASSERT_NE(first, notedControls().end());
    const std::string firstPath = notedTexts().at("Material.subtree 0");
    // Clicking the entry selects that drawable.
    io.MousePos =
        ImVec2(0.5f * (first->second.min.x + first->second.max.x), 0.5f * (first->second.min.y + first->second.max.y));
    draw();
    io.MouseDown[0] = true;
    draw();
    io.MouseDown[0] = false;
    draw();
    ASSERT_FALSE(app.selection.empty());
    EXPECT_NE(app.selection.node(), xformPath.back()) << "clicking a listed drawable did not select it";
    const DrawableRecord* picked = nullptr;
    for (const DrawableRecord& d : app.scene->drawables)
        if (test::linkOf(app, &d).nodePath == app.selection.nodePath()) picked = &d;
    ASSERT_NE(picked, nullptr) << "the selection is not a drawable";
    EXPECT_EQ(picked->pathString(), firstPath) << "selected another drawable than the one clicked";
    // Nothing selected: the whole scene's materials, not a bare "Nothing selected".
    app.selection.clear();
    io.MousePos = ImVec2(-100, -100);
    draw();
    std::set<uint32_t> all;
    for (const DrawableRecord& d : app.scene->drawables) all.insert(d.material);
    ASSERT_NE(notedTexts().find("Material.subtree"), notedTexts().end());
    EXPECT_EQ(notedTexts().at("Material.subtree"), std::to_string(all.size()));
}

}  // namespace
}  // namespace specula::gui
