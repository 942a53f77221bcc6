// The prism of scenes/glass.osgt: black at depth 2 because most rays that enter
// it meet the second face beyond the critical angle (total internal reflection) and the
// depth runs out inside the glass; at depth 3 the same rays leave it and show what lies
// behind, tinted by the prism's transmissiveColor once per crossing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;
using namespace specula::test;

namespace {

const Vec3 kPrismTint{0.9f, 0.95f, 1.0f};  // GlassPrism's transmissiveColor in the generator

RenderSettings closeUp(int depth) {
    RenderSettings s;
    s.width = 200;
    s.height = 160;
    s.threads = 1;
    s.depth = depth;
    s.camera.eye = Vec3{1.2f, -3, 0.7f};
    s.camera.center = Vec3{1.5f, 0, 0.45f};
    s.camera.up = Vec3{0, 0, 1};
    s.camera.fovyDeg = 30;
    return s;
}

osg::ref_ptr<osg::Node> glassScene() {
    return loadSceneFile(sourcePath("scenes/glass.osgt"));
}

bool isPrism(const RecordedRay& r) {
    if (!r.hasHit || !r.surface.material) return false;
    const Material& m = *r.surface.material;
    return m.refractiveIndex == 1.5f && m.transmissive.x == kPrismTint.x && m.transmissive.y == kPrismTint.y &&
           m.transmissive.z == kPrismTint.z;
}

std::vector<int> children(const Recorder& rec, int parent, RayKind kind) {
    std::vector<int> ids;
    for (size_t i = 0; i < rec.rays.size(); ++i)
        if (rec.rays[i].parent == parent && rec.rays[i].kind == kind) ids.push_back(int(i));
    return ids;
}

// Unpolarised dielectric Fresnel reflectance, written out independently of the engine.
double fresnel(double cosI, double n1, double n2) {
    const double sinT = n1 / n2 * std::sqrt(std::max(0.0, 1 - cosI * cosI));
    if (sinT >= 1) return 1;
    const double cosT = std::sqrt(1 - sinT * sinT);
    const double rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
    const double rp = (n1 * cosT - n2 * cosI) / (n1 * cosT + n2 * cosI);
    return 0.5 * (rs * rs + rp * rp);
}

double cosToNormal(const Ray& r, const SurfaceHit& sh) {
    const Vec3 d = normalize(r.dir);
    return std::fabs(double(dot(d, normalize(sh.ng))));
}

float maxChannel(Vec3 c) {
    return std::max(c.x, std::max(c.y, c.z));
}

const int kX = 105, kY = 70;  // a pixel in the middle of the prism's front face

}  // namespace

TEST(GlassScene, PrismAtDepthTwoEndsInsideByTotalInternalReflection) {
    osg::ref_ptr<osg::Node> root = glassScene();
    TraceScene ts(root.get(), closeUp(2));
    Recorder rec;
    const Vec3 c = ts.pixel(kX, kY, &rec);
    ASSERT_FALSE(rec.rays.empty());
    const RecordedRay& primary = rec.rays[0];
    ASSERT_TRUE(isPrism(primary));
    EXPECT_TRUE(primary.surface.frontFace) << "the prism's faces point outwards: the primary ray enters";
    const auto inside = children(rec, 0, RayKind::Refraction);
    ASSERT_EQ(inside.size(), 1u);
    const RecordedRay& r1 = rec.rays[size_t(inside[0])];
    ASSERT_TRUE(isPrism(r1));
    EXPECT_FALSE(r1.surface.frontFace) << "inside, the ray meets the next face from behind: leaving";
    // Beyond the critical angle asin(1/1.5) = 41.8 deg: no refraction, reflection of weight 1.
    const double sinI = std::sqrt(1 - std::pow(cosToNormal(r1.ray, r1.surface), 2));
    EXPECT_GT(sinI, 1 / 1.5);
    EXPECT_TRUE(children(rec, inside[0], RayKind::Refraction).empty());
    const auto tir = children(rec, inside[0], RayKind::Reflection);
    ASSERT_EQ(tir.size(), 1u);
    const RecordedRay& r2 = rec.rays[size_t(tir[0])];
    EXPECT_EQ(r2.weight.x, 1.f);
    EXPECT_EQ(r2.depthLeft, 0);
    ASSERT_TRUE(isPrism(r2)) << "still inside when the depth runs out";
    EXPECT_TRUE(children(rec, tir[0], RayKind::Refraction).empty());
    EXPECT_LT(maxChannel(c), 0.1f) << "only the glass's own (near-black) local shading is left";
}

