// The ray inspector in the workbench window (Xvfb + Mesa): a click in the result view
// picks a pixel of the two-mirror scene; the GL view draws its ray tree as
// coloured segments with hit points (and nothing else); hovering a ray
// thickens exactly its segments; the pick stays pinned across an edit and
// is re-inspected, with the colour before and after.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <osg/Geometry>
#include <osg/LightSource>
#include <osg/LineWidth>
#include <set>

#include "app/gui/scene_edits.h"
#include "app/gui/workbench.h"
#include "core/render/renderer.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

using test::runUntilDone;

std::string twoMirrors() {
    return std::string(SPECULA_SOURCE_DIR) + "/scenes/two-mirrors.osgt";
}

/// A pixel whose primary ray hits a mirror and whose reflection hits the
/// other mirror (searched with the engine alone, as `specula inspect` would).
bool mirrorPixel(const RenderSettings& s, int& px, int& py) {
    PreparedScene ps = prepareSceneFile(twoMirrors(), s);
    for (int y = s.height / 4; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            RayTree t = inspectPixel(ps.scene, *ps.accel, s, x, y);
            const RayNode& r = t.root();
            if (!r.hit || !r.hit->material.isMirror() || r.children.empty()) continue;
            const RayNode& c = t.nodes[size_t(r.children[0])];
            if (c.kind == RayKind::Reflection && c.hit && c.hit->material.isMirror() &&
                c.hit->object.drawable != r.hit->object.drawable) {
                px = x, py = y;
                return true;
            }
        }
    return false;
}

bool isRay(RaySegment::Type t) {
    return t == RaySegment::Type::Primary || t == RaySegment::Type::Reflection || t == RaySegment::Type::Refraction;
}

/// The colour each kind must have (README: primary white, reflection cyan,
/// refraction violet, shadow lit yellow / blocked red, normals green).
bool colourFits(RaySegment::Type t, const osg::Vec4& c) {
    const float r = c.r(), g = c.g(), b = c.b();
    switch (t) {
        case RaySegment::Type::Primary:
            return r > 0.95f && g > 0.95f && b > 0.95f;
        case RaySegment::Type::Reflection:
            return b > 0.8f && g > 0.7f && r < 0.4f;
        case RaySegment::Type::Refraction:
            return r > 0.5f && b > 0.8f && g < 0.6f;
        case RaySegment::Type::ShadowLit:
            return r > 0.8f && g > 0.7f && b < 0.4f;
        case RaySegment::Type::ShadowBlocked:
            return r > 0.8f && g < 0.4f && b < 0.4f;
        case RaySegment::Type::Normal:
            return g > 0.8f && r < 0.5f && b < 0.5f;
    }
    return false;
}

struct Overlay {
    const osg::Geometry* lines = nullptr;   // every segment
    const osg::Geometry* points = nullptr;  // hit points
    const osg::Geometry* thick = nullptr;   // the hovered ray's segments
};

Overlay overlayOf(const GlViewport& v) {
    Overlay o;
    const osg::Group* g = v.rayOverlay();
    for (unsigned i = 0; i < g->getNumChildren(); ++i) {
        const auto* geom = dynamic_cast<const osg::Geometry*>(g->getChild(i));
        if (!geom || geom->getNumPrimitiveSets() != 1) continue;
        GLenum mode = geom->getPrimitiveSet(0)->getMode();
        if (mode == GL_POINTS)
            o.points = geom;
        else if (mode == GL_LINES && !o.lines)
            o.lines = geom;
        else if (mode == GL_LINES)
            o.thick = geom;
    }
    return o;
}

size_t vertexCount(const osg::Geometry* g) {
    return g ? g->getVertexArray()->getNumElements() : 0;
}

/// Pixels of the GL view within 0.04 of colour c.
size_t pixelsNear(const Image& img, Vec3 c) {
    size_t n = 0;
    for (const Vec3& p : img.pixels)
        if (std::fabs(p.x - c.x) < 0.04f && std::fabs(p.y - c.y) < 0.04f && std::fabs(p.z - c.z) < 0.04f) ++n;
    return n;
}

