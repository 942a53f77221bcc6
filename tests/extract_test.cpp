// Scene extraction (docs/rendering-model.md, sections 1-2): triangles from every primitive-set
// kind, world space, normals, the way back to OSG, lights, the camera, and
// the Photorealism flags with their inheritance and their errors.
#include "core/scene/extract.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <osg/Billboard>
#include <osg/ClearNode>
#include <osg/MatrixTransform>
#include <osg/Switch>
#include <osg/ValueObject>
#include <osgDB/WriteFile>

#include "core/base/error.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

RenderScene extract(osg::Node* root, std::vector<std::string>* warningsOut = nullptr, ExtractOptions opt = {}) {
    std::vector<std::string> warnings;
    RenderScene s = extractScene(root, "test.osgt", opt, warnings);
    if (warningsOut) *warningsOut = warnings;
    return s;
}

void expectVec(Vec3 got, Vec3 want, float tol, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tol) << what;
    EXPECT_NEAR(got.y, want.y, tol) << what;
    EXPECT_NEAR(got.z, want.z, tol) << what;
}

/// The error message extraction throws for `root`, or "" when it throws none.
std::string extractError(osg::Node* root, const ExtractOptions& opt = {}) {
    try {
        extract(root, nullptr, opt);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Eight points on the unit circle in z = 0, counter-clockwise.
osg::Vec3Array* circle() {
    auto* v = new osg::Vec3Array;
    for (int i = 0; i < 8; ++i) v->push_back({std::cos(i * 0.785398f), std::sin(i * 0.785398f), 0});
    return v;
}

/// A zigzag (0,0) (0,1) (1,0) (1,1) ... (3,0) (3,1) in z = 0 for strips.
osg::Vec3Array* zigzag() {
    auto* v = new osg::Vec3Array;
    for (int i = 0; i < 4; ++i) {
        v->push_back({float(i), 0, 0});
        v->push_back({float(i), 1, 0});
    }
    return v;
}

}  // namespace

// ---- geometry -----------------------------------------------------------------

TEST(Extract, EveryPrimitiveSetKind) {
    struct Case {
        const char* name;
        osg::ref_ptr<osg::PrimitiveSet> set;
        bool zig;  // zigzag vertices instead of the circle
        size_t triangles;
    };
    auto elements = [](osg::DrawElements* e, std::initializer_list<unsigned> idx) {
        for (unsigned i : idx) e->addElement(i);
        return e;
    };
    auto* lengths = new osg::DrawArrayLengths(GL_TRIANGLE_STRIP, 0);
    lengths->push_back(4);
    lengths->push_back(4);
    std::vector<Case> cases = {
        {"TRIANGLES", new osg::DrawArrays(GL_TRIANGLES, 0, 6), false, 2},
        {"TRIANGLE_STRIP", new osg::DrawArrays(GL_TRIANGLE_STRIP, 0, 6), true, 4},
        {"TRIANGLE_FAN", new osg::DrawArrays(GL_TRIANGLE_FAN, 0, 8), false, 6},
        {"QUADS", new osg::DrawArrays(GL_QUADS, 0, 8), false, 4},
        {"QUAD_STRIP", new osg::DrawArrays(GL_QUAD_STRIP, 0, 6), true, 4},
        {"POLYGON", new osg::DrawArrays(GL_POLYGON, 0, 8), false, 6},
        {"DrawElementsUByte TRIANGLES", elements(new osg::DrawElementsUByte(GL_TRIANGLES), {0, 1, 2, 2, 3, 4}), false,
         2},
        {"DrawElementsUShort TRIANGLE_STRIP", elements(new osg::DrawElementsUShort(GL_TRIANGLE_STRIP), {0, 1, 2, 3, 4}),
         true, 3},
        {"DrawElementsUInt QUADS", elements(new osg::DrawElementsUInt(GL_QUADS), {0, 1, 3, 2, 2, 3, 5, 4}), true, 4},
        {"DrawElementsUInt POLYGON", elements(new osg::DrawElementsUInt(GL_POLYGON), {7, 0, 1, 2, 3}), false, 3},
        {"DrawArrayLengths TRIANGLE_STRIP", lengths, true, 4},
    };
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setVertexArray(c.zig ? zigzag() : circle());
        g->addPrimitiveSet(c.set);
        RenderScene s = extract(test::geodeOf(g));
        EXPECT_EQ(s.triangleCount(), c.triangles) << c.name;
        // Strips alternate their vertex order so every triangle keeps one winding.
        int up = 0, down = 0;
        for (uint32_t t = 0; t < s.triangleCount(); ++t) {
            float z = s.geometricNormal(t).z;
            EXPECT_NE(z, 0.f) << c.name << ": degenerate triangle " << t;
            (z > 0 ? up : down)++;
        }
        EXPECT_TRUE(up == 0 || down == 0) << c.name << ": mixed winding, " << up << " up and " << down << " down";
    }
}

