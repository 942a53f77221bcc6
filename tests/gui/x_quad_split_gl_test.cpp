// Quads and quad strips whose corners differ, against OSG's own GL
// rendering: the tracer splits them into the triangles GL draws
// (core/scene/gl_triangles.h), so their colours interpolate alike.
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/Geometry>

#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

osg::ref_ptr<osg::Node> colouredStrip(GLenum mode) {
    // Two quads side by side (GL_QUADS) or a strip of two (GL_QUAD_STRIP), corners of differing colours.
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* c = new osg::Vec4Array;
    const osg::Vec4 red(1, 0, 0, 1), black(0, 0, 0, 1), blue(0, 0, 1, 1), green(0, 1, 0, 1);
    if (mode == GL_QUADS) {
        for (auto p : {osg::Vec3(-1.5f, -1, 0), osg::Vec3(0, -1, 0), osg::Vec3(0, 1, 0), osg::Vec3(-1.5f, 1, 0),
                       osg::Vec3(0, -1, 0), osg::Vec3(1.5f, -1, 0), osg::Vec3(1.5f, 1, 0), osg::Vec3(0, 1, 0)})
            v->push_back(p);
        for (auto k : {red, black, red, black, blue, red, green, red}) c->push_back(k);
        g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 8));
    } else {
        for (auto p : {osg::Vec3(-1.5f, -1, 0), osg::Vec3(-1.5f, 1, 0), osg::Vec3(0, -1, 0), osg::Vec3(0, 1, 0),
                       osg::Vec3(1.5f, -1, 0), osg::Vec3(1.5f, 1, 0)})
            v->push_back(p);
        for (auto k : {red, black, black, red, blue, green}) c->push_back(k);
        g->addPrimitiveSet(new osg::DrawArrays(GL_QUAD_STRIP, 0, 6));
    }
    g->setVertexArray(v);
    g->setColorArray(c, osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> geode = t::geodeOf(g.get(), "strip");
    t::setUnlit(geode.get());
    return geode;
}

TEST(GuiQuadSplitGl, QuadCornersInterpolateAsTheGlViewDrawsThem) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    // Measured (Mesa llvmpipe): 0.00/255 for both. Split along the other diagonal, as
    // osg::TriangleIndexFunctor does, an unlit quad and a strip of two like these measured
    // 28 and 49/255 in compare-gl.
    for (GLenum mode : {GLenum(GL_QUADS), GLenum(GL_QUAD_STRIP)}) {
        osg::ref_ptr<osg::Node> root = colouredStrip(mode);
        const test::TracedAgainstGl r = test::traceAgainstGl(root.get(), t::viewDownZ(96, 64));
        std::printf("[   info   ] %s: mean |traced - GL| %.2f/255 over %d pixels\n",
                    mode == GL_QUADS ? "GL_QUADS" : "GL_QUAD_STRIP", r.meanDiff, r.pixels);
        EXPECT_GT(r.pixels, 2000);
        EXPECT_LT(r.meanDiff, 0.5) << (mode == GL_QUADS ? "quads" : "quad strip");
    }
}

}  // namespace
}  // namespace specula::gui