TEST(GuiInspector, ClickedPixelDrawsItsRayTreeInTheGlViewAndStaysPinnedAcrossAnEdit) {
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)";
    WorkbenchOptions o;
    o.scene = twoMirrors();
    o.settings.width = 200;
    o.settings.height = 120;
    o.waitWhenIdle = false;
    int px = -1, py = -1;
    ASSERT_TRUE(mirrorPixel(o.settings, px, py)) << "no pixel reflects from one mirror to the other";
    Workbench wb(o);
    ASSERT_TRUE(runUntilDone(wb)) << wb.session().state().log.lastError();
    AppState& app = wb.session().state();
    for (int i = 0; i < 3; ++i) wb.frame();
    Image before;
    ASSERT_TRUE(wb.glView().readColor(before));
    wb.glView().dirtyOsgState();
    const Vec3 cyan(0.2f, 0.9f, 1.f);
    ASSERT_EQ(pixelsNear(before, cyan), 0u) << "the scene itself has the reflection rays' colour";
    EXPECT_EQ(wb.glView().rayOverlay()->getNumChildren(), 0u);

    // A left click on that pixel of the result view (ImGui's GLFW back end
    // gets the press as from the window; the cursor is put over the pixel).
    ASSERT_FALSE(app.picked) << "picked before the click";
    ResultView& rv = wb.resultView();
    ASSERT_GT(rv.imageScale, 0.f);
    glfwFocusWindow(wb.window());
    glfwSetCursorPos(wb.window(), rv.imageX + (px + 0.5f) * rv.imageScale, rv.imageY + (py + 0.5f) * rv.imageScale);
    wb.frame();
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
    wb.frame();  // pressed
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 0);
    for (int i = 0; i < 3; ++i) wb.frame();  // released: the pick, then the GL view redraws
    ASSERT_TRUE(app.picked) << "the click did not pick (cursor at " << ImGui::GetIO().MousePos.x << ", "
                            << ImGui::GetIO().MousePos.y << ")";
    EXPECT_EQ(app.picked->x, px);
    EXPECT_EQ(app.picked->y, py);
    ASSERT_NE(app.inspected, nullptr);
    EXPECT_EQ(app.inspected->color, app.result.at(px, py));
    EXPECT_EQ(wb.glView().raysTree(), app.inspected.get());

    // The overlay: one line per segment of the tree, coloured by kind, a
    // point per ray hit, nothing thick while nothing is hovered.
    const float radius = app.scene->boundRadius;
    std::vector<RaySegment> segs = raySegments(*app.inspected, 0.5f * radius, 0.05f * radius);
    std::set<RaySegment::Type> kinds;
    size_t hits = 0;
    for (const RaySegment& s : segs) {
        kinds.insert(s.type);
        if (isRay(s.type) && !s.miss) ++hits;
    }
    EXPECT_TRUE(kinds.count(RaySegment::Type::Primary));
    EXPECT_TRUE(kinds.count(RaySegment::Type::Reflection));
    EXPECT_TRUE(kinds.count(RaySegment::Type::Normal));
    EXPECT_TRUE(kinds.count(RaySegment::Type::ShadowLit) || kinds.count(RaySegment::Type::ShadowBlocked));
    Overlay ov = overlayOf(wb.glView());
    ASSERT_NE(ov.lines, nullptr);
    EXPECT_EQ(ov.thick, nullptr);
    ASSERT_EQ(vertexCount(ov.lines), 2 * segs.size());
    EXPECT_EQ(vertexCount(ov.points), hits);
    const auto* v = dynamic_cast<const osg::Vec3Array*>(ov.lines->getVertexArray());
    const auto* c = dynamic_cast<const osg::Vec4Array*>(ov.lines->getColorArray());
    ASSERT_TRUE(v && c);
    for (size_t i = 0; i < segs.size(); ++i) {
        EXPECT_TRUE(colourFits(segs[i].type, (*c)[2 * i])) << "segment " << i << " type " << int(segs[i].type);
        EXPECT_NEAR((*v)[2 * i].x(), segs[i].from.x, 1e-5f * radius);
        EXPECT_NEAR((*v)[2 * i + 1].z(), segs[i].to.z, 1e-5f * radius);
    }
    // The reflection ray between the mirrors shows in the GL view's image.
    Image withRays;
    ASSERT_TRUE(wb.glView().readColor(withRays));
    wb.glView().dirtyOsgState();
    const size_t thinCyan = pixelsNear(withRays, cyan);
    EXPECT_GT(thinCyan, 0u) << "no reflection-ray pixel in the GL view";

    // Hovering the reflection ray in the tree: its segments drawn thick.
    int reflection = -1;
    for (const RayNode& n : app.inspected->nodes)
        if (n.kind == RayKind::Reflection && reflection < 0) reflection = n.id;
    ASSERT_GE(reflection, 0);
    wb.glView().setRays(app.inspected.get(), reflection, -1, radius);
    ASSERT_TRUE(wb.glView().render());
    ov = overlayOf(wb.glView());
    ASSERT_NE(ov.thick, nullptr);
    size_t own = 0;
    for (const RaySegment& s : segs) own += s.ray == reflection;
    EXPECT_EQ(vertexCount(ov.thick), 2 * own);
    const auto* lw =
        dynamic_cast<const osg::LineWidth*>(ov.thick->getStateSet()->getAttribute(osg::StateAttribute::LINEWIDTH));
    ASSERT_NE(lw, nullptr);
    EXPECT_GT(lw->getWidth(), 1.5f);
    Image hovered;
    ASSERT_TRUE(wb.glView().readColor(hovered));
    wb.glView().dirtyOsgState();
    EXPECT_GT(pixelsNear(hovered, cyan), thinCyan) << "the hovered reflection ray is not drawn thicker";
    std::printf("pixel %d,%d: %zu segments, %zu hit points; reflection-ray pixels %zu thin, %zu hovered\n", px, py,
                segs.size(), hits, thinCyan, pixelsNear(hovered, cyan));

    // An edit: the render restarts, the pinned pixel is traced again, the
    // panel has the tree before and after, and the overlay follows.
    const Vec3 oldColor = app.inspected->color;
    const RayTree* oldTree = app.inspected.get();
    for (const LightNode& l : findLights(app.doc->root.get()))
        if (osg::Light* light = l.source->getLight()) light->setDiffuse(light->getDiffuse() * 0.5f);
    wb.commands().sceneEdited(EditScope::Shading);
    ASSERT_TRUE(runUntilDone(wb));
    for (int i = 0; i < 2; ++i) wb.frame();
    ASSERT_TRUE(app.picked);
    EXPECT_EQ(app.picked->x, px);
    ASSERT_NE(app.inspected, nullptr);
    EXPECT_NE(app.inspected.get(), oldTree);
    ASSERT_NE(app.inspectedBefore, nullptr);
    EXPECT_EQ(app.inspectedBefore->color, oldColor);
    EXPECT_EQ(app.inspected->color, app.result.at(px, py));
    EXPECT_NE(app.inspected->color, oldColor) << "halving the lights did not change the pinned pixel";
    EXPECT_EQ(wb.glView().raysTree(), app.inspected.get()) << "the GL view still draws the old tree";
}

}  // namespace
}  // namespace specula::gui