TEST(Extract, LinesAndPointsFollowTheTriangles) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(circle());
    g->addPrimitiveSet(new osg::DrawArrays(GL_LINES, 0, 8));
    g->addPrimitiveSet(new osg::DrawArrays(GL_LINE_STRIP, 0, 8));
    g->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, 8));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(g));
    // Points and lines alone are a scene: 4 + 7 segments, 8 points, no triangle.
    RenderScene lines = extract(root);
    EXPECT_EQ(lines.triangleCount(), 0u);
    EXPECT_EQ(lines.widePrims.size(), 19u);
    // With one triangle set beside them, the triangles come first.
    osg::ref_ptr<osg::Geometry> g2 = new osg::Geometry;
    g2->setVertexArray(circle());
    g2->addPrimitiveSet(new osg::DrawArrays(GL_LINES, 0, 8));
    g2->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    RenderScene s = extract(test::geodeOf(g2));
    EXPECT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.triangleSource[0].primitiveSet, 1u);
}

// GL_TRIANGLES elements of 4 and 5 indices: GL draws one triangle and
// ignores the rest. OSG's triangle functors would read a whole triangle
// past the array (found by the structure-aware fuzz target under ASan).
TEST(Extract, IncompleteTriangleOfElementsIsDropped) {
    for (unsigned n : {4u, 5u, 7u}) {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setVertexArray(zigzag());
        auto* e = new osg::DrawElementsUByte(GL_TRIANGLES);
        for (unsigned i = 0; i < n; ++i) e->push_back(GLubyte(i));
        g->addPrimitiveSet(e);
        RenderScene s = extract(test::geodeOf(g));
        EXPECT_EQ(s.triangleCount(), n / 3) << n << " indices";
        EXPECT_EQ(e->getNumIndices(), n - n % 3) << n << " indices";
    }
}

// GL_LINES elements of an odd count: GL draws the complete lines; OSG's
// index functor read the last line's second index past the array, and the
// kd-tree builder the vertex at it (the structure-aware fuzz target).
TEST(Extract, IncompleteLineOfElementsIsDropped) {
    for (unsigned n : {3u, 5u, 7u}) {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setVertexArray(zigzag());
        auto* e = new osg::DrawElementsUByte(GL_LINES);
        for (unsigned i = 0; i < n; ++i) e->push_back(GLubyte(i));
        g->addPrimitiveSet(e);
        RenderScene s = extract(test::geodeOf(g));
        EXPECT_EQ(s.widePrims.size(), n / 2) << n << " indices";
        EXPECT_EQ(e->getNumIndices(), n - n % 2) << n << " indices";
    }
}

// An empty GL_LINE_LOOP (DrawArrays of count 0, a zero length of
// DrawArrayLengths) draws nothing; OSG's index functor closed it with the
// segment (first - 1, first), and the kd-tree builder read vertex 2^32 - 1
// (the structure-aware fuzz target, a SEGV in osg::KdTree's
// PrimitiveIndicesCollector). Both now reach no functor as a loop.
TEST(Extract, EmptyLineLoopsReachNoFunctor) {
    struct Closing : osg::PrimitiveIndexFunctor {
        unsigned segments = 0, beyond = 0;
        unsigned nv = 0;
        void setVertexArray(unsigned, const osg::Vec2*) override {}
        void setVertexArray(unsigned n, const osg::Vec3*) override { nv = n; }
        void setVertexArray(unsigned, const osg::Vec4*) override {}
        void setVertexArray(unsigned, const osg::Vec2d*) override {}
        void setVertexArray(unsigned, const osg::Vec3d*) override {}
        void setVertexArray(unsigned, const osg::Vec4d*) override {}
        void drawArrays(GLenum mode, GLint first, GLsizei count) override {
            if (mode != GL_LINE_LOOP) return;
            ++segments;  // OSG's template functor closes every loop, however short
            if (count == 0 || unsigned(first + count - 1) >= nv) ++beyond;
        }
        void drawElements(GLenum, GLsizei, const GLubyte*) override {}
        void drawElements(GLenum, GLsizei, const GLushort*) override {}
        void drawElements(GLenum, GLsizei, const GLuint*) override {}
    };
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(zigzag());
    g->addPrimitiveSet(new osg::DrawArrays(GL_LINE_LOOP, 0, 0));
    osg::ref_ptr<osg::DrawArrayLengths> lengths = new osg::DrawArrayLengths(GL_LINE_LOOP, 0);
    lengths->push_back(0);
    lengths->push_back(3);
    lengths->push_back(0);
    g->addPrimitiveSet(lengths.get());
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 4, 3));
    Closing before;
    g->accept(before);
    EXPECT_EQ(before.beyond, 3u);  // the control: the graph as built closes three empty loops
    RenderScene s = extract(test::geodeOf(g));
    Closing after;
    g->accept(after);
    EXPECT_EQ(after.beyond, 0u);
    EXPECT_EQ(after.segments, 1u);  // the loop of three remains
    EXPECT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.triangleSource[0].primitiveSet, 2u);  // no primitive set was removed
    EXPECT_EQ(s.widePrims.size(), 3u);                // the three segments of the loop of three
}

TEST(Extract, DoubleVertexArrays) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3dArray;
    v->push_back({1e6 + 0.25, 0, 0});
    v->push_back({1e6 + 1.25, 0, 0});
    v->push_back({1e6 + 0.25, 1, 0});
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    RenderScene s = extract(test::geodeOf(g));
    ASSERT_EQ(s.triangleCount(), 1u);
    // Far from the origin (1e6, 1e6 radii away): the scene frame keeps the
    // double array's digits, which world float (1000001.25f) would round.
    EXPECT_EQ(s.toWorld(s.positions[s.triangles[0][1]]).x, 1e6 + 1.25);
    EXPECT_EQ(s.toWorld(s.positions[s.triangles[0][0]]).x, 1e6 + 0.25);
}

