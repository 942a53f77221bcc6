// GL's per-vertex lighting (--lighting vertex) and GL's viewer (--viewer gl),
// against the lighting equation written out in double (test::referenceColor):
// the equation at the triangle's vertices, each clamped, mixed with the hit's
// barycentrics; the hit's shadow answer at every vertex; GL_FLAT's provoking
// vertex; the infinite viewer unless the LightModel is local
// (docs/rendering-model.md, "Per-vertex lighting" and "The viewer").
#include <gtest/gtest.h>

#include <cstring>
#include <osg/Geometry>
#include <osg/LightModel>
#include <osg/MatrixTransform>
#include <osg/ShadeModel>
#include <tuple>

#include "core/render/tracer.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

const osg::Vec3 kA(-2.f, -1.5f, 0.f), kB(2.f, -1.5f, 0.f), kC(0.f, 2.f, 0.f);
const osg::Vec3d kEye(0, 0, 4);  // test::viewDownZ's camera

osg::Vec3 unitF(osg::Vec3 v) {
    v.normalize();
    return v;
}
const osg::Vec3 kNA = unitF({-0.3f, 0.f, 1.f}), kNB = unitF({0.3f, 0.f, 1.f}), kNC = unitF({0.f, 0.3f, 1.f});

struct Case {
    osg::Vec4 lightDiffuse{1, 1, 1, 1};
    bool flat = false, occluder = false, localViewerModel = false;
    osg::Vec4 lightAt{-1.5f, -1.f, 0.8f, 1.f};
};

const test::RefSide kSide{{0, 0, 0}, {0.1, 0.1, 0.1}, {0.6, 0.5, 0.4}, {0.5, 0.5, 0.5}, 10};
const osg::Vec3d kGlobalAmbient(0.2, 0.2, 0.2);

std::vector<test::RefLight> refLights(const Case& c) {
    test::RefLight l;
    l.position = osg::Vec4d(c.lightAt);
    l.diffuse = osg::Vec3d(c.lightDiffuse.x(), c.lightDiffuse.y(), c.lightDiffuse.z());
    return {l};
}

osg::ref_ptr<osg::Node> scene(const Case& c) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back(kA), v->push_back(kB), v->push_back(kC);
    auto* n = new osg::Vec3Array;
    n->push_back(kNA), n->push_back(kNB), n->push_back(kNC);
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    osg::ref_ptr<osg::Geode> tri = test::geodeOf(g.get(), "triangle");
    osg::StateSet* ss = tri->getOrCreateStateSet();
    ss->setAttribute(test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.6f, 0.5f, 0.4f, 1}, {0.5f, 0.5f, 0.5f, 1}, 10).get());
    osg::ref_ptr<osg::LightModel> lm = test::makeLightModel({0.2f, 0.2f, 0.2f, 1});
    lm->setLocalViewer(c.localViewerModel);
    root->getOrCreateStateSet()->setAttribute(lm.get());
    if (c.flat) ss->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
    root->addChild(tri.get());
    if (c.occluder)  // between the light and the point (0, 0, 0), off the camera's ray to it
        root->addChild(test::geodeOf(test::makeQuad(-0.85f, -0.6f, -0.65f, -0.4f, 0.4f).get(), "occluder").get());
    root->addChild(
        test::makeLight(0, c.lightAt, c.lightDiffuse, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()).get());
    return root;
}

RenderSettings settings(LightingAt at, ViewerModel viewer = ViewerModel::Local) {
    RenderSettings s = test::viewDownZ(64, 48);
    s.headlight = false;
    s.lighting = at;
    s.viewer = viewer;
    return s;
}

/// The barycentric weights of p (in the triangle's plane z = 0) on A, B, C.
osg::Vec3d weightsOf(osg::Vec3d p) {
    auto area = [](osg::Vec3d a, osg::Vec3d b, osg::Vec3d c) { return ((b - a) ^ (c - a)).z(); };
    const osg::Vec3d a(kA), b(kB), c(kC);
    const double all = area(a, b, c);
    return {area(p, b, c) / all, area(a, p, c) / all, area(a, b, p) / all};
}

