// Hand-computed cases of the fixed-function fragment state beyond the
// camera ray (docs/rendering-model.md, "Transparency" to "Fog"): fog on a
// mirror's ray by the length of its own segment, BlendFuncSeparate's colour
// factors, a lit material's diffuse alpha, the blend stack's depth limit, and
// the alpha test on a mirror's ray.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/AlphaFunc>
#include <osg/BlendFunc>
#include <osg/Fog>
#include <osg/Group>
#include <osg/Material>
#include <string>

#include "core/render/fragment_state.h"
#include "tests/test_util.h"

using namespace specula;
using test::TraceScene;

namespace {

constexpr double kTol = 1.0 / 255.0;

void expectColor(Vec3 got, Vec3 want, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, kTol) << what << ": red";
    EXPECT_NEAR(got.y, want.y, kTol) << what << ": green";
    EXPECT_NEAR(got.z, want.z, kTol) << what << ": blue";
}

osg::ref_ptr<osg::Geode> unlit(osg::ref_ptr<osg::Geometry> g, osg::Vec4 color, const std::string& name) {
    test::setOverallColor(g.get(), color);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), name);
    test::setUnlit(geode.get());
    return geode;
}

/// Looking straight down -Z from (0, 0, 10), 33x33 pixels: pixel (16, 16) sees the origin.
RenderSettings topView(int depth = 2) {
    RenderSettings s;
    s.width = s.height = 33;
    s.threads = 1;
    s.depth = depth;
    s.headlight = false;
    s.camera.eye = Vec3d{0, 0, 10};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    return s;
}

const Vec3 kBack{0.2f, 0.6f, 0.4f}, kFront{0.9f, 0.3f, 0.1f};
constexpr float kAlpha = 0.25f;

osg::ref_ptr<osg::Geode> backPlane() {
    return unlit(test::makeQuad(-5, -5, 5, 5, 0), osg::Vec4(kBack.x, kBack.y, kBack.z, 1), "back");
}

}  // namespace

// The camera at (-5, 0, 5) sees a black mirror in z = 0 at the origin; the
// reflected ray goes along (1, 0, 1) and meets an unlit, fogged wall in
// x = 3 at (3, 0, 3), after 3√2. Fog LINEAR 0..20 on that ray: f = (20 - 3√2) / 20.
// (The camera's eye depth of that point is 5√2 and the whole path 8√2: both
// would give other colours.)
TEST(FragmentFog, AMirrorsRayIsFoggedByTheLengthOfItsOwnSegment) {
    const Vec3 wall{0.8f, 0.4f, 0.2f}, fogColor{0.5f, 0.5f, 1.0f};
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> mirror = unlit(test::makeQuad(-4, -4, 4, 4, 0), osg::Vec4(0, 0, 0, 1), "mirror");
    mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
    root->addChild(mirror);
    osg::ref_ptr<osg::Geode> fogged =
        unlit(test::makeQuad4({3, -3, 0.5f}, {3, 3, 0.5f}, {3, 3, 6}, {3, -3, 6}, {-1, 0, 0}),
              osg::Vec4(wall.x, wall.y, wall.z, 1), "wall");
    osg::ref_ptr<osg::Fog> fog = new osg::Fog;
    fog->setMode(osg::Fog::LINEAR);
    fog->setStart(0);
    fog->setEnd(20);
    fog->setColor(osg::Vec4(fogColor.x, fogColor.y, fogColor.z, 1));
    fogged->getOrCreateStateSet()->setAttributeAndModes(fog.get(), osg::StateAttribute::ON);
    root->addChild(fogged);
    RenderSettings s = topView();
    s.camera.eye = Vec3d{-5, 0, 5};
    s.camera.up = Vec3{0, 0, 1};
    TraceScene ts(root.get(), s);
    ASSERT_TRUE(ts.scene().features.fog);
    const float f = (20.f - 3.f * std::sqrt(2.f)) / 20.f;
    expectColor(ts.pixel(16, 16), wall * f + fogColor * (1.f - f), "the wall seen in the mirror");
    EXPECT_EQ(ts.counts.reflection, 1u);
}

// osg::BlendFunc with separate alpha factors: the colour is blended with the
// RGB pair alone (the frame buffer has no alpha channel to take the other).
TEST(FragmentBlend, SeparateFunctionsBlendTheColourWithTheirRgbFactors) {
    struct Case {
        const char* name;
        GLenum srcRgb, dstRgb, srcAlpha, dstAlpha;
        Vec3 want;
    } cases[] = {
        {"SRC_ALPHA/ONE_MINUS_SRC_ALPHA, alpha ONE/ZERO", GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ZERO,
         kFront * kAlpha + kBack * (1 - kAlpha)},
        {"ONE/ONE, alpha ZERO/ZERO", GL_ONE, GL_ONE, GL_ZERO, GL_ZERO,
         Vec3(std::fmin(1.f, kFront.x + kBack.x), std::fmin(1.f, kFront.y + kBack.y),
              std::fmin(1.f, kFront.z + kBack.z))},
        {"ZERO/ONE, alpha ONE/ONE", GL_ZERO, GL_ONE, GL_ONE, GL_ONE, kBack},
    };
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(backPlane());
        osg::ref_ptr<osg::Geode> front =
            unlit(test::makeQuad(-2, -2, 2, 2, 1), osg::Vec4(kFront.x, kFront.y, kFront.z, kAlpha), "front");
        front->getOrCreateStateSet()->setAttributeAndModes(
            new osg::BlendFunc(c.srcRgb, c.dstRgb, c.srcAlpha, c.dstAlpha), osg::StateAttribute::ON);
        root->addChild(front);
        TraceScene ts(root.get(), topView());
        ASSERT_TRUE(ts.scene().features.blending) << c.name;
        expectColor(ts.pixel(16, 16), c.want, c.name);
    }
}