TEST(Extract, WorldSpacePositionsAndNormals) {
    // Nested transforms: scale x by 2, then translate by (5, 0, 1).
    osg::ref_ptr<osg::MatrixTransform> outer = new osg::MatrixTransform(osg::Matrix::translate(5, 0, 1));
    osg::ref_ptr<osg::MatrixTransform> inner = new osg::MatrixTransform(osg::Matrix::scale(2, 1, 1));
    outer->addChild(inner);
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back({0, 0, 0});
    v->push_back({1, 0, -1});
    v->push_back({0, 1, 0});
    g->setVertexArray(v);
    auto* n = new osg::Vec3Array;
    n->push_back(osg::Vec3(1, 0, 1) / std::sqrt(2.f));  // the triangle's true normal
    g->setNormalArray(n, osg::Array::BIND_OVERALL);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    inner->addChild(test::geodeOf(g));
    RenderScene s = extract(outer);
    ASSERT_EQ(s.triangleCount(), 1u);
    const auto& t = s.triangles[0];
    expectVec(s.positions[t[0]], {5, 0, 1}, 1e-6f, "v0");
    expectVec(s.positions[t[1]], {7, 0, 0}, 1e-6f, "v1");
    expectVec(s.positions[t[2]], {5, 1, 1}, 1e-6f, "v2");
    // Normals go through the inverse transpose: (1,0,1)/sqrt(2) under scale (2,1,1) -> (0.5,0,1)/sqrt(2),
    // which GL (GL_NORMALIZE off) lights at its length, sqrt(1.25 / 2).
    Vec3 want = normalize(Vec3(0.5f, 0, 1));
    EXPECT_TRUE(s.features.scaledNormals);
    for (int k = 0; k < 3; ++k)
        expectVec(s.normals[t[k]], want * std::sqrt(1.25f / 2.f), 1e-6f, "normal " + std::to_string(k));
    // ... which is still perpendicular to the transformed triangle.
    EXPECT_NEAR(std::fabs(dot(normalize(s.geometricNormal(0)), want)), 1.f, 1e-6f);
}

TEST(Extract, RotationFollowsOsgConventions) {
    osg::ref_ptr<osg::MatrixTransform> rot = new osg::MatrixTransform(osg::Matrix::rotate(osg::PI_2, osg::Z_AXIS));
    rot->addChild(test::geodeOf(test::makeQuad(1, 0, 2, 1, 0)));
    RenderScene s = extract(rot);
    // (1, 0, 0) turns counter-clockwise about +Z to (0, 1, 0).
    bool found = false;
    for (Vec3 p : s.positions) found |= length(p - Vec3(0, 1, 0)) < 1e-6f;
    EXPECT_TRUE(found);
}

TEST(Extract, ComputedNormalsAreSmoothedPerSharedIndex) {
    // A roof: two slopes meeting at a ridge at z = 1, indexed so the ridge vertices are shared.
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (osg::Vec3 p : {osg::Vec3(-1, -1, 0), osg::Vec3(0, -1, 1), osg::Vec3(0, 1, 1), osg::Vec3(-1, 1, 0),
                        osg::Vec3(1, -1, 0), osg::Vec3(1, 1, 0)})
        v->push_back(p);
    g->setVertexArray(v);
    auto* e = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (unsigned i : {0u, 1u, 2u, 0u, 2u, 3u, 1u, 4u, 2u, 4u, 5u, 2u}) e->push_back(i);
    g->addPrimitiveSet(e);
    RenderScene s = extract(test::geodeOf(g));
    EXPECT_TRUE(s.features.computedNormals);
    ASSERT_EQ(s.positions.size(), 6u);
    const float r = 1.f / std::sqrt(2.f);
    for (size_t i = 0; i < s.positions.size(); ++i) {
        Vec3 p = s.positions[i];
        Vec3 want = p.x == 0 ? Vec3(0, 0, 1) : (p.x < 0 ? Vec3(-r, 0, r) : Vec3(r, 0, r));
        expectVec(s.normals[i], want, 1e-6f, "vertex at x " + std::to_string(p.x));
    }
}

TEST(Extract, FileNormalsAreKept) {
    RenderScene s = extract(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)));
    EXPECT_FALSE(s.features.computedNormals);
    for (Vec3 n : s.normals) expectVec(n, {0, 0, 1}, 0, "overall normal");
}

