// Refraction (docs/rendering-model.md, section 4): Snell, Fresnel, total internal
// reflection, nested media and shadows through glass.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <osg/Geode>
#include <osg/Group>

#include "tests/test_util.h"

using namespace specula;

namespace {

/// Records the rays of one pixel, keyed by id, for the geometric checks.
struct RayLog : TraceRecorder {
    struct Node {
        int parent;
        RayKind kind;
        Ray ray;
        Vec3 weight;
        bool hit = false;
        Vec3 color;
    };
    std::vector<Node> nodes;
    int beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int) override {
        nodes.push_back({parent, kind, ray, weight});
        return int(nodes.size()) - 1;
    }
    void hit(int id, const Hit&, const SurfaceHit&) override { nodes[size_t(id)].hit = true; }
    void light(int, const LightTerm&) override {}
    void local(int, const LocalTerms&) override {}
    void endRay(int id, Vec3 c) override { nodes[size_t(id)].color = c; }
    std::vector<const Node*> ofKind(RayKind k) const {
        std::vector<const Node*> v;
        for (const auto& n : nodes)
            if (n.kind == k) v.push_back(&n);
        return v;
    }
};

/// An axis-aligned box [lo, hi] as 12 outward-facing triangles.
osg::ref_ptr<osg::Geometry> makeBox(osg::Vec3 lo, osg::Vec3 hi) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    auto face = [&](osg::Vec3 a, osg::Vec3 b, osg::Vec3 c, osg::Vec3 d, osg::Vec3 normal) {
        for (auto p : {a, b, c, a, c, d}) {
            v->push_back(p);
            n->push_back(normal);
        }
    };
    float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
    face({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, {0, 0, 1});
    face({x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, {x0, y0, z0}, {0, 0, -1});
    face({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, {1, 0, 0});
    face({x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {-1, 0, 0});
    face({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, {0, -1, 0});
    face({x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {0, 1, 0});
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, GLsizei(v->size())));
    return g;
}

osg::ref_ptr<osg::Geometry> makeSphere(osg::Vec3 c, float r, int slices, int stacks) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    for (int i = 0; i <= stacks; ++i)
        for (int j = 0; j <= slices; ++j) {
            float th = float(M_PI) * float(i) / float(stacks), ph = 2.f * float(M_PI) * float(j) / float(slices);
            osg::Vec3 d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            v->push_back(c + d * r);
            n->push_back(d);
        }
    auto* idx = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            unsigned a = unsigned(i * (slices + 1) + j), b = a + unsigned(slices + 1);
            // Outward CCW: (a, b, a+1) and (a+1, b, b+1).
            idx->push_back(a);
            idx->push_back(b);
            idx->push_back(a + 1);
            idx->push_back(a + 1);
            idx->push_back(b);
            idx->push_back(b + 1);
        }
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(idx);
    return g;
}

osg::ref_ptr<osg::Geode> glassGeode(osg::Geometry* g, float ior, bool blackMaterial = true) {
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(g);
    geode->addDescription("Photorealism: Material.refractiveIndex " + std::to_string(ior));
    if (blackMaterial) geode->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {0, 0, 0, 1}));
    return geode;
}

/// An unlit backdrop quad of one colour at z = zPlane.
osg::ref_ptr<osg::Geode> backdrop(float zPlane, osg::Vec4 color, float half = 50) {
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    osg::ref_ptr<osg::Geometry> q = test::makeQuad(-half, -half, half, half, zPlane);
    auto* c = new osg::Vec4Array;
    c->push_back(color);
    q->setColorArray(c, osg::Array::BIND_OVERALL);
    geode->addDrawable(q);
    geode->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    return geode;
}

}  // namespace

TEST(Fresnel, NormalIncidenceIsR0) {
    for (float n : {1.33f, 1.5f, 2.4f}) {
        float r0 = (n - 1) / (n + 1) * ((n - 1) / (n + 1));
        EXPECT_NEAR(fresnelExact(1.f, 1.f, n), r0, 1e-6f) << n;
        EXPECT_NEAR(fresnelExact(1.f, n, 1.f), r0, 1e-6f) << n;
        EXPECT_NEAR(fresnelSchlick(1.f, 1.f, n), r0, 1e-6f) << n;
    }
    EXPECT_NEAR(fresnelExact(0.f, 1.f, 1.5f), 1.f, 1e-6f);  // grazing
    EXPECT_EQ(fresnelExact(0.7f, 1.3f, 1.3f), 0.f);         // index-matched: no reflection
}

