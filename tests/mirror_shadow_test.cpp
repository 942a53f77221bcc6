// Mirrors, shadows (docs/rendering-model.md, sections 4-5) and their Photorealism
// flags, on analytic scenes whose pixel values follow from the formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/ClearNode>
#include <sstream>

#include "tests/test_util.h"

using namespace specula;
using test::TraceScene;

namespace {

constexpr float kTol = 1.f / 255.f;

void expectColor(Vec3 got, Vec3 want, const std::string& what, float tol = kTol) {
    EXPECT_NEAR(got.x, want.x, tol) << what;
    EXPECT_NEAR(got.y, want.y, tol) << what;
    EXPECT_NEAR(got.z, want.z, tol) << what;
}

RenderSettings settingsFor(Vec3 eye, Vec3 center, int depth = 2) {
    RenderSettings s;
    s.width = 33;
    s.height = 33;
    s.threads = 1;
    s.headlight = false;
    s.depth = depth;
    s.camera.eye = eye;
    s.camera.center = center;
    s.camera.up = Vec3(0, 0, 1);
    return s;
}

/// An unlit geode of colour `c` holding `g`, optionally a mirror.
osg::ref_ptr<osg::Geode> unlit(osg::Geometry* g, osg::Vec4 c, const char* reflective = nullptr,
                               const std::string& name = "") {
    test::setOverallColor(g, c);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g, name);
    test::setUnlit(geode);
    if (reflective) geode->addDescription(std::string("Photorealism: Material.reflectiveColor ") + reflective);
    return geode;
}

/// A mirror at z = 0 seen at 45 degrees from (0,-5,5); the reflected ray from
/// its centre travels along (0,1,1) and meets the wall y = 5 at (0,5,5).
osg::ref_ptr<osg::Group> mirrorScene(const char* wallReflective = nullptr, bool withWall = true) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(unlit(test::makeQuad(-1, -1, 1, 1, 0), {0.1f, 0.1f, 0.1f, 1}, "0.5 0.25 1", "mirror"));
    if (withWall)
        root->addChild(unlit(test::makeQuad4({-3, 5, 0}, {3, 5, 0}, {3, 5, 10}, {-3, 5, 10}, {0, -1, 0}),
                             {0.2f, 0.8f, 0.4f, 1}, wallReflective, "wall"));
    return root;
}

const Vec3 kEye(0, -5, 5), kOrigin(0, 0, 0);
const Vec3 kBackground(0.2f, 0.2f, 0.4f);  // OSG's default clear colour

}  // namespace

TEST(Mirror, ShowsTheReflectedColourWeightedPerChannel) {
    TraceScene ts(mirrorScene(), settingsFor(kEye, kOrigin, 1));
    // local 0.1 + (0.5, 0.25, 1) * (0.2, 0.8, 0.4)
    expectColor(ts.towards(kOrigin), {0.2f, 0.3f, 0.5f}, "mirror centre");
    EXPECT_EQ(ts.counts.reflection, 1u);
    // Off centre too: the wall is uniform, so every mirror pixel that sees it agrees.
    expectColor(ts.towards(Vec3(0.5f, 0.3f, 0)), {0.2f, 0.3f, 0.5f}, "off centre");
}

TEST(Mirror, DepthZeroShowsNoReflection) {
    TraceScene ts(mirrorScene(), settingsFor(kEye, kOrigin, 0));
    expectColor(ts.towards(kOrigin), {0.1f, 0.1f, 0.1f}, "local colour only");
    expectColor(ts.pixel(16, 16), {0.1f, 0.1f, 0.1f}, "centre pixel");
    EXPECT_EQ(ts.counts.reflection, 0u);
}

TEST(Mirror, ReflectedMissShowsTheBackground) {
    TraceScene plain(mirrorScene(nullptr, false), settingsFor(kEye, kOrigin, 2));
    expectColor(plain.towards(kOrigin), Vec3(0.1f) + Vec3(0.5f, 0.25f, 1) * kBackground, "default background");
    osg::ref_ptr<osg::ClearNode> clear = new osg::ClearNode;
    clear->setClearColor({0, 1, 0.2f, 1});
    clear->addChild(mirrorScene(nullptr, false));
    TraceScene green(clear, settingsFor(kEye, kOrigin, 2));
    expectColor(green.towards(kOrigin), {0.1f, 0.35f, 0.3f}, "ClearNode background");
    // A primary ray that misses returns the background itself.
    expectColor(green.towards(Vec3(0, 10, 10)), {0, 1, 0.2f}, "primary miss");
}

TEST(Mirror, DepthLimitsTheBounces) {
    // The wall is a mirror too: at depth 1 it shows only its local colour,
    // at depth 2 it adds its own reflection (up and back: the background).
    Vec3 depth1(0.2f, 0.3f, 0.5f);
    Vec3 depth2 = depth1 + Vec3(0.5f, 0.25f, 1) * Vec3(1, 1, 1) * kBackground;
    for (int depth : {1, 2, 5}) {
        TraceScene ts(mirrorScene("1 1 1"), settingsFor(kEye, kOrigin, depth));
        expectColor(ts.towards(kOrigin), depth == 1 ? depth1 : depth2, "depth " + std::to_string(depth));
        EXPECT_EQ(ts.counts.reflection, depth == 1 ? 1u : 2u) << "depth " << depth;
    }
}