TEST(Extract, NonFiniteAndOutOfRangeVerticesAreErrors) {
    {
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        (*static_cast<osg::Vec3Array*>(g->getVertexArray()))[2].y() = std::nanf("");
        osg::ref_ptr<osg::Geode> geode = test::geodeOf(g, "nanGeode");
        std::string msg = extractError(geode);
        EXPECT_NE(msg.find("test.osgt"), std::string::npos) << msg;
        EXPECT_NE(msg.find("nanGeode"), std::string::npos) << msg;
        EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
    }
    {
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        (*static_cast<osg::Vec3Array*>(g->getVertexArray()))[0].x() = INFINITY;
        std::string msg = extractError(test::geodeOf(g));
        EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
    }
    {
        // An infinite vertex used only by lines makes the bound infinite: no
        // home camera, said so; with a camera given, the line's vertex is named.
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        static_cast<osg::Vec3Array*>(g->getVertexArray())->push_back({INFINITY, 0, 0});
        g->addPrimitiveSet(new osg::DrawArrays(GL_LINES, 3, 2));
        osg::ref_ptr<osg::Geode> geode = test::geodeOf(g);
        std::string msg = extractError(geode);
        EXPECT_NE(msg.find("vertex 4 is not finite"), std::string::npos) << msg;
        ExtractOptions opt;
        opt.camera.eye = Vec3(0, -5, 0);
        opt.camera.center = Vec3(0, 0, 0);
        EXPECT_NE(extractError(geode, opt).find("vertex 4 is not finite"), std::string::npos)
            << extractError(geode, opt);
    }
    {
        // An index far past the array: OSG's bound computation would read there and crash.
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        auto* e = new osg::DrawElementsUInt(GL_TRIANGLES);
        for (unsigned i : {0u, 1u, 50000000u}) e->push_back(i);
        g->addPrimitiveSet(e);
        std::string msg = extractError(test::geodeOf(g, "farIndex"));
        EXPECT_NE(msg.find("farIndex"), std::string::npos) << msg;
        EXPECT_NE(msg.find("50000000"), std::string::npos) << msg;
    }
    {
        // A DrawArrays running past the array, and a bad index in lines (not traced, but bounded).
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 2, 3000000));
        EXPECT_NE(extractError(test::geodeOf(g)).find("vertex index"), std::string::npos);
        osg::ref_ptr<osg::Geometry> l = test::makeQuad(-1, -1, 1, 1, 0);
        auto* e = new osg::DrawElementsUShort(GL_LINES);
        e->push_back(0);
        e->push_back(60000);
        l->addPrimitiveSet(e);
        EXPECT_NE(extractError(test::geodeOf(l)).find("60000"), std::string::npos);
    }
    {
        // A NaN in a vertex no primitive uses is harmless.
        osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
        static_cast<osg::Vec3Array*>(g->getVertexArray())->push_back({NAN, 0, 0});
        EXPECT_EQ(extractError(test::geodeOf(g)), "");
    }
    {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        g->setVertexArray(circle());
        auto* e = new osg::DrawElementsUInt(GL_TRIANGLES);
        for (unsigned i : {0u, 1u, 2u, 3u, 4u, 99u}) e->push_back(i);
        g->addPrimitiveSet(e);
        std::string msg = extractError(test::geodeOf(g, "badIndices"));
        EXPECT_NE(msg.find("badIndices"), std::string::npos) << msg;
        EXPECT_NE(msg.find("99"), std::string::npos) << msg;
        EXPECT_NE(msg.find("8 vertices"), std::string::npos) << msg;
    }
}

TEST(Extract, EmptySceneIsAnError) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(new osg::Group);
    std::string msg = extractError(root);
    EXPECT_NE(msg.find("test.osgt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no triangles"), std::string::npos) << msg;
}

TEST(Extract, InactiveChildrenAreSkipped) {
    osg::ref_ptr<osg::Switch> sw = new osg::Switch;
    sw->addChild(test::geodeOf(test::makeQuad(0, 0, 1, 1, 0)), true);
    sw->addChild(test::geodeOf(test::makeQuad(5, 5, 6, 6, 0)), false);
    osg::ref_ptr<osg::Geode> hidden = test::geodeOf(test::makeQuad(9, 9, 10, 10, 0));
    hidden->setNodeMask(0);  // culled by the GL view
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(sw);
    root->addChild(hidden);
    RenderScene s = extract(root);
    EXPECT_EQ(s.triangleCount(), 2u);
    for (Vec3 p : s.positions) EXPECT_LE(p.x, 1.f);
}