TEST(Fresnel, TotalInternalReflectionBeyondCriticalAngle) {
    const float n = 1.5f;
    float critical = std::asin(1.f / n);
    float below = std::cos(critical - 0.01f), beyond = std::cos(critical + 0.01f);
    EXPECT_LT(fresnelExact(below, n, 1.f), 1.f);
    EXPECT_EQ(fresnelExact(beyond, n, 1.f), 1.f);
    EXPECT_EQ(fresnelSchlick(beyond, n, 1.f), 1.f);
    Vec3 d = normalize(Vec3(std::sin(critical + 0.01f), 0, -std::cos(critical + 0.01f)));
    Vec3 out;
    EXPECT_FALSE(refractDirection(d, Vec3(0, 0, 1), n, out));
    Vec3 d2 = normalize(Vec3(std::sin(critical - 0.01f), 0, -std::cos(critical - 0.01f)));
    EXPECT_TRUE(refractDirection(d2, Vec3(0, 0, 1), n, out));
}

TEST(Refraction, SnellDirection) {
    const float n = 1.5f, theta = 0.6f;
    Vec3 d(std::sin(theta), 0, -std::cos(theta));
    Vec3 t;
    ASSERT_TRUE(refractDirection(d, Vec3(0, 0, 1), 1.f / n, t));
    EXPECT_NEAR(std::sin(theta), n * t.x, 1e-5f);  // n1 sin(i) = n2 sin(t)
    EXPECT_LT(t.z, 0.f);
}

// A slab of thickness h shifts a ray sideways by h sin(i) (1 - cos(i) / sqrt(n^2 - sin^2(i))).
TEST(Refraction, GlassSlabLateralShift) {
    const float n = 1.5f, h = 1.f, theta = 0.5f;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(glassGeode(makeBox({-20, -20, -h}, {20, 20, 0}), n));
    root->addChild(backdrop(-10, {1, 1, 1, 1}));
    RenderSettings s;
    s.width = s.height = 8;
    s.depth = 4;
    s.headlight = false;
    PreparedScene ps = prepareSceneGraph(root.get(), "slab", s);
    Tracer tracer(ps.scene, *ps.accel, s);
    Ray ray;
    ray.origin = Vec3(-3.f * std::tan(theta), 0, 3);
    ray.dir = Vec3(std::sin(theta), 0, -std::cos(theta));
    RayLog log;
    RayCounts rc;
    int id = log.beginRay(-1, RayKind::Primary, ray, Vec3(1.f), s.depth);
    tracer.trace(ray, RayCone{}, s.depth, rc, &log, id);
    auto refr = log.ofKind(RayKind::Refraction);
    ASSERT_GE(refr.size(), 2u);
    const Ray& inside = refr[0]->ray;
    const Ray& out = refr[1]->ray;
    // The exit ray is parallel to the incoming one...
    EXPECT_NEAR(out.dir.x, ray.dir.x, 1e-5f);
    EXPECT_NEAR(out.dir.z, ray.dir.z, 1e-5f);
    EXPECT_LT(inside.dir.x, ray.dir.x);  // bent towards the normal inside
    // ...displaced perpendicular to itself by the analytic amount.
    Vec3 rel = out.origin - ray.origin;
    Vec3 perp = rel - ray.dir * dot(rel, ray.dir);
    float expected =
        h * std::sin(theta) * (1.f - std::cos(theta) / std::sqrt(n * n - std::sin(theta) * std::sin(theta)));
    EXPECT_NEAR(length(perp), expected, 1e-4f);
    EXPECT_NEAR(out.origin.z, -h, 1e-4f);
}

// The reflection child at normal incidence carries the weight ((n-1)/(n+1))^2.
TEST(Refraction, NormalIncidenceReflectanceWeight) {
    const float n = 1.5f;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(glassGeode(makeBox({-20, -20, -1}, {20, 20, 0}), n));
    RenderSettings s;
    s.depth = 1;
    s.headlight = false;
    PreparedScene ps = prepareSceneGraph(root.get(), "slab", s);
    Tracer tracer(ps.scene, *ps.accel, s);
    Ray ray;
    ray.origin = Vec3(0.3f, 0.2f, 5);
    ray.dir = Vec3(0, 0, -1);
    RayLog log;
    RayCounts rc;
    tracer.trace(ray, RayCone{}, s.depth, rc, &log, log.beginRay(-1, RayKind::Primary, ray, Vec3(1.f), 1));
    auto refl = log.ofKind(RayKind::Reflection);
    auto refr = log.ofKind(RayKind::Refraction);
    ASSERT_EQ(refl.size(), 1u);
    ASSERT_EQ(refr.size(), 1u);
    float r0 = (n - 1) / (n + 1) * ((n - 1) / (n + 1));
    EXPECT_NEAR(refl[0]->weight.x, r0, 1e-6f);
    EXPECT_NEAR(refr[0]->weight.x, 1.f - r0, 1e-6f);
    EXPECT_NEAR(refr[0]->ray.dir.z, -1.f, 1e-6f);  // undeviated
}

