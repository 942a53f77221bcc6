// Points and lines (docs/rendering-model.md, "Points and lines"): traced
// through Embree's curve and point primitives with GL's pixel width at
// their distance, lit or unlit as GL draws them.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/LineWidth>
#include <osg/Point>

#include "core/base/error.h"
#include "core/scene/extract.h"
#include "tests/test_util.h"

namespace specula {
namespace {

constexpr int kSize = 96;

RenderSettings settings(AccelKind accel = AccelKind::Embree) {
    RenderSettings s;
    s.width = kSize;
    s.height = kSize;
    s.threads = 1;
    s.depth = 2;
    s.accel = accel;
    s.camera.eye = Vec3d(0, -10, 0);
    s.camera.center = Vec3d(0, 0, 0);
    s.camera.up = Vec3(0, 0, 1);
    return s;
}

/// A geometry of one primitive set over `pts`, white, GL_LIGHTING off.
osg::ref_ptr<osg::Geometry> primitive(GLenum mode, std::vector<osg::Vec3> pts, osg::Vec4 color = {1, 1, 1, 1}) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (auto& p : pts) v->push_back(p);
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(mode, 0, GLsizei(pts.size())));
    test::setOverallColor(g.get(), color);
    return g;
}

osg::ref_ptr<osg::Geode> unlitGeode(osg::Geometry* g) {
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g);
    test::setUnlit(geode.get());
    return geode;
}

/// Number of pixels brighter than half along column x (vertical = true) or row y.
int run(const Image& img, int at, bool vertical) {
    int n = 0;
    for (int i = 0; i < kSize; ++i) {
        const Vec3& c = vertical ? img.at(at, i) : img.at(i, at);
        n += c.x > 0.5f;
    }
    return n;
}

int lit(const Image& img) {
    int n = 0;
    for (const Vec3& c : img.pixels) n += c.x > 0.5f;
    return n;
}

TEST(PointsLines, LineWidthInPixelsAtAnyDistance) {
    for (float width : {1.f, 3.f, 6.f}) {
        for (float y : {0.f, 10.f}) {  // distance 10 and 20: the same pixel width
            osg::ref_ptr<osg::Geometry> h = primitive(GL_LINES, {{-20, y, 0.3f}, {20, y, 0.3f}});
            osg::ref_ptr<osg::Geometry> v = primitive(GL_LINES, {{-0.7f, y, -20}, {-0.7f, y, 20}});
            osg::ref_ptr<osg::Geode> geode = new osg::Geode;
            geode->addDrawable(h.get());
            geode->addDrawable(v.get());
            test::setUnlit(geode.get());
            geode->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(width));
            RenderSettings s = settings();
            Image img = test::renderGraph(geode.get(), s);
            // The horizontal line seen down a column away from the vertical one, and back.
            EXPECT_NEAR(run(img, 80, true), width, 1.0) << "width " << width << " at distance " << 10 + y;
            EXPECT_NEAR(run(img, 10, false), width, 1.0) << "width " << width << " at distance " << 10 + y;
        }
    }
}

TEST(PointsLines, StripsAndLoopsDrawEverySegment) {
    // A square outline as LINE_LOOP: four sides, the closing one included.
    osg::ref_ptr<osg::Geometry> loop = primitive(GL_LINE_LOOP, {{-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}});
    loop->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(3));
    RenderSettings s = settings();
    Image img = test::renderGraph(unlitGeode(loop.get()).get(), s);
    // 4 units at distance 10 with a 30 degree field: 4 / (2 tan 15 * 10) * 96 = 71.7 px apart.
    const int left = int(std::lround(kSize / 2.0 - 2 / (2 * std::tan(M_PI / 12) * 10) * kSize));
    const int right = kSize - 1 - left;
    EXPECT_NEAR(run(img, kSize / 2, false), 6, 1) << "the left and the closing right side";
    EXPECT_NEAR(run(img, kSize / 2, true), 6, 1) << "the top and bottom sides";
    EXPECT_GT(img.at(left, kSize / 2).x, 0.5f);
    EXPECT_GT(img.at(right, kSize / 2).x, 0.5f);
    // As LINE_STRIP the closing side (x = -2) is missing.
    osg::ref_ptr<osg::Geometry> strip = primitive(GL_LINE_STRIP, {{-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}});
    strip->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(3));
    Image img2 = test::renderGraph(unlitGeode(strip.get()).get(), s);
    EXPECT_NEAR(run(img2, kSize / 2, false), 3, 1);
    EXPECT_LT(img2.at(left, kSize / 2).x, 0.5f);
}