TEST(Extract, TrianglesMapBackToDrawableNodePathAndPrimitive) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    osg::ref_ptr<osg::Group> room = new osg::Group;
    room->setName("room");
    root->addChild(room);
    osg::ref_ptr<osg::Geometry> floor = new osg::Geometry;
    floor->setVertexArray(circle());
    floor->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    floor->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLE_FAN, 0, 8));  // 6 triangles
    room->addChild(test::geodeOf(floor, "floor"));
    osg::ref_ptr<osg::Geometry> lamp = test::makeQuad(0, 0, 1, 1, 2);
    lamp->setName("lampShade");
    root->addChild(test::geodeOf(lamp, "lamp"));
    std::vector<std::string> warnings;
    SceneGraphBinding graph;
    RenderScene s = extractScene(root, "test.osgt", ExtractOptions{}, warnings, &graph);
    ASSERT_EQ(s.drawables.size(), 2u);
    ASSERT_EQ(graph.drawables.size(), 2u);
    EXPECT_EQ(graph.root.get(), root.get());
    ASSERT_EQ(s.triangleCount(), 9u);
    std::map<const osg::Drawable*, size_t> byDrawable;
    for (uint32_t t = 0; t < s.triangleCount(); ++t) {
        const TriangleSource& src = s.triangleSource[t];
        const DrawableRecord& rec = s.drawables.at(src.drawable);
        EXPECT_GE(t, rec.firstTriangle);
        EXPECT_LT(t, rec.firstTriangle + rec.triangleCount);
        EXPECT_EQ(t - rec.firstTriangle, src.primitiveIndex);
        EXPECT_EQ(s.triangleMaterial[t], rec.material);
        const osg::Drawable* d = graph.forTriangle(s, t).drawable.get();
        byDrawable[d]++;
        if (d == floor.get()) {
            EXPECT_EQ(src.primitiveSet, src.primitiveIndex == 0 ? 0u : 1u);
        }
    }
    EXPECT_EQ(byDrawable[floor.get()], 7u);
    EXPECT_EQ(byDrawable[lamp.get()], 2u);
    for (size_t i = 0; i < s.drawables.size(); ++i) {
        const DrawableRecord& rec = s.drawables[i];
        const DrawableLink& link = graph.drawables[i];
        ASSERT_FALSE(link.nodePath.empty());
        EXPECT_EQ(link.nodePath.front(), root.get());
        EXPECT_EQ(link.nodePath.back(), link.drawable.get());
        // The plain names along the path are the nodes' own.
        std::vector<std::string> names = rec.pathNames();
        ASSERT_EQ(names.size(), link.nodePath.size()) << rec.pathString();
        for (size_t k = 0; k < names.size(); ++k) {
            const osg::Node* n = link.nodePath[k];
            EXPECT_EQ(names[k], n->getName().empty() ? std::string("[") + n->className() + "]" : n->getName());
        }
        if (link.drawable.get() == floor.get()) {
            EXPECT_NE(rec.pathString().find("root/room/floor"), std::string::npos) << rec.pathString();
        } else {
            EXPECT_NE(rec.pathString().find("root/lamp/lampShade"), std::string::npos) << rec.pathString();
        }
    }
}

TEST(Extract, BillboardFacesTheEye) {
    osg::ref_ptr<osg::Billboard> bb = new osg::Billboard;  // AXIAL_ROT about +Z, normal -Y
    osg::ref_ptr<osg::Geometry> g = test::makeQuad4({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {0, -1, 0});
    bb->addDrawable(g, osg::Vec3(0, 0, 0));
    ExtractOptions opt;
    opt.camera.eye = Vec3(10, 0, 0);
    opt.camera.center = Vec3(0, 0, 0);
    opt.camera.up = Vec3(0, 0, 1);
    RenderScene s = extract(bb, nullptr, opt);
    ASSERT_EQ(s.triangleCount(), 2u);
    for (size_t i = 0; i < s.normals.size(); ++i) {
        expectVec(s.normals[i], {1, 0, 0}, 1e-5f, "billboard normal towards the eye");
        EXPECT_NEAR(s.positions[i].x, 0.f, 1e-5f);
    }
}

// ---- lights, camera, background ---------------------------------------------------

TEST(Extract, LightsInWorldSpace) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)));
    osg::ref_ptr<osg::MatrixTransform> up = new osg::MatrixTransform(osg::Matrix::translate(0, 0, 10));
    osg::ref_ptr<osg::LightSource> point =
        test::makeLight(1, {1, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet());
    point->getLight()->setSpotCutoff(45);
    point->getLight()->setDirection({0, 0, -1});
    point->getLight()->setLinearAttenuation(0.5f);
    up->addChild(point);
    root->addChild(up);
    // Rotated +90 degrees about X: +Z turns to -Y, -Z to +Y.
    osg::ref_ptr<osg::MatrixTransform> turn = new osg::MatrixTransform(osg::Matrix::rotate(osg::PI_2, osg::X_AXIS));
    turn->addChild(
        test::makeLight(2, {0, 0, 1, 0}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()));
    osg::ref_ptr<osg::LightSource> spot =
        test::makeLight(3, {0, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet());
    spot->getLight()->setSpotCutoff(30);
    turn->addChild(spot);
    root->addChild(turn);
    ExtractOptions opt;
    opt.headlight = false;
    RenderScene s = extract(root, nullptr, opt);
    ASSERT_EQ(s.lights.size(), 3u);
    std::map<int, const Light*> byNum;
    for (const Light& l : s.lights) byNum[l.lightNum] = &l;
    ASSERT_TRUE(byNum.count(1) && byNum.count(2) && byNum.count(3));
    EXPECT_FALSE(byNum[1]->directional);
    expectVec(byNum[1]->position, {1, 0, 10}, 1e-6f, "translated point light");
    expectVec(byNum[1]->spotDirection, {0, 0, -1}, 1e-6f, "spot direction under a translation");
    EXPECT_FLOAT_EQ(byNum[1]->spotCutoff, 45.f);
    EXPECT_FLOAT_EQ(byNum[1]->linearAttenuation, 0.5f);
    EXPECT_TRUE(byNum[1]->isSpot());
    EXPECT_TRUE(byNum[1]->isAttenuated());
    EXPECT_TRUE(byNum[2]->directional);
    expectVec(byNum[2]->direction, {0, -1, 0}, 1e-6f, "rotated directional light");
    expectVec(byNum[3]->spotDirection, {0, 1, 0}, 1e-6f, "rotated spot direction");
    EXPECT_TRUE(s.features.spotLights);
    EXPECT_TRUE(s.features.attenuatedLights);
    EXPECT_TRUE(s.features.directionalLights);
    EXPECT_FALSE(s.features.headlight);
}

TEST(Extract, HeadlightIsLightZeroTowardsTheEye) {
    ExtractOptions opt;
    opt.camera.eye = Vec3(0, -3, 4);
    opt.camera.center = Vec3(0, 0, 0);
    RenderScene s = extract(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)), nullptr, opt);
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& h = s.lights[0];
    EXPECT_TRUE(h.headlight);
    EXPECT_EQ(h.lightNum, 0);
    EXPECT_TRUE(h.directional);
    expectVec(h.direction, {0, -0.6f, 0.8f}, 1e-6f, "eye-space (0,0,1,0) in world space");
    EXPECT_EQ(h.ambient, Vec4(0, 0, 0, 1));
    EXPECT_EQ(h.diffuse, Vec4(0.8f, 0.8f, 0.8f, 1));
    EXPECT_EQ(h.specular, Vec4(1, 1, 1, 1));
    EXPECT_TRUE(s.features.headlight);
    // The default material and light model of the viewer.
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_EQ(m.colorMode, ColorMode::AmbientAndDiffuse);
    EXPECT_EQ(m.globalAmbient, Vec4(0.1f, 0.1f, 0.1f, 1));
    EXPECT_EQ(m.front.specular, Vec4(0, 0, 0, 1));
    EXPECT_EQ(m.front.emission, Vec4(0, 0, 0, 1));
    EXPECT_TRUE(m.lighting);
    EXPECT_EQ(m.lightMask & 1u, 1u);
    opt.headlight = false;
    RenderScene dark = extract(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)), nullptr, opt);
    EXPECT_TRUE(dark.lights.empty());
}