// Lit, with no light: the colour is the material's emission (its ambient is
// zero), and its alpha GL's lit alpha, the material's diffuse alpha.
TEST(FragmentBlend, ALitMaterialsDiffuseAlphaBlends) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(backPlane());
    osg::ref_ptr<osg::Geode> front = test::geodeOf(test::makeQuad(-2, -2, 2, 2, 1).get(), "front");
    osg::StateSet* ss = front->getOrCreateStateSet();
    ss->setAttributeAndModes(
        test::makeMaterial({0, 0, 0, 1}, {0.3f, 0.3f, 0.3f, kAlpha}, {0, 0, 0, 1}, 0, {kFront.x, kFront.y, kFront.z, 1})
            .get());
    ss->setAttributeAndModes(new osg::BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA), osg::StateAttribute::ON);
    root->addChild(front);
    TraceScene ts(root.get(), topView());
    ASSERT_TRUE(ts.scene().features.blending);
    expectColor(ts.pixel(16, 16), kFront * kAlpha + kBack * (1 - kAlpha), "lit, diffuse alpha 0.25");
}

// 70 additive layers over the background: the camera ray passes 64 of them
// (kMaxBlendLayers) and the 65th blends over the background; 5 are never reached.
TEST(FragmentBlend, TheBlendStackEndsAfterItsLayerLimit) {
    ASSERT_EQ(kMaxBlendLayers, 64);
    const Vec3 step{0.01f, 0.005f, 0.002f};
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int i = 0; i < 70; ++i) {
        osg::ref_ptr<osg::Geode> q =
            unlit(test::makeQuad(-2, -2, 2, 2, 0.1f * float(i)), osg::Vec4(step.x, step.y, step.z, 1), "add");
        q->getOrCreateStateSet()->setAttributeAndModes(new osg::BlendFunc(GL_ONE, GL_ONE), osg::StateAttribute::ON);
        root->addChild(q);
    }
    TraceScene ts(root.get(), topView(0));
    const Vec3 bg = ts.scene().background;
    expectColor(ts.pixel(16, 16), bg + step * 65.f, "65 layers over the background");
    EXPECT_EQ(ts.counts.transparent, 64u);
}

// The alpha test is a hit filter for a mirror's rays too: the camera at
// (-5, 0, 5) sees a black mirror at the origin, whose ray meets a wall in
// x = 3 at (3, 0, 3) and, behind it, a back wall in x = 5. The wall's alpha
// runs linearly from a0 at z = 0.5 to a1 at z = 6, so at z = 3 it is
// a0 + (a1 - a0) * 2.5 / 5.5: under GREATER 0.5 a ramp 0 -> 1 (0.45) is no
// hit there and the back wall shows, a ramp 1 -> 0 (0.55) is drawn.
TEST(FragmentAlphaTest, AMirrorsRayPassesThroughACutOut) {
    const Vec3 wall{0.8f, 0.4f, 0.2f}, back{0.1f, 0.7f, 0.3f};
    for (bool rising : {true, false}) {
        const float a0 = rising ? 0.f : 1.f, a1 = rising ? 1.f : 0.f;
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Geode> mirror = unlit(test::makeQuad(-4, -4, 4, 4, 0), osg::Vec4(0, 0, 0, 1), "mirror");
        mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
        root->addChild(mirror);
        osg::ref_ptr<osg::Geometry> g = test::makeQuad4({3, -3, 0.5f}, {3, 3, 0.5f}, {3, 3, 6}, {3, -3, 6}, {-1, 0, 0});
        osg::ref_ptr<osg::Vec4Array> colors = new osg::Vec4Array;
        for (float a : {a0, a0, a1, a1}) colors->push_back(osg::Vec4(wall.x, wall.y, wall.z, a));
        g->setColorArray(colors.get(), osg::Array::BIND_PER_VERTEX);
        osg::ref_ptr<osg::Geode> cut = test::geodeOf(g.get(), "cut-out");
        test::setUnlit(cut.get());
        cut->getOrCreateStateSet()->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f),
                                                         osg::StateAttribute::ON);
        root->addChild(cut);
        root->addChild(unlit(test::makeQuad4({5, -9, -4}, {5, 9, -4}, {5, 9, 12}, {5, -9, 12}, {-1, 0, 0}),
                             osg::Vec4(back.x, back.y, back.z, 1), "back wall"));
        RenderSettings s = topView();
        s.camera.eye = Vec3d{-5, 0, 5};
        s.camera.up = Vec3{0, 0, 1};
        TraceScene ts(root.get(), s);
        ASSERT_TRUE(ts.scene().features.alphaTest);
        expectColor(ts.pixel(16, 16), rising ? back : wall, rising ? "alpha 0.45 at the hit" : "alpha 0.55 at the hit");
        EXPECT_EQ(ts.counts.reflection, 1u);
    }
}