/// What GL draws at p: the vertices' clamped colours mixed (eyeAt gives each vertex's viewer point).
template <class EyeAt>
osg::Vec3d perVertex(osg::Vec3d p, const Case& c, EyeAt eyeAt) {
    const osg::Vec3d w = weightsOf(p);
    const osg::Vec3d at[3] = {osg::Vec3d(kA), osg::Vec3d(kB), osg::Vec3d(kC)};
    const osg::Vec3d n[3] = {osg::Vec3d(kNA), osg::Vec3d(kNB), osg::Vec3d(kNC)};
    osg::Vec3d sum;
    for (int j = 0; j < 3; ++j)
        sum += test::referenceColor(at[j], n[j], eyeAt(at[j]), kSide, kGlobalAmbient, refLights(c)) * w[j];
    return sum;
}
osg::Vec3d perVertex(osg::Vec3d p, const Case& c) {
    return perVertex(p, c, [](osg::Vec3d) { return kEye; });
}

void expectNear(Vec3 got, osg::Vec3d want, double tol, const std::string& what) {
    EXPECT_NEAR(got.x, want.x(), tol) << what;
    EXPECT_NEAR(got.y, want.y(), tol) << what;
    EXPECT_NEAR(got.z, want.z(), tol) << what;
}

bool sameBytes(const Image& a, const Image& b) {
    return a.pixels.size() == b.pixels.size() &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Vec3)) == 0;
}

const osg::Vec3d kPoints[] = {{0, 0, 0}, {-1.2, -1.1, 0}, {0.9, -0.8, 0}, {0.1, 1.2, 0}};

}  // namespace

TEST(VertexLighting, MixesTheVerticesLightingWithTheHitsBarycentrics) {
    const Case c;
    test::TraceScene vertex(scene(c).get(), settings(LightingAt::Vertex));
    test::TraceScene pixel(scene(c).get(), settings(LightingAt::Pixel));
    double largestGap = 0;
    for (const osg::Vec3d& p : kPoints) {
        const Vec3 target{float(p.x()), float(p.y()), float(p.z())};
        const osg::Vec3d want = perVertex(p, c);
        expectNear(vertex.towards(target), want, 2e-3, "per vertex at " + std::to_string(p.x()));
        // The same point lit per pixel, with the interpolated normal: another value.
        const osg::Vec3d w = weightsOf(p);
        const osg::Vec3d n = test::unit(osg::Vec3d(kNA) * w[0] + osg::Vec3d(kNB) * w[1] + osg::Vec3d(kNC) * w[2]);
        const osg::Vec3d lit = test::referenceColor(p, n, kEye, kSide, kGlobalAmbient, refLights(c));
        expectNear(pixel.towards(target), lit, 2e-3, "per pixel at " + std::to_string(p.x()));
        largestGap = std::max(largestGap, std::fabs(lit.x() - want.x()));
    }
    EXPECT_GT(largestGap, 0.05) << "the case does not tell the two apart";
}

TEST(VertexLighting, ClampsEachVertexBeforeMixing) {
    Case c;
    c.lightDiffuse = {3, 3, 3, 1};  // the vertex under the light saturates
    test::TraceScene vertex(scene(c).get(), settings(LightingAt::Vertex));
    const osg::Vec3d p(-1.2, -1.1, 0);
    const osg::Vec3d want = perVertex(p, c);
    expectNear(vertex.towards({-1.2f, -1.1f, 0.f}), want, 2e-3, "clamped per vertex");
    EXPECT_LT(want.x(), 0.99) << "the mix of clamped vertices stays below 1 here, where the unclamped mix does not";
}

