// Quads and quad strips are split into the triangles GL draws them as
// (core/scene/gl_triangles.h): along the diagonal that keeps the provoking
// vertex in both, as Mesa and OSG's own intersector split them.
#include "core/scene/gl_triangles.h"

#include <gtest/gtest.h>

#include <array>
#include <osg/Geometry>

#include "core/scene/extract.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

struct Collect {
    std::vector<std::array<unsigned, 3>>* out = nullptr;
    void operator()(unsigned a, unsigned b, unsigned c) { out->push_back({a, b, c}); }
};

std::vector<std::array<unsigned, 3>> trianglesOf(osg::PrimitiveSet* set) {
    osg::ref_ptr<osg::PrimitiveSet> keep = set;
    std::vector<std::array<unsigned, 3>> tris;
    GlTriangleIndexFunctor<Collect> f;
    f.out = &tris;
    set->accept(f);
    return tris;
}

using Tris = std::vector<std::array<unsigned, 3>>;

}  // namespace

TEST(GlTriangles, QuadsAndQuadStripsSplitAlongTheDiagonalThroughTheProvokingVertex) {
    EXPECT_EQ(trianglesOf(new osg::DrawArrays(GL_QUADS, 0, 8)), (Tris{{0, 1, 3}, {1, 2, 3}, {4, 5, 7}, {5, 6, 7}}));
    EXPECT_EQ(trianglesOf(new osg::DrawArrays(GL_QUADS, 2, 4)), (Tris{{2, 3, 5}, {3, 4, 5}}));
    EXPECT_EQ(trianglesOf(new osg::DrawArrays(GL_QUAD_STRIP, 0, 6)),
              (Tris{{2, 0, 3}, {0, 1, 3}, {4, 2, 5}, {2, 3, 5}}));
    osg::ref_ptr<osg::DrawElementsUShort> q = new osg::DrawElementsUShort(GL_QUADS);
    for (unsigned short i : {9, 8, 7, 6}) q->push_back(i);
    EXPECT_EQ(trianglesOf(q.get()), (Tris{{9, 8, 6}, {8, 7, 6}}));
    osg::ref_ptr<osg::DrawElementsUInt> s = new osg::DrawElementsUInt(GL_QUAD_STRIP);
    for (unsigned i : {10, 11, 12, 13}) s->push_back(i);
    EXPECT_EQ(trianglesOf(s.get()), (Tris{{12, 10, 13}, {10, 11, 13}}));
    osg::ref_ptr<osg::DrawElementsUByte> b = new osg::DrawElementsUByte(GL_QUADS);
    for (unsigned char i : {0, 1, 2, 3, 4, 5}) b->push_back(i);  // a trailing partial quad draws nothing
    EXPECT_EQ(trianglesOf(b.get()), (Tris{{0, 1, 3}, {1, 2, 3}}));
    // Everything else as osg::TriangleIndexFunctor gives it.
    EXPECT_EQ(trianglesOf(new osg::DrawArrays(GL_TRIANGLES, 0, 6)), (Tris{{0, 1, 2}, {3, 4, 5}}));
    EXPECT_EQ(trianglesOf(new osg::DrawArrays(GL_POLYGON, 0, 4)), (Tris{{0, 1, 2}, {0, 2, 3}}));
}

TEST(GlTriangles, ExtractionTracesAQuadAsGlDrawsIt) {
    // One quad with one red and one black diagonal: its centre lies on the 1-3 diagonal, black.
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1.f, -1.f, 1.f, 1.f, 0.f);
    auto* c = new osg::Vec4Array;
    for (int i = 0; i < 4; ++i) c->push_back(i % 2 ? osg::Vec4(0, 0, 0, 1) : osg::Vec4(1, 0, 0, 1));
    g->setColorArray(c, osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "quad");
    test::setUnlit(geode.get());
    const RenderSettings s = test::viewDownZ(33, 33);
    std::vector<std::string> warnings;
    const RenderScene scene = extractScene(geode.get(), "quad", extractOptionsFor(s), warnings);
    ASSERT_EQ(scene.triangles.size(), 2u);
    const Vec3 corner1 = scene.positions[scene.triangles[0][1]], corner3 = scene.positions[scene.triangles[0][2]];
    EXPECT_EQ(corner1.x, 1.f);
    EXPECT_EQ(corner1.y, -1.f);
    EXPECT_EQ(corner3.x, -1.f);
    EXPECT_EQ(corner3.y, 1.f);
    for (AccelKind a : {AccelKind::Embree, AccelKind::KdTree}) {
        RenderSettings sa = s;
        sa.accel = a;
        test::TraceScene ts(geode.get(), sa);
        // Beside the centre (OSG's intersector can miss a ray exactly on the shared edge): on
        // the black 1-3 diagonal, where the 0-2 split would give red.
        EXPECT_NEAR(ts.towards({0.03f, -0.05f, 0.f}).x, 0.f, 0.03f) << toString(a);
        EXPECT_NEAR(ts.towards({0.8f, 0.8f, 0.f}).x, 0.8f, 0.03f) << toString(a);  // near red corner 2
    }
}