TEST(Extract, HomeCameraIsOsgsHomePosition) {
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(test::makeQuad(-1, -1, 1, 3, 2));
    const osg::BoundingSphere bs = geode->getBound();
    const double fovy = 30.0 * osg::PI / 180.0;
    for (int width : {100, 50, 300}) {
        ExtractOptions opt;
        opt.width = width;
        opt.height = 100;
        RenderScene s = extract(geode, nullptr, opt);
        // osgGA::StandardManipulator::computeHomePosition: the narrower half-angle of the frustum.
        double tanHalfY = std::tan(fovy / 2), tanHalfX = tanHalfY * width / 100.0;
        double dist = bs.radius() / std::sin(std::atan(std::min(tanHalfX, tanHalfY)));
        expectVec(s.camera.center, Vec3(float(bs.center().x()), float(bs.center().y()), float(bs.center().z())), 1e-5f,
                  "centre");
        expectVec(s.camera.eye, Vec3(float(bs.center().x()), float(bs.center().y() - dist), float(bs.center().z())),
                  1e-4f, "eye at width " + std::to_string(width));
        expectVec(s.camera.up, {0, 0, 1}, 0, "up");
        EXPECT_FLOAT_EQ(s.camera.fovyDeg, 30.f);
        EXPECT_NEAR(s.boundRadius, bs.radius(), 1e-6);
    }
    // Flags override the home position piece by piece.
    ExtractOptions opt;
    opt.camera.eye = Vec3(1, 2, 3);
    opt.camera.fovyDeg = 50.f;
    RenderScene s = extract(geode, nullptr, opt);
    expectVec(s.camera.eye, {1, 2, 3}, 0, "eye override");
    expectVec(s.camera.center, Vec3(float(bs.center().x()), float(bs.center().y()), float(bs.center().z())), 1e-5f,
              "centre kept");
    EXPECT_FLOAT_EQ(s.camera.fovyDeg, 50.f);
}

TEST(Extract, BackgroundFromClearNode) {
    RenderScene plain = extract(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)));
    expectVec(plain.background, {0.2f, 0.2f, 0.4f}, 0, "OSG's default clear colour");
    osg::ref_ptr<osg::ClearNode> clear = new osg::ClearNode;
    clear->setClearColor({0.1f, 0.6f, 0.3f, 1});
    clear->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)));
    RenderScene s = extract(clear);
    expectVec(s.background, {0.1f, 0.6f, 0.3f}, 0, "ClearNode colour");
}

// ---- Photorealism flags ----------------------------------------------------------

namespace {
const Material& materialOfDrawable(const RenderScene& s, const std::string& geodeName) {
    for (const DrawableRecord& d : s.drawables)
        for (const std::string& name : d.pathNames())
            if (name == geodeName) return s.materials[d.material];
    throw std::runtime_error("no drawable under " + geodeName);
}
}  // namespace

