// Hand-computed cases of the fixed-function fragment state beyond the
// camera ray (docs/rendering-model.md, "Transparency" to "Fog"): fog on a
// mirror's ray by the length of its own segment, BlendFuncSeparate's colour
// factors, a lit material's diffuse alpha, the blend stack's depth limit, and
// the alpha test on a mirror's and on a glass's rays.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/AlphaFunc>
#include <osg/BlendFunc>
#include <osg/Fog>
#include <osg/Group>
#include <osg/Material>
#include <string>

#include "core/render/fragment_state.h"
#include "tests/fragment_test_util.h"
#include "tests/test_util.h"

using namespace specula;
using test::TraceScene;

using namespace test::fragment;

namespace {

/// The camera at (-5, 0, 5) looking at the origin: pixel (16, 16) sees it along (1, 0, -1) / sqrt 2.
RenderSettings fromTheSide(int depth = 2) {
    RenderSettings s = topView(depth);
    s.camera.eye = Vec3d{-5, 0, 5};
    s.camera.up = Vec3{0, 0, 1};
    return s;
}

/// An unlit quad in the plane x = 3 facing -X (y in [-3, 3], z in [0.5, 6]),
/// where the ray reflected at the origin from fromTheSide() meets it at (3, 0, 3).
osg::ref_ptr<osg::Geometry> sideWall() {
    return test::makeQuad4({3, -3, 0.5f}, {3, 3, 0.5f}, {3, 3, 6}, {3, -3, 6}, {-1, 0, 0});
}

/// The side wall, unlit with colour `c` and an alpha running linearly from
/// a0 at z = 0.5 to a1 at z = 6, under the alpha test GREATER 0.5: at
/// (3, 0, 3) its alpha is a0 + (a1 - a0) * 2.5 / 5.5, so a ramp 0 -> 1 (0.45)
/// is no hit there and a ramp 1 -> 0 (0.55) is drawn.
osg::ref_ptr<osg::Geode> cutOutSideWall(C3 c, float a0, float a1) {
    osg::ref_ptr<osg::Geometry> g = sideWall();
    osg::ref_ptr<osg::Vec4Array> colors = new osg::Vec4Array;
    for (float a : {a0, a0, a1, a1}) colors->push_back(rgba(c, a));
    g->setColorArray(colors.get(), osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> cut = test::geodeOf(g.get(), "cut-out");
    test::setUnlit(cut.get());
    cut->getOrCreateStateSet()->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f),
                                                     osg::StateAttribute::ON);
    return cut;
}

/// An unlit wall in x = 5 behind the side wall, colour `c`.
osg::ref_ptr<osg::Geode> farWall(C3 c) {
    return unlit(test::makeQuad4({5, -9, -4}, {5, 9, -4}, {5, 9, 12}, {5, -9, 12}, {-1, 0, 0}), rgba(c), "back wall");
}

/// A black, unlit quad [-4,4]^2 at height z carrying the Photorealism string `key`.
osg::ref_ptr<osg::Geode> blackSheet(float z, const std::string& name, const std::string& key) {
    osg::ref_ptr<osg::Geode> g = unlit(test::makeQuad(-4, -4, 4, 4, z), osg::Vec4(0, 0, 0, 1), name);
    g->addDescription("Photorealism: Material." + key);
    return g;
}

/// Exact unpolarised Fresnel reflectance from index n1 into n2 at incidence
/// cosine cosI (docs/rendering-model.md, section 4), written out here.
double fresnel(double n1, double n2, double cosI) {
    const double sinT2 = (n1 / n2) * (n1 / n2) * (1 - cosI * cosI);
    const double cosT = std::sqrt(1 - sinT2);
    const double rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
    const double rp = (n2 * cosI - n1 * cosT) / (n2 * cosI + n1 * cosT);
    return 0.5 * (rs * rs + rp * rp);
}

}  // namespace