TEST(Mirror, FacingMirrorsSumAGeometricSeries) {
    // Two parallel mirrors x = -1 and x = 1 facing each other, reflectance
    // 0.5, unlit local colour 0.1: a ray bouncing between them collects
    // 0.1 * (1 + 0.5 + ... + 0.5^d) at depth d.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(unlit(test::makeQuad4({1, -100, -10}, {1, 100, -10}, {1, 100, 10}, {1, -100, 10}, {-1, 0, 0}),
                         {0.1f, 0.1f, 0.1f, 1}, "0.5 0.5 0.5", "right"));
    root->addChild(unlit(test::makeQuad4({-1, 100, -10}, {-1, -100, -10}, {-1, -100, 10}, {-1, 100, 10}, {1, 0, 0}),
                         {0.1f, 0.1f, 0.1f, 1}, "0.5 0.5 0.5", "left"));
    for (int depth : {0, 1, 2, 3, 6, 10}) {
        TraceScene ts(root, settingsFor(Vec3(0, 0, 0), Vec3(1, 0.1f, 0), depth));
        float want = 0.1f * (1.f - std::pow(0.5f, float(depth + 1))) / 0.5f;
        expectColor(ts.towards(Vec3(1, 0.1f, 0)), Vec3(want), "depth " + std::to_string(depth), 1e-4f);
        EXPECT_EQ(ts.counts.reflection, uint64_t(depth));
    }
}

TEST(Mirror, LitMirrorAddsItsLocalLighting) {
    // Lit by the headlight, default white material: local = 0.1 + 0.8 cos 45.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> mirror = test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0), "mirror");
    mirror->addDescription("Photorealism: Material.reflectiveColor 0.2 0.2 0.2");
    root->addChild(mirror);
    root->addChild(unlit(test::makeQuad4({-3, 5, 0}, {3, 5, 0}, {3, 5, 10}, {-3, 5, 10}, {0, -1, 0}),
                         {0.2f, 0.8f, 0.4f, 1}, nullptr, "wall"));
    RenderSettings s = settingsFor(kEye, kOrigin, 2);
    s.headlight = true;
    TraceScene ts(root, s);
    float local = 0.1f + 0.8f * std::cos(3.14159265f / 4);
    expectColor(ts.towards(kOrigin), Vec3(local) + Vec3(0.04f, 0.16f, 0.08f), "lit mirror");
}

TEST(Mirror, MirrorFlagInheritedFromAParent) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Group> mirrors = new osg::Group;
    mirrors->setName("mirrors");
    mirrors->getOrCreateUserDataContainer()->addUserObject(
        new osg::StringValueObject("flag", "Photorealism: Material.reflectiveColor 0.5 0.25 1"));
    mirrors->addChild(unlit(test::makeQuad(-1, -1, 1, 1, 0), {0.1f, 0.1f, 0.1f, 1}));
    root->addChild(mirrors);
    root->addChild(
        unlit(test::makeQuad4({-3, 5, 0}, {3, 5, 0}, {3, 5, 10}, {-3, 5, 10}, {0, -1, 0}), {0.2f, 0.8f, 0.4f, 1}));
    TraceScene ts(root, settingsFor(kEye, kOrigin, 1));
    expectColor(ts.towards(kOrigin), {0.2f, 0.3f, 0.5f}, "inherited mirror");
}

// ---- shadows ------------------------------------------------------------------

namespace {

/// Ground z = 0 (ambient 0.5, diffuse 0.8) under light 1 at (0,0,10)
/// (diffuse 1, ambient 0.2), global ambient 0.1, an occluder quad at
/// z = `occluderZ` over [-1,1]^2, seen from (8,0,3) so no primary ray
/// crosses the occluder on its way to the ground near the origin.
struct ShadowScene {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Group> occluders = new osg::Group;
    explicit ShadowScene(osg::Vec4 light = {0, 0, 10, 1}) {
        osg::ref_ptr<osg::Geode> ground = test::geodeOf(test::makeQuad(-10, -10, 10, 10, 0), "ground");
        ground->getOrCreateStateSet()->setAttribute(test::makeMaterial({0.5f, 0.5f, 0.5f, 1}, {0.8f, 0.8f, 0.8f, 1}));
        root->addChild(ground);
        root->getOrCreateStateSet()->setAttribute(test::makeLightModel({0.1f, 0.1f, 0.1f, 1}));
        root->addChild(
            test::makeLight(1, light, {1, 1, 1, 1}, {0, 0, 0, 1}, {0.2f, 0.2f, 0.2f, 1}, root->getOrCreateStateSet()));
        occluders->setName("occluders");
        root->addChild(occluders);
    }
    osg::Geode* addOccluder(float z, const char* castShadow = nullptr) {
        osg::ref_ptr<osg::Geode> o = unlit(test::makeQuad(-1, -1, 1, 1, z), {1, 0, 1, 1});
        if (castShadow) o->addDescription(std::string("Photorealism: Material.castShadow ") + castShadow);
        occluders->addChild(o);
        return o.get();
    }
    TraceScene trace() { return TraceScene(root, settingsFor(Vec3(8, 0, 3), kOrigin, 2)); }
};

const float kAmbientOnly = 0.05f + 0.1f;      // global 0.1*0.5 + light 0.2*0.5
const float kLitBelow = kAmbientOnly + 0.8f;  // N.L = 1 straight below the light

}  // namespace

