// Self-intersection: the one function that places
// secondary-ray origins, tested like pbrt-v4's Triangle.Reintersect across
// scales 1e-4 .. 1e6 and far from the origin, and end to end as "no shadow
// acne" on a lit convex object at three scales.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "core/base/ray_offset.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

struct Dvec {
    double x, y, z;
};
Dvec dv(Vec3 v) {
    return {v.x, v.y, v.z};
}
Dvec operator-(Dvec a, Dvec b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
double ddot(Dvec a, Dvec b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
Dvec dcross(Dvec a, Dvec b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dlen(Dvec a) {
    return std::sqrt(ddot(a, a));
}

/// A RenderScene holding one triangle, for the accelerator.
RenderScene oneTriangle(Vec3 a, Vec3 b, Vec3 c) {
    RenderScene s;
    s.positions = {a, b, c};
    Vec3 n = normalize(cross(b - a, c - a));
    s.normals = {n, n, n};
    s.uvs = {Vec2(), Vec2(), Vec2()};
    s.colors = {Vec4(1, 1, 1, 1), Vec4(1, 1, 1, 1), Vec4(1, 1, 1, 1)};
    s.triangles = {{0u, 1u, 2u}};
    s.triangleMaterial = {0u};
    s.triangleSource = {TriangleSource{}};
    s.materials = {Material{}};
    return s;
}

class Rng {
public:
    explicit Rng(uint32_t seed) : m_gen(seed) {}
    double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(m_gen); }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    Dvec direction() {
        double z = 1 - 2 * uniform(), phi = 2 * 3.14159265358979323846 * uniform();
        double r = std::sqrt(std::max(0.0, 1 - z * z));
        return {r * std::cos(phi), r * std::sin(phi), z};
    }

private:
    std::mt19937 m_gen;
};

struct RandomTriangle {
    Vec3 p[3];
    double scale = 0, offset = 0;
};

/// Vertices within `scale` of a centre at distance `offset` from the origin.
RandomTriangle randomTriangle(Rng& rng) {
    RandomTriangle t;
    t.scale = std::pow(10.0, rng.uniform(-4, 6));
    t.offset = rng.uniform() < 0.2 ? 0.0 : std::pow(10.0, rng.uniform(-4, 5));
    Dvec c = rng.direction();
    for (auto& p : t.p) {
        Dvec d = rng.direction();
        double r = t.scale * rng.uniform(0.1, 1.0);
        p = Vec3(float(c.x * t.offset + d.x * r), float(c.y * t.offset + d.y * r), float(c.z * t.offset + d.z * r));
    }
    return t;
}

std::string describe(const RandomTriangle& t, float u, float v, Dvec dir) {
    std::ostringstream o;
    o.precision(9);
    o << "scale " << t.scale << " offset " << t.offset << " vertices";
    for (const auto& p : t.p) o << " (" << p.x << ", " << p.y << ", " << p.z << ")";
    o << " u " << u << " v " << v << " dir (" << dir.x << ", " << dir.y << ", " << dir.z << ")";
    return o.str();
}

}  // namespace

TEST(RayOffset, SurfacePointErrorBoundHolds) {
    Rng rng(7);
    int checked = 0;
    for (int i = 0; i < 20000; ++i) {
        RandomTriangle t = randomTriangle(rng);
        float u = float(rng.uniform()), v = float(rng.uniform());
        if (u + v > 1) {
            u = 1 - u;
            v = 1 - v;
        }
        SurfacePoint sp = surfacePoint(t.p[0], t.p[1], t.p[2], u, v);
        double w = 1.0 - double(u) - double(v);
        for (int k = 0; k < 3; ++k) {
            double exact = w * t.p[0][k] + double(u) * t.p[1][k] + double(v) * t.p[2][k];
            ASSERT_LE(std::fabs(double(sp.p[k]) - exact), double(sp.error[k]))
                << "axis " << k << ": " << describe(t, u, v, {0, 0, 0});
        }
        ++checked;
    }
    EXPECT_EQ(checked, 20000);
}

TEST(RayOffset, SpawnedRaysNeverReintersectTheirTriangle) {
    // pbrt-v4's Triangle.Reintersect: rays leaving a random hit point in
    // random directions must not find the triangle again. Uses the real
    // Embree accelerator; also checks, in double precision, that the origin
    // lies strictly on the side the ray leaves to, and that the push is small.
    Rng rng(12345);
    int triangles = 0, rays = 0, grazing = 0;
    double worstRelativePush = 0;
    for (int i = 0; i < 300; ++i) {
        RandomTriangle t = randomTriangle(rng);
        Dvec nd = dcross(dv(t.p[1]) - dv(t.p[0]), dv(t.p[2]) - dv(t.p[0]));
        Vec3 ng = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
        if (dlen(nd) == 0 || length(ng) == 0 || !isFinite(ng)) continue;  // collapsed in float
        RenderScene scene = oneTriangle(t.p[0], t.p[1], t.p[2]);
        std::unique_ptr<Accelerator> accel = createEmbreeAccelerator(scene);
        ++triangles;
        double maxCoord = 0;
        for (const auto& p : t.p)
            maxCoord = std::max({maxCoord, double(std::fabs(p.x)), double(std::fabs(p.y)), double(std::fabs(p.z))});
        Dvec nUnit{nd.x / dlen(nd), nd.y / dlen(nd), nd.z / dlen(nd)};
        for (int j = 0; j < 100; ++j) {
            float u = float(rng.uniform()), v = float(rng.uniform());
            if (u + v > 1) {
                u = 1 - u;
                v = 1 - v;
            }
            Dvec d = rng.direction();
            if (j % 10 == 0) {
                // Grazing: nearly in the plane, tilted by 1e-2 .. 1e-4 radians.
                double tilt = std::pow(10.0, rng.uniform(-4, -2)) * (rng.uniform() < 0.5 ? -1 : 1);
                double along = ddot(d, nUnit);
                Dvec inPlane{d.x - nUnit.x * along, d.y - nUnit.y * along, d.z - nUnit.z * along};
                double l = dlen(inPlane);
                if (l == 0) continue;
                d = {inPlane.x / l + nUnit.x * tilt, inPlane.y / l + nUnit.y * tilt, inPlane.z / l + nUnit.z * tilt};
                ++grazing;
            }
            Vec3 dir = normalize(Vec3(float(d.x), float(d.y), float(d.z)));
            double dirSide = ddot(dv(dir), nd);
            if (dirSide == 0) continue;
            SurfacePoint sp = surfacePoint(t.p[0], t.p[1], t.p[2], u, v);
            Vec3 o = offsetRayOrigin(sp, ng, dir);
            ++rays;
            // In exact arithmetic the ray then never meets the triangle's plane.
            double originSide = ddot(dv(o) - dv(t.p[0]), nd);
            ASSERT_TRUE(originSide != 0 && (originSide > 0) == (dirSide > 0))
                << "origin on the wrong side: " << describe(t, u, v, d);
            // ... and the push is small, relative to the coordinates.
            double w = 1.0 - double(u) - double(v);
            Dvec exact{w * t.p[0].x + u * double(t.p[1].x) + v * double(t.p[2].x),
                       w * t.p[0].y + u * double(t.p[1].y) + v * double(t.p[2].y),
                       w * t.p[0].z + u * double(t.p[1].z) + v * double(t.p[2].z)};
            double push = dlen(dv(o) - exact) / maxCoord;
            worstRelativePush = std::max(worstRelativePush, push);
            ASSERT_LT(push, 1e-5) << describe(t, u, v, d);
            Ray ray;
            ray.origin = o;
            ray.dir = dir;
            Hit hit;
            ASSERT_FALSE(accel->intersect(ray, hit)) << "re-hit at t " << hit.t << ": " << describe(t, u, v, d);
            ASSERT_FALSE(accel->occluded(ray)) << "occluded by itself: " << describe(t, u, v, d);
        }
    }
    EXPECT_GT(triangles, 250);
    EXPECT_GT(rays, 25000);
    EXPECT_GT(grazing, 2500);
    RecordProperty("worst_relative_push", std::to_string(worstRelativePush));
}

TEST(RayOffset, RaysAimedAtTheTriangleStillHitIt) {
    // The converse, so the test above cannot pass by an accelerator that
    // never hits: a ray from a point above the triangle towards its hit
    // point does find it.
    Rng rng(99);
    int hits = 0, tries = 0;
    for (int i = 0; i < 50; ++i) {
        RandomTriangle t = randomTriangle(rng);
        Vec3 ng = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
        if (length(ng) == 0 || !isFinite(ng)) continue;
        RenderScene scene = oneTriangle(t.p[0], t.p[1], t.p[2]);
        std::unique_ptr<Accelerator> accel = createEmbreeAccelerator(scene);
        Vec3 centroid = (t.p[0] + t.p[1] + t.p[2]) / 3.f;
        float size = length(t.p[1] - t.p[0]);
        Ray ray;
        ray.origin = centroid + normalize(ng) * size;
        ray.dir = normalize(centroid - ray.origin);
        Hit hit;
        ++tries;
        hits += accel->intersect(ray, hit) ? 1 : 0;
    }
    EXPECT_GT(tries, 40);
    EXPECT_EQ(hits, tries);
}

// ---- end to end: no acne on a lit convex object ---------------------------------

namespace {

struct AcneCount {
    int sphereHits = 0, litSide = 0, acne = 0, reflections = 0, reflectionRehits = 0;
};

/// A tessellated mirror sphere of radius `scale` lit by a point light, the
/// camera and the light scaled with it. Counts the pixels whose hit faces the
/// light (geometric normal, so the polytope's convexity guarantees a clear
/// path) yet is reported shadowed, and reflected rays that hit the sphere again.
AcneCount countAcne(double scale) {
    auto at = [&](double x, double y, double z) {
        return osg::Vec3(float(x * scale), float(y * scale), float(z * scale));
    };
    osg::Vec3 centre = at(0.5, -0.25, 1);
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> sphere = test::geodeOf(test::makeSphere(centre, float(scale), 96, 48), "sphere");
    sphere->addDescription("Photorealism: Material.reflectiveColor 0.5 0.5 0.5");
    root->addChild(sphere);
    osg::Vec3 light = centre + at(4, -3, 3);
    root->addChild(
        test::makeLight(1, osg::Vec4(light, 1), {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()));
    RenderSettings s;
    s.width = 64;
    s.height = 64;
    s.threads = 1;
    s.depth = 1;
    s.headlight = false;
    osg::Vec3 eye = centre + at(0, -4, 0.5);
    s.camera.eye = Vec3(eye.x(), eye.y(), eye.z());
    s.camera.center = Vec3(centre.x(), centre.y(), centre.z());
    s.camera.up = Vec3(0, 0, 1);
    test::TraceScene ts(root, s);
    AcneCount c;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            test::Recorder rec;
            ts.pixel(x, y, &rec);
            if (rec.rays.empty() || !rec.rays[0].hasHit) continue;
            ++c.sphereHits;
            const test::RecordedRay& primary = rec.rays[0];
            for (const LightTerm& lt : primary.lights) {
                if (lt.shadow == LightTerm::Shadow::NotTraced) continue;
                Vec3 l = normalize(lt.shadowRay.dir);
                Vec3 ngOut = primary.surface.ng;  // CCW from outside: outward
                if (dot(ngOut, l) <= 1e-3f) continue;
                ++c.litSide;
                if (lt.shadow == LightTerm::Shadow::Blocked) ++c.acne;
            }
            for (const test::RecordedRay& r : rec.rays)
                if (r.kind == RayKind::Reflection) {
                    ++c.reflections;
                    if (r.hasHit) ++c.reflectionRehits;
                }
        }
    return c;
}

}  // namespace

class NoAcne : public ::testing::TestWithParam<double> {};

TEST_P(NoAcne, LitConvexSphere) {
    AcneCount c = countAcne(GetParam());
    EXPECT_GT(c.sphereHits, 1000) << "the sphere fills a good part of the image";
    EXPECT_GT(c.litSide, 500) << "enough lit-side hits to mean something";
    EXPECT_EQ(c.acne, 0) << c.acne << " of " << c.litSide << " lit-side hits reported shadowed";
    EXPECT_EQ(c.reflections, c.sphereHits);
    EXPECT_EQ(c.reflectionRehits, 0) << c.reflectionRehits << " of " << c.reflections
                                     << " reflected rays hit the convex sphere again";
}

INSTANTIATE_TEST_SUITE_P(Scales, NoAcne, ::testing::Values(1e-4, 1.0, 1e6),
                         [](const ::testing::TestParamInfo<double>& info) {
                             return info.param < 1   ? std::string("Scale1em4")
                                    : info.param > 1 ? std::string("Scale1e6")
                                                     : std::string("Scale1");
                         });
