// Per-vertex lighting and GL's viewer against OSG's own GL rendering: coarse
// geometry, where GL's Gouraud shading and its infinite viewer part from the
// tracer's per-pixel lighting, is drawn as the GL view draws it under
// --lighting vertex --viewer gl --specular blinn, and measurably apart from
// it under the defaults (docs/rendering-model.md, "Per-vertex lighting").
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/ShadeModel>

#include "core/render/gl_lighting_difference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

osg::ref_ptr<osg::Node> coarseBall(bool flat, bool twoSidedLocalSeparate) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball = t::geodeOf(t::makeSphere({0, 0, 0}, 1.2f, 8, 4).get(), "ball");
    osg::StateSet* ss = ball->getOrCreateStateSet();
    ss->setAttribute(t::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.4f, 0.8f, 1}, {0.7f, 0.7f, 0.7f, 1}, 12).get());
    if (flat) ss->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
    if (twoSidedLocalSeparate) {
        osg::ref_ptr<osg::LightModel> lm = t::makeLightModel({0.2f, 0.2f, 0.2f, 1}, true);
        lm->setLocalViewer(true);
        lm->setColorControl(osg::LightModel::SEPARATE_SPECULAR_COLOR);
        root->getOrCreateStateSet()->setAttribute(lm.get());
    }
    root->addChild(ball.get());
    root->addChild(t::makeLight(0, {-2.f, 1.5f, 3.f, 1}, {0.9f, 0.9f, 0.9f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                root->getOrCreateStateSet())
                       .get());
    return root;
}

osg::ref_ptr<osg::Node> quadUnderALamp() {
    // Two triangles under a point light close to one corner, with attenuation: GL
    // interpolates four corner colours where the tracer draws the light's pool.
    // Indexed triangles, not GL_QUADS: which diagonal GL splits a quad along is
    // the driver's choice (docs/rendering-model.md, "Per-vertex lighting").
    osg::ref_ptr<osg::Geometry> g = t::makeQuad(-1.8f, -1.4f, 1.8f, 1.4f, 0.f);
    g->removePrimitiveSet(0);
    osg::ref_ptr<osg::DrawElementsUShort> tris = new osg::DrawElementsUShort(GL_TRIANGLES);
    for (unsigned short i : {0, 1, 2, 0, 2, 3}) tris->push_back(i);
    g->addPrimitiveSet(tris.get());
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> floor = t::geodeOf(g.get(), "floor");
    floor->getOrCreateStateSet()->setAttribute(
        t::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.8f, 0.7f, 0.5f, 1}, {0.4f, 0.4f, 0.4f, 1}, 20).get());
    root->addChild(floor.get());
    osg::ref_ptr<osg::LightSource> lamp =
        t::makeLight(0, {-1.2f, -0.8f, 0.7f, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet());
    lamp->getLight()->setLinearAttenuation(0.4f);
    root->addChild(lamp.get());
    return root;
}

struct Measured {
    double asTraced = 0, asGl = 0;  // mean |traced - GL| in 8-bit steps
    int pixels = 0;
};

Measured measure(osg::Node* root) {
    RenderSettings s = t::viewDownZ(128, 96);
    s.headlight = false;
    Measured m;
    const test::TracedAgainstGl defaults = test::traceAgainstGl(root, s);
    s.lighting = LightingAt::Vertex;
    s.viewer = ViewerModel::Gl;
    s.specular = SpecularModel::Blinn;
    const test::TracedAgainstGl gl = test::traceAgainstGl(root, s);
    m.asTraced = defaults.meanDiff;
    m.asGl = gl.meanDiff;
    m.pixels = gl.pixels;
    return m;
}

TEST(GuiVertexLightingGl, CoarseGeometryIsDrawnAsTheGlViewDrawsIt) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    struct Named {
        const char* name;
        std::function<osg::ref_ptr<osg::Node>()> make;
        double defaultsAbove;  // the defaults measured further from GL than this
    };
    // Measured (Mesa llvmpipe): defaults 15.9, 9.3, 15.2 and 13.2/255; GL's way 0.35, 0.75, 0.37, 0.00/255.
    const Named cases[] = {
        {"ball of 8 x 4 cells", [] { return coarseBall(false, false); }, 5.0},
        {"flat-shaded ball", [] { return coarseBall(true, false); }, 5.0},
        {"two-sided ball, local viewer, separate specular", [] { return coarseBall(false, true); }, 5.0},
        {"quad under a lamp", [] { return quadUnderALamp(); }, 5.0},
    };
    for (const Named& c : cases) {
        osg::ref_ptr<osg::Node> root = c.make();
        const Measured m = measure(root.get());
        std::printf(
            "[   info   ] %s: defaults %.2f/255, --lighting vertex --viewer gl --specular blinn %.2f/255 "
            "over %d pixels\n",
            c.name, m.asTraced, m.asGl, m.pixels);
        EXPECT_GT(m.pixels, 2000) << c.name;
        EXPECT_LT(m.asGl, 1.0) << c.name;
        EXPECT_GT(m.asTraced, c.defaultsAbove) << c.name;
    }
}

TEST(GuiViewerGl, ShinyPanelSeenHeadOnIsNamedAndDrawnAsTheGlViewDrawsItUnderGl) {
    // A 4 x 4 shiny panel facing the camera, lit along the view axis (the
    // headlight's case): GL's infinite viewer puts the highlight's peak on all
    // of it, the eye's viewer only at its centre. Uniform under GL's viewer, so
    // per-pixel lighting is GL's there: only the viewer differs.
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    osg::ref_ptr<osg::Group> root = t::shinyPanel(64);
    RenderSettings s = t::viewDownZ(128, 96, 8);
    s.headlight = false;
    s.specular = SpecularModel::Blinn;
    const test::TracedAgainstGl local = test::traceAgainstGl(root.get(), s);
    s.viewer = ViewerModel::Gl;
    const test::TracedAgainstGl gl = test::traceAgainstGl(root.get(), s);
    const double figure = localViewerDifference(local.scene, local.scene.drawables.at(0));
    // Measured (Mesa llvmpipe): --viewer local 40.7/255, gl 0.00/255 over the GL-covered pixels; the
    // warning's figure 73/255 (it weighs the whole panel, corners included, by area).
    std::printf("[   info   ] panel: --viewer local %.2f/255, --viewer gl %.2f/255 over %d pixels; figure %.1f/255\n",
                local.meanDiff, gl.meanDiff, gl.pixels, figure * 255);
    EXPECT_GT(gl.pixels, 2000);
    EXPECT_LT(gl.meanDiff, 0.5);
    EXPECT_GT(local.meanDiff, 10.0);
    EXPECT_GT(figure, kLocalViewerWarnAbove);
    EXPECT_EQ(viewerWarnings(local.scene, ViewerModel::Local).size(), 1u);
}

}  // namespace
}  // namespace specula::gui