TEST(Extract, PhotorealismFlagsInheritNearestWinsKeyByKey) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Group> parent = new osg::Group;
    parent->setName("parent");
    parent->addDescription("Photorealism: Material.reflectiveColor 0.5 0.6 0.7");
    parent->addDescription("Photorealism: Material.castShadow 0");
    parent->addDescription("an ordinary description");
    root->addChild(parent);
    // Inherits both keys.
    parent->addChild(test::geodeOf(test::makeQuad(0, 0, 1, 1, 0), "plain"));
    // Overrides castShadow only, through a string user value named after the key.
    osg::ref_ptr<osg::Geode> casts = test::geodeOf(test::makeQuad(2, 0, 3, 1, 0), "casts");
    casts->setUserValue("Photorealism: Material.castShadow", std::string("1"));
    parent->addChild(casts);
    // Overrides reflectiveColor only, with a whole-string user value; zero means "not a mirror".
    osg::ref_ptr<osg::Geode> matte = test::geodeOf(test::makeQuad(4, 0, 5, 1, 0), "matte");
    matte->getOrCreateUserDataContainer()->addUserObject(
        new osg::StringValueObject("anything", "Photorealism: Material.reflectiveColor 0 0 0"));
    parent->addChild(matte);
    // The drawable itself is the nearest of all.
    osg::ref_ptr<osg::Geometry> own = test::makeQuad(6, 0, 7, 1, 0);
    own->addDescription("Photorealism: Material.reflectiveColor 1 0.25 0");
    osg::ref_ptr<osg::Geode> ownGeode = test::geodeOf(own, "own");
    ownGeode->addDescription("Photorealism: Material.reflectiveColor 0.1 0.1 0.1");
    parent->addChild(ownGeode);
    // Outside the parent: no flags at all.
    root->addChild(test::geodeOf(test::makeQuad(8, 0, 9, 1, 0), "outside"));

    RenderScene s = extract(root);
    const Material& plain = materialOfDrawable(s, "plain");
    EXPECT_EQ(plain.reflective, Vec3(0.5f, 0.6f, 0.7f));
    EXPECT_FALSE(plain.castShadow);
    const Material& castsM = materialOfDrawable(s, "casts");
    EXPECT_EQ(castsM.reflective, Vec3(0.5f, 0.6f, 0.7f));
    EXPECT_TRUE(castsM.castShadow);
    const Material& matteM = materialOfDrawable(s, "matte");
    EXPECT_FALSE(matteM.isMirror());
    EXPECT_FALSE(matteM.castShadow);
    const Material& ownM = materialOfDrawable(s, "own");
    EXPECT_EQ(ownM.reflective, Vec3(1, 0.25f, 0));
    EXPECT_FALSE(ownM.castShadow);
    const Material& outside = materialOfDrawable(s, "outside");
    EXPECT_FALSE(outside.isMirror());
    EXPECT_TRUE(outside.castShadow);
    EXPECT_TRUE(s.features.mirrors);
    EXPECT_TRUE(s.features.nonCastingShadows);
}

TEST(Extract, PhotorealismThesisSpellingAndExtensionKeys) {
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeQuad(0, 0, 1, 1, 0), "glass");
    g->addDescription("Photorealism::Material.castShadow 0");  // the thesis's spelling
    g->addDescription("  Photorealism: Material.refractiveIndex 1.5  ");
    g->addDescription("Photorealism: Material.transmissiveColor 0.9 0.8 0.7");
    RenderScene s = extract(g);
    const Material& m = s.materials.at(0);
    EXPECT_FALSE(m.castShadow);
    EXPECT_FLOAT_EQ(m.refractiveIndex, 1.5f);
    EXPECT_EQ(m.transmissive, Vec3(0.9f, 0.8f, 0.7f));
}

TEST(Extract, UnknownPhotorealismKeyIsAWarning) {
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeQuad(0, 0, 1, 1, 0), "shiny");
    g->addDescription("Photorealism: Material.glossiness 3");
    std::vector<std::string> warnings;
    RenderScene s = extract(g, &warnings);
    bool named = false;
    for (const auto& w : warnings)
        named |= w.find("glossiness") != std::string::npos && w.find("shiny") != std::string::npos;
    EXPECT_TRUE(named) << "a warning naming the key and the node";
}

TEST(Extract, MalformedPhotorealismValuesNameTheNode) {
    const char* bad[] = {
        "Photorealism: Material.reflectiveColor 1 0",
        "Photorealism: Material.reflectiveColor 1 x 0",
        "Photorealism: Material.reflectiveColor -1 0 0",
        "Photorealism: Material.reflectiveColor 1 0 0 1",
        "Photorealism: Material.reflectiveColor nan 0 0",
        "Photorealism: Material.reflectiveColor",
        "Photorealism: Material.castShadow 2",
        "Photorealism: Material.castShadow yes",
        "Photorealism: Material.castShadow",
        "Photorealism: Material.castShadow 0 1",
        "Photorealism: Material.refractiveIndex 0",
        "Photorealism: Material.refractiveIndex -1.5",
        "Photorealism: Material.refractiveIndex glass",
        "Photorealism: Material.transmissiveColor 1 1",
    };
    for (const char* text : bad) {
        for (bool asUserValue : {false, true}) {
            osg::ref_ptr<osg::Group> root = new osg::Group;
            osg::ref_ptr<osg::Group> holder = new osg::Group;
            holder->setName("badNode");
            if (asUserValue)
                holder->getOrCreateUserDataContainer()->addUserObject(new osg::StringValueObject("f", text));
            else
                holder->addDescription(text);
            holder->addChild(test::geodeOf(test::makeQuad(0, 0, 1, 1, 0)));
            root->addChild(holder);
            std::string msg = extractError(root);
            std::string key = std::string(text).substr(std::string("Photorealism: Material.").size());
            key = key.substr(0, key.find(' '));
            EXPECT_NE(msg.find("badNode"), std::string::npos) << "'" << text << "' gave: " << msg;
            EXPECT_NE(msg.find(key), std::string::npos) << "'" << text << "' gave: " << msg;
            EXPECT_NE(msg.find("test.osgt"), std::string::npos) << "'" << text << "' gave: " << msg;
        }
    }
    // The named-user-value form too.
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeQuad(0, 0, 1, 1, 0), "badValue");
    g->setUserValue("Photorealism: Material.castShadow", std::string("maybe"));
    std::string msg = extractError(g);
    EXPECT_NE(msg.find("badValue"), std::string::npos) << msg;
    EXPECT_NE(msg.find("castShadow"), std::string::npos) << msg;
}