// The camera at (-5, 0, 5) sees a black mirror in z = 0 at the origin; the
// reflected ray goes along (1, 0, 1) and meets an unlit, fogged wall in
// x = 3 at (3, 0, 3), after 3√2. Fog LINEAR 0..20 on that ray: f = (20 - 3√2) / 20.
// (The camera's eye depth of that point is 5√2 and the whole path 8√2: both
// would give other colours.)
TEST(FragmentFog, AMirrorsRayIsFoggedByTheLengthOfItsOwnSegment) {
    const C3 wall{0.8, 0.4, 0.2}, fogColor{0.5, 0.5, 1.0};
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(blackSheet(0, "mirror", "reflectiveColor 1 1 1"));
    osg::ref_ptr<osg::Geode> fogged = unlit(sideWall(), rgba(wall), "wall");
    osg::ref_ptr<osg::Fog> fog = new osg::Fog;
    fog->setMode(osg::Fog::LINEAR);
    fog->setStart(0);
    fog->setEnd(20);
    fog->setColor(rgba(fogColor));
    fogged->getOrCreateStateSet()->setAttributeAndModes(fog.get(), osg::StateAttribute::ON);
    root->addChild(fogged);
    TraceScene ts(root.get(), fromTheSide());
    ASSERT_TRUE(ts.scene().features.fog);
    const double f = (20 - 3 * std::sqrt(2.0)) / 20;
    expectColor(ts.pixel(16, 16), wall * f + fogColor * (1 - f), "the wall seen in the mirror");
    EXPECT_EQ(ts.counts.reflection, 1u);
}

// osg::BlendFunc with separate alpha factors: the colour is blended with the
// RGB pair alone (the frame buffer has no alpha channel to take the other).
TEST(FragmentBlend, SeparateFunctionsBlendTheColourWithTheirRgbFactors) {
    struct Case {
        const char* name;
        GLenum srcRgb, dstRgb, srcAlpha, dstAlpha;
        C3 want;
    } cases[] = {
        {"SRC_ALPHA/ONE_MINUS_SRC_ALPHA, alpha ONE/ZERO", GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ZERO,
         kFront * kAlpha + kBack * (1 - kAlpha)},
        {"ONE/ONE, alpha ZERO/ZERO",
         GL_ONE,
         GL_ONE,
         GL_ZERO,
         GL_ZERO,
         {clamp1(kFront.r + kBack.r), clamp1(kFront.g + kBack.g), clamp1(kFront.b + kBack.b)}},
        {"ZERO/ONE, alpha ONE/ONE", GL_ZERO, GL_ONE, GL_ONE, GL_ONE, kBack},
    };
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(backPlane());
        osg::ref_ptr<osg::Geode> front = unlitQuad(-2, -2, 2, 2, 1, rgba(kFront, kAlpha), "front");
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
        test::makeMaterial({0, 0, 0, 1}, {0.3f, 0.3f, 0.3f, float(kAlpha)}, {0, 0, 0, 1}, 0, rgba(kFront)).get());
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
    const C3 step{0.01, 0.005, 0.002};
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int i = 0; i < 70; ++i) {
        osg::ref_ptr<osg::Geode> q = unlitQuad(-2, -2, 2, 2, 0.1f * float(i), rgba(step), "add");
        q->getOrCreateStateSet()->setAttributeAndModes(new osg::BlendFunc(GL_ONE, GL_ONE), osg::StateAttribute::ON);
        root->addChild(q);
    }
    TraceScene ts(root.get(), topView(0));
    expectColor(ts.pixel(16, 16), c3(ts.scene().background) + step * 65, "65 layers over the background");
    EXPECT_EQ(ts.counts.transparent, 64u);
}

// The alpha test is a hit filter for a mirror's rays too: the camera at
// (-5, 0, 5) sees a black mirror at the origin, whose ray meets the side
// wall at (3, 0, 3) and, behind it, a back wall in x = 5: where the wall's
// alpha fails the test (cutOutSideWall) the back wall shows.
TEST(FragmentAlphaTest, AMirrorsRayPassesThroughACutOut) {
    const C3 wall{0.8, 0.4, 0.2}, back{0.1, 0.7, 0.3};
    for (bool rising : {true, false}) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(blackSheet(0, "mirror", "reflectiveColor 1 1 1"));
        root->addChild(cutOutSideWall(wall, rising ? 0.f : 1.f, rising ? 1.f : 0.f));
        root->addChild(farWall(back));
        TraceScene ts(root.get(), fromTheSide());
        ASSERT_TRUE(ts.scene().features.alphaTest);
        expectColor(ts.pixel(16, 16), rising ? back : wall, rising ? "alpha 0.45 at the hit" : "alpha 0.55 at the hit");
        EXPECT_EQ(ts.counts.reflection, 1u);
    }
}