TEST(GlassScene, PrismShowsWhatIsBehindItTintedAtDepthThree) {
    osg::ref_ptr<osg::Node> root = glassScene();
    TraceScene ts2(root.get(), closeUp(2)), ts3(root.get(), closeUp(3));
    // The first pixel (row by row, on the prism's centre row band) whose ray enters the prism,
    // is totally reflected at the second face, leaves through the third and lands on an opaque
    // surface (floor or wall). Rays through the right half of the face leave towards the glass
    // sphere instead and need more depth.
    int px = -1;
    Recorder rec;
    for (int x = 0; x < 200 && px < 0; ++x) {
        rec = Recorder();
        ts3.pixel(x, kY, &rec);
        if (rec.rays.empty() || !isPrism(rec.rays[0])) continue;
        const auto in = children(rec, 0, RayKind::Refraction);
        if (in.size() != 1) continue;
        const auto tir = children(rec, in[0], RayKind::Reflection);
        if (tir.size() != 1 || !children(rec, in[0], RayKind::Refraction).empty()) continue;
        const auto out = children(rec, tir[0], RayKind::Refraction);
        if (out.size() != 1) continue;
        const RecordedRay& r3 = rec.rays[size_t(out[0])];
        if (r3.hasHit && r3.surface.material->refractiveIndex == 0.f) px = x;
    }
    ASSERT_GE(px, 0) << "no prism pixel on row " << kY << " leaves the prism after one total internal reflection";
    const Vec3 c2 = ts2.pixel(px, kY);
    const Vec3 c3 = ts3.pixel(px, kY);
    const auto in = children(rec, 0, RayKind::Refraction);
    const auto tir = children(rec, in[0], RayKind::Reflection);
    const RecordedRay& r2 = rec.rays[size_t(tir[0])];
    ASSERT_TRUE(isPrism(r2));
    EXPECT_FALSE(r2.surface.frontFace);
    EXPECT_EQ(r2.weight.x, 1.f) << "total internal reflection";
    const RecordedRay& r3 = rec.rays[size_t(children(rec, tir[0], RayKind::Refraction)[0])];
    const Vec3 behind = r3.color;
    EXPECT_GT(maxChannel(behind), 0.2f);
    EXPECT_LT(maxChannel(c2), 0.1f) << "black at depth 2";
    EXPECT_GT(maxChannel(c3), 0.15f) << "not black at depth 3";

    // What depth 3 adds to the pixel is the light from behind, times the tint once per
    // crossing (in and out: tint^2, per channel), times (1 - F) at both crossings (F from
    // the Fresnel equations at the recorded angles); the total internal reflection passes
    // everything. The Fresnel reflection at the exit face (F3 x the glass's own ~0.02
    // shading) is the only other new term: below 0.002.
    const RecordedRay& primary = rec.rays[0];
    const double f1 = fresnel(cosToNormal(primary.ray, primary.surface), 1.0, 1.5);
    const double f3 = fresnel(cosToNormal(r2.ray, r2.surface), 1.5, 1.0);
    const Vec3 added = c3 - c2;
    const double t[3] = {kPrismTint.x, kPrismTint.y, kPrismTint.z};
    const double b[3] = {behind.x, behind.y, behind.z};
    const double a[3] = {added.x, added.y, added.z};
    for (int k = 0; k < 3; ++k) {
        const double expected = t[k] * t[k] * (1 - f1) * (1 - f3) * b[k];
        EXPECT_NEAR(a[k], expected, 0.003) << "channel " << k;
    }
    std::printf(
        "prism pixel (%d,%d): depth 2 (%.4f %.4f %.4f), depth 3 (%.4f %.4f %.4f), behind (%.4f %.4f %.4f), "
        "F_in %.4f F_out %.4f\n",
        px, kY, c2.x, c2.y, c2.z, c3.x, c3.y, c3.z, behind.x, behind.y, behind.z, f1, f3);
}

// Over the whole prism in the close-up: the share of its pixels left near-black per depth.
TEST(GlassScene, PrismDarkShareFallsWithDepth) {
    osg::ref_ptr<osg::Node> root = glassScene();
    double share[9] = {};
    for (int depth : {2, 3, 4, 6, 8}) {
        TraceScene ts(root.get(), closeUp(depth));
        int prism = 0, dark = 0;
        for (int y = 0; y < ts.settings().height; y += 2)
            for (int x = 0; x < ts.settings().width; x += 2) {
                Recorder rec;
                const Vec3 c = ts.pixel(x, y, &rec);
                if (rec.rays.empty() || !isPrism(rec.rays[0])) continue;
                ++prism;
                if (maxChannel(c) < 0.1f) ++dark;
            }
        ASSERT_GT(prism, 200);
        share[depth] = double(dark) / prism;
        std::printf("depth %d: %d prism pixels sampled, %.1f%% near-black (max channel < 0.1)\n", depth, prism,
                    100.0 * share[depth]);
    }
    EXPECT_GT(share[2], 0.9);
    EXPECT_LT(share[3], share[2]);
    EXPECT_LE(share[4], share[3]);
    EXPECT_LT(share[4], 0.05);  // measured 2.3 %
    EXPECT_EQ(share[6], 0.0);
}

// The same from OSG's home view at the thesis's 510x302 (the view `specula render` uses).
TEST(GlassScene, PrismDarkShareFromTheHomeView) {
    osg::ref_ptr<osg::Node> root = glassScene();
    double share[9] = {};
    for (int depth : {2, 3, 4, 6}) {
        RenderSettings s;
        s.width = 510;
        s.height = 302;
        s.threads = 1;
        s.depth = depth;
        TraceScene ts(root.get(), s);
        int prism = 0, dark = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                Recorder rec;
                const Vec3 c = ts.pixel(x, y, &rec);
                if (rec.rays.empty() || !isPrism(rec.rays[0])) continue;
                ++prism;
                if (maxChannel(c) < 0.1f) ++dark;
            }
        ASSERT_GT(prism, 100);
        share[depth] = double(dark) / prism;
        std::printf("home view, depth %d: %d prism pixels, %.1f%% near-black\n", depth, prism, 100.0 * share[depth]);
    }
    EXPECT_GT(share[2], 0.9);  // measured 97.2 %
    EXPECT_LT(share[3], share[2]);
    EXPECT_LT(share[4], 0.05);  // measured 2.4 %
    EXPECT_EQ(share[6], 0.0);
}