TEST(Extract, PhotorealismFlagsSurviveAnOsgtFile) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Group> parent = new osg::Group;
    parent->setName("mirrors");
    parent->addDescription("Photorealism: Material.reflectiveColor 0.25 0.5 0.75");
    root->addChild(parent);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(test::makeQuad(0, 0, 1, 1, 0), "glass");
    geode->setUserValue("Photorealism: Material.castShadow", std::string("0"));
    parent->addChild(geode);
    test::TempDir dir;
    const std::string path = dir.file("flags.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*root, path));
    std::string text = test::readFileBytes(path);
    ASSERT_NE(text.find("reflectiveColor 0.25 0.5 0.75"), std::string::npos) << "the description was written";
    ASSERT_NE(text.find("castShadow"), std::string::npos) << "the user value was written";
    osg::ref_ptr<osg::Node> loaded = loadSceneFile(path);
    std::vector<std::string> warnings;
    RenderScene s = extractScene(loaded.get(), path, {}, warnings);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].reflective, Vec3(0.25f, 0.5f, 0.75f));
    EXPECT_FALSE(s.materials[0].castShadow);
}

TEST(Extract, TopDownCameraWithDefaultUp) {
    // The view direction parallel to the default up (0,0,1): the view matrix
    // billboards are placed with must stay well defined.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(test::makeQuad(-5, -5, 5, 5, 0)));
    osg::ref_ptr<osg::Billboard> bb = new osg::Billboard;
    bb->addDrawable(test::makeQuad4({-1, 0, 0}, {1, 0, 0}, {1, 0, 2}, {-1, 0, 2}, {0, -1, 0}), osg::Vec3(2, 0, 0));
    root->addChild(bb);
    ExtractOptions opt;
    opt.camera.eye = Vec3(0, 0, 20);
    opt.camera.center = Vec3(0, 0, 0);
    RenderScene s = extract(root, nullptr, opt);
    EXPECT_EQ(s.triangleCount(), 4u);
    for (Vec3 p : s.positions) EXPECT_TRUE(isFinite(p));
    for (Vec3 n : s.normals) EXPECT_NEAR(length(n), 1.f, 1e-5f);
    // The billboard keeps its place and its height along its axis.
    float zmax = 0;
    for (Vec3 p : s.positions) zmax = std::max(zmax, p.z);
    EXPECT_NEAR(zmax, 2.f, 1e-5f);
}

TEST(Extract, AbsoluteReferenceFrameLightIsInEyeSpace) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)));
    osg::ref_ptr<osg::LightSource> ls =
        test::makeLight(1, {0, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet());
    ls->setReferenceFrame(osg::LightSource::ABSOLUTE_RF);
    osg::ref_ptr<osg::MatrixTransform> moved = new osg::MatrixTransform(osg::Matrix::translate(100, 0, 0));
    moved->addChild(ls);  // ignored: ABSOLUTE_RF lights take no model matrix
    root->addChild(moved);
    ExtractOptions opt;
    opt.headlight = false;
    opt.camera.eye = Vec3(0, -3, 4);
    opt.camera.center = Vec3(0, 0, 0);
    RenderScene s = extract(root, nullptr, opt);
    ASSERT_EQ(s.lights.size(), 1u);
    expectVec(s.lights[0].position, {0, -3, 4}, 1e-5f, "eye-space origin = the eye");
}

TEST(Camera, PrimaryRaysThroughPixelCentres) {
    // Eye at (0,0,3) looking along +Y, Z up, vertical field of view 40
    // degrees, a 33x21 image: pixel (x, y) centre at tan-plane coordinates
    // ((2(x+0.5)/W - 1) tan(20) W/H, (1 - 2(y+0.5)/H) tan(20)).
    osg::ref_ptr<osg::Geode> root = test::geodeOf(test::makeQuad(-10, -10, 10, 10, 0));
    RenderSettings s;
    s.threads = 1;
    s.width = 33;
    s.height = 21;
    s.camera.fovyDeg = 40.f;
    s.camera.eye = Vec3(0, 0, 3);
    s.camera.center = Vec3(0, 1, 3);
    test::TraceScene ts(root, s);
    const double t = std::tan(20 * osg::PI / 180), aspect = 33.0 / 21.0;
    for (auto [x, y] : {std::pair{0, 0}, std::pair{32, 20}, std::pair{16, 10}, std::pair{5, 17}}) {
        double sx = (2 * (x + 0.5) / 33 - 1) * t * aspect, sy = (1 - 2 * (y + 0.5) / 21) * t;
        osg::Vec3d want = test::unit({sx, 1, sy});
        Ray r = ts.tracer().primaryRay(x, y);
        EXPECT_NEAR(r.origin.z, 3.f, 1e-6f);
        EXPECT_NEAR(r.dir.x, want.x(), 1e-6) << x << "," << y;
        EXPECT_NEAR(r.dir.y, want.y(), 1e-6) << x << "," << y;
        EXPECT_NEAR(r.dir.z, want.z(), 1e-6) << x << "," << y;
    }
}