TEST(Shadow, OccluderLeavesAmbientOnly) {
    ShadowScene sc;
    sc.addOccluder(5);
    TraceScene ts = sc.trace();
    test::Recorder rec;
    expectColor(ts.towards(kOrigin, &rec), Vec3(kAmbientOnly), "in the shadow");
    ASSERT_FALSE(rec.rays.empty());
    ASSERT_EQ(rec.rays[0].lights.size(), 1u);
    EXPECT_EQ(rec.rays[0].lights[0].shadow, LightTerm::Shadow::Blocked);
    EXPECT_EQ(ts.counts.shadow, 1u);
    // (5,0,0) sees the light past the occluder's edge (x = 2.5 at z = 5).
    float nl = 10.f / std::sqrt(125.f);
    expectColor(ts.towards(Vec3(5, 0, 0)), Vec3(kAmbientOnly + 0.8f * nl), "beside the shadow");
}

TEST(Shadow, CastShadowZeroLetsShadowRaysThrough) {
    ShadowScene sc;
    sc.addOccluder(5, "0");
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kLitBelow), "castShadow 0: lit");
    // The occluder itself is still seen by primary rays.
    expectColor(ts.towards(Vec3(0, 0, 5)), {1, 0, 1}, "the occluder is visible");
}

TEST(Shadow, CastShadowOneIsTheDefault) {
    ShadowScene sc;
    sc.addOccluder(5, "1");
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kAmbientOnly), "castShadow 1: shadowed");
}

TEST(Shadow, SearchContinuesPastANonCaster) {
    ShadowScene sc;
    sc.addOccluder(5, "0");
    sc.addOccluder(7);  // behind the non-caster, casting
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kAmbientOnly), "the caster behind still shadows");
}

TEST(Shadow, CastShadowInheritedFromAParent) {
    ShadowScene sc;
    sc.occluders->addDescription("Photorealism: Material.castShadow 0");
    sc.addOccluder(5);
    sc.addOccluder(7);
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kLitBelow), "both occluders inherit castShadow 0");
    // A child setting castShadow 1 wins over its parent.
    ShadowScene sc2;
    sc2.occluders->addDescription("Photorealism: Material.castShadow 0");
    sc2.addOccluder(5);
    sc2.addOccluder(7, "1");
    TraceScene ts2 = sc2.trace();
    expectColor(ts2.towards(kOrigin), Vec3(kAmbientOnly), "the nearest flag wins");
}

TEST(Shadow, NothingBeyondThePointLightShadows) {
    ShadowScene sc;
    sc.addOccluder(12);  // above the light at z = 10
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kLitBelow), "occluder beyond the light");
}

TEST(Shadow, DirectionalLightShadow) {
    ShadowScene sc({0, 0, 1, 0});
    sc.addOccluder(50);
    TraceScene ts = sc.trace();
    expectColor(ts.towards(kOrigin), Vec3(kAmbientOnly), "directional light, occluder far above");
    expectColor(ts.towards(Vec3(3, 0, 0)), Vec3(kLitBelow), "directional light, beside the shadow");
}

TEST(Shadow, MirrorSeesTheShadow) {
    // The shadowed spot seen in a mirror is shadowed too: shadow rays are cast at every hit.
    ShadowScene sc;
    sc.addOccluder(5);
    // A vertical mirror at x = -3 facing +x, seen from (8,0,3) looking at (-3,0,1.5):
    // the reflected ray comes back down towards the ground.
    osg::ref_ptr<osg::Geode> m =
        unlit(test::makeQuad4({-3, -2, 0.5f}, {-3, 2, 0.5f}, {-3, 2, 4}, {-3, -2, 4}, {1, 0, 0}), {0, 0, 0, 1}, "1 1 1",
              "mirror");
    sc.root->addChild(m);
    TraceScene ts = sc.trace();
    // Aim so the reflection lands on the ground at the origin: mirror image of the origin is (-6,0,0).
    Vec3 eye(8, 0, 3), image(-6, 0, 0);
    float t = (-3.f - eye.x) / (image.x - eye.x);
    Vec3 onMirror = eye + (image - eye) * t;
    expectColor(ts.towards(onMirror), Vec3(kAmbientOnly), "shadow seen in the mirror");
    EXPECT_EQ(ts.counts.reflection, 1u);
}
