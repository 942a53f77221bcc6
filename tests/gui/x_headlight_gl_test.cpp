// The headlight switch against OSG's own GL rendering: a ball lit by a
// light of the scene's own, in a scene that never enables GL_LIGHTING (the
// viewer does), is lit in both views with the headlight on and off
// (osg::View's NO_LIGHT would take GL_LIGHTING away in the GL view); a scene
// that turns lighting off itself stays unlit in both.
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/Group>
#include <osg/LightSource>

#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

osg::ref_ptr<osg::Group> ballWithItsOwnLight() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball = ::specula::test::geodeOf(::specula::test::makeSphere({0, 0, 0}, 1.f, 96, 48).get());
    ball->getOrCreateStateSet()->setAttribute(
        ::specula::test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.7f, 0.5f, 0.2f, 1}).get());
    root->addChild(ball.get());
    // Light 1, to the upper left: the headlight (light 0) is not replaced.
    root->addChild(::specula::test::makeLight(1, {-3, 2, 3, 1}, {0.8f, 0.8f, 0.8f, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                              root->getOrCreateStateSet())
                       .get());
    return root;
}

struct Views {
    double meanDiff = 0;  // |traced - GL| over the pixels GL covers, 8-bit steps
    int pixels = 0;
    int glCentre = 0, glRim = 0;  // GL's red at the ball's centre and near its lower right rim
};

Views compare(osg::Node* root, bool headlight) {
    RenderSettings s = ::specula::test::viewDownZ(80, 80);
    s.headlight = headlight;
    const test::TracedAgainstGl t = test::traceAgainstGl(root, s);
    Views v;
    v.meanDiff = t.meanDiff;
    v.pixels = t.pixels;
    v.glCentre = t.glRgb[3 * size_t(40 * s.width + 40)];
    v.glRim = t.glRgb[3 * size_t(52 * s.width + 52)];
    return v;
}

TEST(GuiHeadlightGl, TheSwitchTurnsTheHeadlightOffNotTheLighting) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    osg::ref_ptr<osg::Group> lit = ballWithItsOwnLight();
    osg::ref_ptr<osg::Group> unlit = ballWithItsOwnLight();
    ::specula::test::setUnlit(unlit.get());
    for (bool headlight : {true, false}) {
        const Views l = compare(lit.get(), headlight), u = compare(unlit.get(), headlight);
        std::printf(
            "[   info   ] headlight %s: lit scene %.2f/255 apart (GL centre %d, rim %d), unlit scene %.2f/255 "
            "(GL centre %d, rim %d)\n",
            headlight ? "on" : "off", l.meanDiff, l.glCentre, l.glRim, u.meanDiff, u.glCentre, u.glRim);
        ASSERT_GT(l.pixels, 2000);
        // Diffuse only, 96 x 48 cells: per-vertex and per-pixel lighting measured 0.05-0.09/255 apart
        // (50.7/255 with the headlight off before the GL view kept GL_LIGHTING on).
        EXPECT_LT(l.meanDiff, 1.0) << "headlight " << headlight;
        EXPECT_LT(u.meanDiff, 1.0) << "headlight " << headlight;
        // GL lit the ball (shaded: the centre and the rim away from the light differ), and left the unlit one flat.
        EXPECT_GT(std::abs(l.glCentre - l.glRim), 20) << "headlight " << headlight;
        EXPECT_EQ(u.glCentre, u.glRim) << "headlight " << headlight;
    }
}

}  // namespace
}  // namespace specula::gui