TEST(VertexLighting, TheHitsShadowAnswerHoldsAtEveryVertex) {
    Case c;
    c.occluder = true;
    test::TraceScene vertex(scene(c).get(), settings(LightingAt::Vertex));
    // Blocked at (0, 0, 0): ambient only, E + Ag * Am (the light's ambient is 0).
    const Vec3 blocked = vertex.towards({0.f, 0.f, 0.f});
    expectNear(blocked, osg::Vec3d(0.02, 0.02, 0.02), 1e-4, "in shadow");
    EXPECT_EQ(vertex.counts.shadow, 1u);
    // Beside the shadow the light is back, at every vertex.
    expectNear(vertex.towards({0.9f, -0.8f, 0.f}), perVertex({0.9, -0.8, 0}, c), 2e-3, "lit beside it");
}

TEST(VertexLighting, FlatShadingLightsTheProvokingVertexOnly) {
    Case c;
    c.flat = true;
    test::TraceScene vertex(scene(c).get(), settings(LightingAt::Vertex));
    // GL_TRIANGLES' provoking vertex is the last: C, lit with its own normal at its own place.
    const osg::Vec3d want =
        test::referenceColor(osg::Vec3d(kC), osg::Vec3d(kNC), kEye, kSide, kGlobalAmbient, refLights(c));
    for (const osg::Vec3d& p : kPoints)
        expectNear(vertex.towards({float(p.x()), float(p.y()), 0.f}), want, 2e-3, "flat at " + std::to_string(p.x()));
}

TEST(VertexLighting, GlsViewerIsInfiniteUnlessTheLightModelIsLocal) {
    Case c;
    // Where A's normal mirrors eye-space (0, 0, 1): the infinite viewer sees a highlight at A.
    c.lightAt = {-3.65f, -1.5f, 2.5f, 1.f};
    test::TraceScene vertexGl(scene(c).get(), settings(LightingAt::Vertex, ViewerModel::Gl));
    test::TraceScene pixelGl(scene(c).get(), settings(LightingAt::Pixel, ViewerModel::Gl));
    // Eye space (0, 0, 1) at every point: the camera's back axis, +z here.
    auto infinite = [](osg::Vec3d at) { return at + osg::Vec3d(0, 0, 1e7); };
    double viewerGap = 0;
    int checked = 0;
    // Camera rays (the pixels): GL's viewer applies to what the camera sees.
    for (const auto& [x, y] : {std::pair{12, 30}, std::pair{20, 34}, std::pair{30, 24}, std::pair{38, 30}}) {
        const Ray r = vertexGl.tracer().primaryRay(x, y);
        const double t = -double(r.origin.z) / double(r.dir.z);
        const osg::Vec3d p(r.origin.x + r.dir.x * t, r.origin.y + r.dir.y * t, 0);
        const osg::Vec3d w = weightsOf(p);
        if (w.x() < 0 || w.y() < 0 || w.z() < 0) continue;  // off the triangle
        ++checked;
        const osg::Vec3d want = perVertex(p, c, infinite);
        expectNear(vertexGl.pixel(x, y), want, 2e-3, "per vertex, infinite viewer");
        viewerGap = std::max(viewerGap, std::fabs(want.x() - perVertex(p, c).x()));
        const osg::Vec3d n = test::unit(osg::Vec3d(kNA) * w[0] + osg::Vec3d(kNB) * w[1] + osg::Vec3d(kNC) * w[2]);
        expectNear(pixelGl.pixel(x, y), test::referenceColor(p, n, infinite(p), kSide, kGlobalAmbient, refLights(c)),
                   2e-3, "per pixel, infinite viewer");
    }
    EXPECT_GE(checked, 3);
    EXPECT_GT(viewerGap, 0.02) << "the case does not tell the viewers apart";
    // A LightModel with the local viewer: --viewer gl looks from the eye, as local does, bit for bit.
    Case local = c;
    local.localViewerModel = true;
    for (LightingAt at : {LightingAt::Vertex, LightingAt::Pixel}) {
        const Image a = test::renderGraph(scene(local).get(), settings(at, ViewerModel::Gl));
        const Image b = test::renderGraph(scene(local).get(), settings(at, ViewerModel::Local));
        EXPECT_TRUE(sameBytes(a, b)) << toString(at);
    }
}