TEST(PointsLines, PointSizeInPixelsSquareOrRound) {
    for (bool smooth : {false, true}) {
        osg::ref_ptr<osg::Geometry> p = primitive(GL_POINTS, {{0.1f, 0, 0.1f}, {0.2f, 10, 0.2f}});
        // setAttributeAndModes would turn GL_POINT_SMOOTH on too (osg::Point's mode usage).
        if (smooth)
            p->getOrCreateStateSet()->setAttributeAndModes(new osg::Point(9));
        else
            p->getOrCreateStateSet()->setAttribute(new osg::Point(9));
        // Only the near point: the far one hides behind it (same direction).
        RenderSettings s = settings();
        Image img = test::renderGraph(unlitGeode(p.get()).get(), s);
        const int cx = kSize / 2 + 1, cy = kSize / 2 - 1;
        EXPECT_NEAR(run(img, cx, true), 9, 1) << (smooth ? "smooth" : "square");
        EXPECT_NEAR(run(img, cy, false), 9, 1) << (smooth ? "smooth" : "square");
        // GL's aliased point is a 9x9 square; a smooth one a disc of diameter 9 (63.6 px).
        if (smooth)
            EXPECT_NEAR(lit(img), M_PI * 4.5 * 4.5, 10);
        else
            EXPECT_NEAR(lit(img), 81, 9);
    }
}

TEST(PointsLines, LitAsGlLightsThem) {
    // Colour (1, 0.5, 0.25) under the headlight (diffuse 0.8, from the eye) with the
    // default material (AMBIENT_AND_DIFFUSE) and global ambient 0.1:
    //   normal towards the eye:           0.1 c + 0.8 c (N.L = 1) = 0.9 c
    //   no normals (GL's current (0,0,1)): N.L = 0, so 0.1 c
    //   lighting off:                      c
    const osg::Vec4 c(1, 0.5f, 0.25f, 1);
    struct Case {
        const char* name;
        bool lighting, normals;
        float factor;
    } cases[] = {{"lit, normal to the eye", true, true, 0.9f},
                 {"lit, no normals", true, false, 0.1f},
                 {"unlit", false, true, 1.f}};
    for (const auto& k : cases) {
        osg::ref_ptr<osg::Geometry> l = primitive(GL_LINES, {{-20, 0, 0}, {20, 0, 0}}, c);
        if (k.normals) {
            auto* n = new osg::Vec3Array;
            n->push_back({0, -1, 0});
            l->setNormalArray(n, osg::Array::BIND_OVERALL);
        }
        l->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(4));
        osg::ref_ptr<osg::Geode> geode = test::geodeOf(l.get());
        if (!k.lighting) test::setUnlit(geode.get());
        test::TraceScene ts(geode.get(), settings());
        Vec3 px = ts.towards(Vec3(5, 0, 0));
        EXPECT_NEAR(px.x, 1.f * k.factor, 1e-4) << k.name;
        EXPECT_NEAR(px.y, 0.5f * k.factor, 1e-4) << k.name;
        EXPECT_NEAR(px.z, 0.25f * k.factor, 1e-4) << k.name;
    }
}

