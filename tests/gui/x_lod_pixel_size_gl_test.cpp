// An osg::LOD by pixel size on screen against OSG's own GL rendering: the
// tracer draws the level the GL view's cull visitor picks, near and far
// (docs/rendering-model.md, section 1, "Traversal").
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/LOD>

#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

/// An LOD by pixel size: a red quad below `split` pixels, a blue one from it up.
osg::ref_ptr<osg::Node> redFarBlueNear(float split) {
    osg::ref_ptr<osg::LOD> lod = new osg::LOD;
    lod->setRangeMode(osg::LOD::PIXEL_SIZE_ON_SCREEN);
    osg::ref_ptr<osg::Geometry> red = t::makeQuad(-1, -1, 1, 1, 0), blue = t::makeQuad(-1, -1, 1, 1, 0);
    t::setOverallColor(red.get(), {1, 0, 0, 1});
    t::setOverallColor(blue.get(), {0, 0, 1, 1});
    osg::ref_ptr<osg::Geode> r = t::geodeOf(red.get(), "red"), b = t::geodeOf(blue.get(), "blue");
    t::setUnlit(r.get());
    t::setUnlit(b.get());
    lod->addChild(r.get(), 0.f, split);
    lod->addChild(b.get(), split, 1e9f);
    return lod;
}

TEST(GuiLodPixelSizeGl, TheTracedLevelIsTheOneTheGlViewDraws) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    // 128 x 96 pixels, fovy 30: the quad's bound (radius sqrt 2) measures about 133
    // pixels on screen from distance 4 and 44 from 12, so a split at 80 puts the two
    // views on either level.
    for (double distance : {4.0, 12.0}) {
        RenderSettings s = t::viewDownZ(128, 96, distance);
        const test::TracedAgainstGl m = test::traceAgainstGl(redFarBlueNear(80.f).get(), s);
        long red = 0, blue = 0;
        for (size_t i = 0; i + 2 < m.glRgb.size(); i += 3) {
            red += m.glRgb[i] > 200 && m.glRgb[i + 2] < 50;
            blue += m.glRgb[i + 2] > 200 && m.glRgb[i] < 50;
        }
        std::printf("[   info   ] distance %.0f: GL red %ld, blue %ld pixels; |traced - GL| %.2f/255 over %d\n",
                    distance, red, blue, m.meanDiff, m.pixels);
        EXPECT_GT(m.pixels, 100);
        EXPECT_LT(m.meanDiff, 0.5) << "distance " << distance;
        if (distance < 8)
            EXPECT_GT(blue, 0) << "near: the fine level";
        else
            EXPECT_GT(red, 0) << "far: the coarse level";
    }
}

}  // namespace
}  // namespace specula::gui