TEST(VertexLighting, SameImageForAnyThreadsTilesAndInstancing) {
    // Two copies of the triangle: instanced (Embree, auto) and flattened.
    auto twoCopies = [] {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Node> one = scene(Case{});
        // Apart in depth where they overlap on screen: no coplanar surfaces to choose between.
        for (osg::Vec3 d : {osg::Vec3(-1.f, 0.f, 0.f), osg::Vec3(1.f, 0.f, -0.6f)}) {
            osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(osg::Matrix::translate(d));
            t->addChild(one.get());
            root->addChild(t.get());
        }
        return root;
    };
    osg::ref_ptr<osg::Group> root = twoCopies();
    RenderSettings s = settings(LightingAt::Vertex);
    s.tileSize = 7;
    const Image base = test::renderGraph(root.get(), s);
    s.threads = 2;
    s.tileSize = 16;
    EXPECT_TRUE(sameBytes(test::renderGraph(root.get(), s), base)) << "threads and tiles";
    s.instancing = InstancingMode::Off;
    const Image flat = test::renderGraph(root.get(), s);
    float worst = 0;
    for (size_t i = 0; i < flat.pixels.size(); ++i)
        worst = std::max(worst, std::fabs(flat.pixels[i].x - base.pixels[i].x));
    EXPECT_LT(worst, 1e-4f) << "instances against their flattened copies";
    s.accel = AccelKind::KdTree;
    const Image kd = test::renderGraph(root.get(), s);
    worst = 0;
    for (size_t i = 0; i < kd.pixels.size(); ++i) worst = std::max(worst, std::fabs(kd.pixels[i].x - flat.pixels[i].x));
    EXPECT_LT(worst, 1e-4f) << "kd-tree against embree";
}

TEST(VertexLighting, TheInspectorShowsEachLightsTermsMixedFromTheVertices) {
    const Case c;
    test::TraceScene vertex(scene(c).get(), settings(LightingAt::Vertex));
    test::Recorder rec;
    vertex.towards({0.9f, -0.8f, 0.f}, &rec);
    ASSERT_FALSE(rec.rays.empty());
    const test::RecordedRay& primary = rec.rays.front();
    ASSERT_EQ(primary.lights.size(), 1u);
    const LightTerm& t = primary.lights[0];
    EXPECT_EQ(t.shadow, LightTerm::Shadow::Lit);
    // The result is the sum of the terms the inspector lists (no vertex clamps here).
    const Vec4 sum = primary.local.emission + primary.local.globalAmbient + t.ambient + t.diffuse + t.specular;
    EXPECT_NEAR(sum.x, primary.local.result.x, 1e-5);
    EXPECT_NEAR(sum.z, primary.local.result.z, 1e-5);
}

TEST(VertexLighting, TheCliTakesBothFlagsAndRefusesOtherValues) {
    test::TempDir dir;
    const std::string scene = test::shellQuote(test::sourcePath("scenes/cornell-box.osgt"));
    std::string out;
    const std::string good = dir.file("gl.png");
    EXPECT_EQ(test::runSpecula("render " + scene +
                                   " --lighting vertex --viewer gl --specular blinn --width 64 "
                                   "--height 48 --quiet --out " +
                                   test::shellQuote(good),
                               &out),
              0)
        << out;
    EXPECT_TRUE(test::fileExists(good));
    for (const auto& [flag, value, names] :
         {std::tuple{"--lighting", "gouraud", "pixel, vertex"}, std::tuple{"--viewer", "eye", "local, gl"}}) {
        const std::string bad = dir.file(std::string(value) + ".png");
        EXPECT_NE(
            test::runSpecula("render " + scene + " " + flag + " " + value + " --out " + test::shellQuote(bad), &out),
            0);
        EXPECT_NE(out.find(flag), std::string::npos) << out;
        EXPECT_NE(out.find(std::string("is not one of ") + names), std::string::npos) << out;
        EXPECT_FALSE(test::fileExists(bad)) << flag;
    }
}