// Inside a glass block, a ray meeting the top face beyond the critical angle
// is reflected whole: no refraction child, reflection weight 1.
TEST(Refraction, TotalInternalReflectionInTracer) {
    const float n = 1.5f;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(glassGeode(makeBox({-20, -20, -2}, {20, 20, 0}), n));
    RenderSettings s;
    s.depth = 1;
    s.headlight = false;
    PreparedScene ps = prepareSceneGraph(root.get(), "block", s);
    Tracer tracer(ps.scene, *ps.accel, s);
    float angle = std::asin(1.f / n) + 0.1f;
    Ray ray;
    ray.origin = Vec3(0, 0, -1);
    ray.dir = Vec3(std::sin(angle), 0, std::cos(angle));
    MediumStack inGlass = MediumStack().entered(ps.scene.triangleMaterial[0], n);
    RayLog log;
    RayCounts rc;
    tracer.trace(ray, RayCone{}, s.depth, rc, &log, log.beginRay(-1, RayKind::Primary, ray, Vec3(1.f), 1), inGlass);
    EXPECT_TRUE(log.ofKind(RayKind::Refraction).empty());
    auto refl = log.ofKind(RayKind::Reflection);
    ASSERT_EQ(refl.size(), 1u);
    EXPECT_FLOAT_EQ(refl[0]->weight.x, 1.f);
    EXPECT_LT(refl[0]->ray.dir.z, 0.f);
}

// A closed sphere of index 1 with a black material shows exactly what lies behind it.
TEST(Refraction, IndexOneSphereIsInvisible) {
    RenderSettings s;
    s.width = s.height = 48;
    s.depth = 4;
    s.threads = 2;
    s.headlight = false;
    s.camera.eye = Vec3(0, 0, 10);
    s.camera.center = Vec3(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    osg::ref_ptr<osg::Group> without = new osg::Group;
    osg::ref_ptr<osg::Geode> back = backdrop(-5, {0.2f, 0.6f, 0.9f, 1});
    // A second, differently coloured patch so a shifted image would show.
    osg::ref_ptr<osg::Geode> patch = backdrop(-4.9f, {0.9f, 0.3f, 0.1f, 1}, 0.7f);
    without->addChild(back);
    without->addChild(patch);
    osg::ref_ptr<osg::Group> with = new osg::Group;
    with->addChild(back);
    with->addChild(patch);
    with->addChild(glassGeode(makeSphere({0, 0, 0}, 1.5f, 48, 24), 1.f));
    Image a = test::renderGraph(without.get(), s);
    Image b = test::renderGraph(with.get(), s);
    auto ba = toRGB8(a), bb = toRGB8(b);
    int maxDiff = 0;
    for (size_t i = 0; i < ba.size(); ++i) maxDiff = std::max(maxDiff, std::abs(int(ba[i]) - int(bb[i])));
    EXPECT_LE(maxDiff, 1);
}

// Shadow rays: `opaque` glass blocks a light, `tinted` passes it times transmissiveColor.
TEST(Refraction, ShadowThroughGlassModes) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> floor = new osg::Geode;
    floor->addDrawable(test::makeQuad(-10, -10, 10, 10, 0));
    floor->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    root->addChild(floor);
    osg::ref_ptr<osg::Geode> pane = glassGeode(makeBox({-2, -2, 1}, {2, 2, 1.2f}), 1.5f);
    pane->addDescription("Photorealism: Material.transmissiveColor 0.5 0.8 1");
    root->addChild(pane);
    root->addChild(
        test::makeLight(1, {0.5f, 0.5f, 5, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()));
    RenderSettings s;
    s.depth = 0;
    s.headlight = false;
    PreparedScene ps = prepareSceneGraph(root.get(), "pane", s);
    auto shadeAt = [&](GlassShadows mode) {
        RenderSettings m = s;
        m.glassShadows = mode;
        Tracer tracer(ps.scene, *ps.accel, m);
        // The floor point straight under the light, below the pane.
        Ray down;
        down.origin = Vec3(0.5f, 0.5f, 0.5f);
        down.dir = Vec3(0, 0, -1);
        RayCounts rc;
        return tracer.trace(down, RayCone{}, 0, rc);
    };
    Vec3 opaque = shadeAt(GlassShadows::Opaque);
    Vec3 tinted = shadeAt(GlassShadows::Tinted);
    EXPECT_NEAR(opaque.x, 0.f, 1e-6f);
    // Two crossings of the pane (top and bottom): transmission squared, light
    // at distance 5 straight above: N.L = 1, no attenuation.
    EXPECT_NEAR(tinted.x, 0.25f, 1e-5f);
    EXPECT_NEAR(tinted.y, 0.64f, 1e-5f);
    EXPECT_NEAR(tinted.z, 1.f, 1e-5f);
}