// The alpha test is a hit filter for a glass's rays as for a mirror's. The
// glass is a black, unlit sheet of index 2 with transmissiveColor
// T = (0.9, 0.8, 1), so the pixel is (1 - F) T * (what the refracted ray
// sees) + F * (what the reflected ray sees), F the exact Fresnel reflectance
// from air into index 2 (docs/rendering-model.md, section 4).
//  - The refracted ray: seen from above at normal incidence (pixel (16, 16)
//    of topView), F = ((2 - 1) / (2 + 1))^2 = 1/9 and the ray goes on straight
//    down to a quad at z = 1 textured with cutoutTexture over x in [x0, x0 + 4]
//    (the half x < x0 + 2 cut out) and the back plane below it; the reflected
//    ray goes straight up into the background.
//  - The reflected ray: from the side at 45 degrees, the reflected ray meets
//    the cut-out side wall as the mirror's ray does; the refracted ray meets
//    an unlit floor at z = -2.
TEST(FragmentAlphaTest, AGlassRayPassesThroughACutOut) {
    const C3 T{0.9, 0.8, 1.0}, wall{0.8, 0.4, 0.2}, back{0.1, 0.7, 0.3}, floorColor{0.3, 0.5, 0.9};
    auto glass = [](float z) {
        osg::ref_ptr<osg::Geode> g = blackSheet(z, "glass", "refractiveIndex 2");
        g->addDescription("Photorealism: Material.transmissiveColor 0.9 0.8 1");
        return g;
    };
    {
        const double F = fresnel(1, 2, 1);
        ASSERT_NEAR(F, 1.0 / 9.0, 1e-12);
        for (bool cutOut : {true, false}) {
            const float x0 = cutOut ? -1.f : -3.f;  // the origin at s = 0.25 (alpha 0) or 0.75 (alpha 1)
            osg::ref_ptr<osg::Group> root = new osg::Group;
            root->addChild(backPlane());
            osg::ref_ptr<osg::Geode> cut = unlitQuad(x0, -2, x0 + 4, 2, 1, rgba(wall), "cut-out");
            osg::StateSet* ss = cut->getOrCreateStateSet();
            ss->setTextureAttributeAndModes(0, cutoutTexture(), osg::StateAttribute::ON);
            ss->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f), osg::StateAttribute::ON);
            root->addChild(cut);
            root->addChild(glass(3));
            TraceScene ts(root.get(), topView());
            ASSERT_TRUE(ts.scene().features.alphaTest);
            const C3 behind = cutOut ? kBack : wall;
            expectColor(ts.pixel(16, 16), T * behind * (1 - F) + c3(ts.scene().background) * F,
                        cutOut ? "refracted ray through the cut-out half" : "refracted ray on the kept half");
            EXPECT_EQ(ts.counts.refraction, 1u);
            EXPECT_EQ(ts.counts.reflection, 1u);
        }
    }
    const double F = fresnel(1, 2, std::sqrt(0.5));
    for (bool rising : {true, false}) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(glass(0));
        root->addChild(cutOutSideWall(wall, rising ? 0.f : 1.f, rising ? 1.f : 0.f));
        root->addChild(farWall(back));
        root->addChild(unlitQuad(-20, -20, 20, 20, -2, rgba(floorColor), "floor"));
        TraceScene ts(root.get(), fromTheSide());
        ASSERT_TRUE(ts.scene().features.alphaTest);
        expectColor(
            ts.pixel(16, 16), T * floorColor * (1 - F) + (rising ? back : wall) * F,
            rising ? "glass-reflected ray, alpha 0.45 at the hit" : "glass-reflected ray, alpha 0.55 at the hit");
        EXPECT_EQ(ts.counts.refraction, 1u);
        EXPECT_EQ(ts.counts.reflection, 1u);
    }
}