TEST(PointsLines, CastNoShadow) {
    // A wall lit by a directional light from (0, -1, 1) behind a thick line
    // at y = -1: where the line's shadow would fall (z = -1 on the wall) the
    // wall is as lit as elsewhere, 0.1 + N.L = 0.1 + 0.7071.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geometry> l = primitive(GL_LINES, {{-20, -1, 0}, {20, -1, 0}});
    l->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(8));
    root->addChild(test::geodeOf(l.get()));  // lit, with GL's current normal (0, 0, 1): N.L = 0.7071 too
    osg::ref_ptr<osg::Geometry> wall = test::makeQuad4({-5, 0, -5}, {5, 0, -5}, {5, 0, 5}, {-5, 0, 5}, {0, -1, 0});
    root->addChild(test::geodeOf(wall.get()));
    root->addChild(
        test::makeLight(0, {0, -1, 1, 0}, {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()));
    test::TraceScene ts(root.get(), settings());
    const float expected = 0.1f + std::sqrt(0.5f);
    EXPECT_NEAR(ts.towards(Vec3(3, 0, -1)).x, expected, 1e-3) << "where the shadow would be";
    EXPECT_NEAR(ts.towards(Vec3(3, 0, -3)).x, expected, 1e-3);
    test::Recorder rec;
    Vec3 online = ts.towards(Vec3(3, -1, 0), &rec);
    EXPECT_NEAR(online.x, expected, 1e-3) << "the lit line";
    ASSERT_FALSE(rec.rays.empty());
    EXPECT_TRUE(ts.scene().isWide(rec.rays[0].hit.prim));
    for (const auto& r : rec.rays) EXPECT_NE(int(r.kind), int(RayKind::Shadow)) << "no shadow rays from a line";
}

TEST(PointsLines, OnlyEmbreeTracesThemAndTheOthersSaySo) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geometry> l = primitive(GL_LINES, {{-20, 0, 0}, {20, 0, 0}});
    l->getOrCreateStateSet()->setAttributeAndModes(new osg::LineWidth(5));
    root->addChild(unlitGeode(l.get()));
    root->addChild(test::geodeOf(test::makeQuad4({-5, 5, -5}, {5, 5, -5}, {5, 5, 5}, {-5, 5, 5}, {0, -1, 0}).get()));
    for (AccelKind k : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
        test::TraceScene ts(root.get(), settings(k));
        const Vec3 c = ts.pixel(70, kSize / 2);
        bool warned = false;
        for (const auto& w : ts.warnings()) warned |= w.find("not traced (points-lines)") != std::string::npos;
        if (k == AccelKind::Embree) {
            EXPECT_GT(c.x, 0.99f);
            EXPECT_FALSE(warned);
        } else {
            EXPECT_LT(c.x, 0.99f) << toString(k) << " does not draw the line";
            EXPECT_TRUE(warned) << toString(k) << " names the lines it does not trace";
        }
    }
}

TEST(PointsLines, ExtractionKeepsTrianglesFirst) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (osg::Vec3 p : {osg::Vec3(0, 0, 0), osg::Vec3(1, 0, 0), osg::Vec3(0, 0, 1), osg::Vec3(2, 0, 0)})
        v->push_back(p);
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(GL_LINE_STRIP, 0, 4));
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    g->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 3, 1));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(g.get()));
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -3).get()));
    std::vector<std::string> w;
    RenderScene s = extractScene(root.get(), "t", ExtractOptions{}, w);
    EXPECT_EQ(s.triangleCount(), 3u);
    ASSERT_EQ(s.widePrims.size(), 4u);  // three segments, one point
    EXPECT_EQ(s.drawables[0].triangleCount, 1u);
    EXPECT_EQ(s.drawables[0].wideCount, 4u);
    EXPECT_EQ(s.drawables[0].firstWide, 3u);
    EXPECT_FALSE(s.isWide(2));
    EXPECT_TRUE(s.isWide(3));
    EXPECT_TRUE(s.widePrims[3].point);
    EXPECT_EQ(s.triangleSource[3 + 3].primitiveSet, 2u);
    const auto& seg = s.triangles[3];
    EXPECT_EQ(seg[1], seg[2]);
    EXPECT_NE(seg[0], seg[1]);
}

}  // namespace
}  // namespace specula
