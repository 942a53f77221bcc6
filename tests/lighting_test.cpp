// Analytic pixels: GL 2.1 local lighting (docs/rendering-model.md,
// section 3). Every expected value is computed in the test, in double
// precision, from the formula (test::referenceColor), never by calling the
// engine's shading code.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/Texture2D>
#include <sstream>

#include "tests/test_util.h"

using namespace specula;
using test::mul;
using test::referenceColor;
using test::RefLight;
using test::RefSide;
using test::TraceScene;
using test::unit;

namespace {

constexpr double kTol = 1.0 / 255.0;
constexpr double kPi = 3.14159265358979323846;

std::string str(osg::Vec3d v) {
    std::ostringstream o;
    o << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
    return o.str();
}

void expectColor(Vec3 got, osg::Vec3d want, const std::string& what, double tol = kTol) {
    EXPECT_NEAR(got.x, want.x(), tol) << what << ": red; want " << str(want);
    EXPECT_NEAR(got.y, want.y(), tol) << what << ": green; want " << str(want);
    EXPECT_NEAR(got.z, want.z(), tol) << what << ": blue; want " << str(want);
}

double maxDiff(osg::Vec3d a, osg::Vec3d b) {
    return std::max({std::fabs(a.x() - b.x()), std::fabs(a.y() - b.y()), std::fabs(a.z() - b.z())});
}

osg::Vec4 f4(osg::Vec3d v, double w = 1) {
    return osg::Vec4(float(v.x()), float(v.y()), float(v.z()), float(w));
}

RenderSettings settingsFor(Vec3 eye, Vec3 center = {0, 0, 0}, Vec3 up = {0, 0, 1}) {
    RenderSettings s;
    s.width = 33;  // odd, so the centre pixel's ray is the camera axis
    s.height = 33;
    s.threads = 1;
    s.headlight = false;
    s.camera.eye = eye;
    s.camera.center = center;
    s.camera.up = up;
    return s;
}

/// A 20x20 plane at z = 0 (normal +Z) under `root`, with `material` and `lightModel` on its geode.
osg::ref_ptr<osg::Group> planeScene(osg::Material* material, osg::LightModel* lightModel,
                                    osg::Geode** geodeOut = nullptr) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(test::makeQuad(-10, -10, 10, 10, 0), "plane");
    if (material) geode->getOrCreateStateSet()->setAttribute(material);
    if (lightModel) geode->getOrCreateStateSet()->setAttribute(lightModel);
    root->addChild(geode);
    if (geodeOut) *geodeOut = geode.get();
    return root;
}

/// Adds light 1 described by `l` to `root`, enabled on the root's state set.
osg::Light* addLight(osg::Group* root, const RefLight& l, int num = 1) {
    osg::ref_ptr<osg::LightSource> ls = test::makeLight(num, osg::Vec4(l.position), f4(l.diffuse), f4(l.specular),
                                                        f4(l.ambient), root->getOrCreateStateSet());
    osg::Light* gl = ls->getLight();
    gl->setConstantAttenuation(float(l.kc));
    gl->setLinearAttenuation(float(l.kl));
    gl->setQuadraticAttenuation(float(l.kq));
    gl->setDirection(osg::Vec3(l.spotDir));
    gl->setSpotCutoff(float(l.cutoffDeg));
    gl->setSpotExponent(float(l.exponent));
    root->addChild(ls);
    return gl;
}

osg::ref_ptr<osg::Material> materialOf(const RefSide& m) {
    return test::makeMaterial(f4(m.ambient), f4(m.diffuse), f4(m.specular), float(m.shininess), f4(m.emission));
}

const osg::Vec3d kUp(0, 0, 1);
const osg::Vec3d kZero(0, 0, 0);

}  // namespace

TEST(Lighting, PointLightDiffuseAtKnownDistanceAndAngle) {
    RefSide m;
    m.diffuse = {0.8, 0.6, 0.4};
    RefLight l;
    l.position = {2, 1, 3, 1};
    l.diffuse = {1, 0.9, 0.8};
    l.specular = {0, 0, 0};
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    osg::Vec3d eye(0, -4, 6);
    TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
    osg::Vec3d want[3];
    const osg::Vec3d points[3] = {{0, 0, 0}, {-3, 2.5, 0}, {2, 1, 0}};
    for (int i = 0; i < 3; ++i) {
        want[i] = referenceColor(points[i], kUp, eye, m, kZero, {l});
        Vec3 got = ts.towards(Vec3(float(points[i].x()), float(points[i].y()), 0.f));
        expectColor(got, want[i], "point " + str(points[i]));
    }
    // The angle matters: the three points differ far beyond the tolerance.
    EXPECT_GT(maxDiff(want[0], want[1]), 0.1);
    EXPECT_GT(maxDiff(want[0], want[2]), 0.1);
    // Directly below the light N.L = 1: the diffuse product itself.
    expectColor(ts.towards(Vec3(2, 1, 0)), {0.8, 0.54, 0.32}, "below the light");
}

TEST(Lighting, CentrePixelOfTracePixelIsTheCameraAxis) {
    RefSide m;
    m.diffuse = {0.5, 0.7, 0.9};
    RefLight l;
    l.position = {1, -1, 2, 1};
    l.specular = {0, 0, 0};
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -3, 3)));
    expectColor(ts.pixel(16, 16), referenceColor(kZero, kUp, {0, -3, 3}, m, kZero, {l}), "pixel (16,16)");
}

TEST(Lighting, PointLightSpecularPhongAndBlinn) {
    RefSide m;
    m.specular = {0.9, 0.7, 0.5};
    m.shininess = 20;
    RefLight l;
    l.position = {1, 0, 2, 1};
    l.diffuse = {0, 0, 0};
    osg::Vec3d eye(-1.5, 0.5, 2);
    const osg::Vec3d points[3] = {{0, 0, 0}, {0.2, 0.15, 0}, {-0.2, -0.3, 0}};
    for (SpecularModel model : {SpecularModel::Phong, SpecularModel::Blinn}) {
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
        addLight(root, l);
        RenderSettings s = settingsFor(Vec3(-1.5f, 0.5f, 2));
        s.specular = model;
        TraceScene ts(root, s);
        for (const auto& p : points) {
            osg::Vec3d want = referenceColor(p, kUp, eye, m, kZero, {l}, model == SpecularModel::Blinn);
            EXPECT_GT(want.x(), 0.05) << "the specular highlight must be visible at " << str(p);
            expectColor(ts.towards(Vec3(float(p.x()), float(p.y()), 0.f)), want,
                        std::string(toString(model)) + " at " + str(p));
        }
    }
    // The two models must disagree at these points, or the test could not tell them apart.
    for (const auto& p : points)
        EXPECT_GT(maxDiff(referenceColor(p, kUp, eye, m, kZero, {l}, false),
                          referenceColor(p, kUp, eye, m, kZero, {l}, true)),
                  5 * kTol)
            << str(p);
}

TEST(Lighting, SpecularNeedsTheLightInFront) {
    // Light below the plane, viewer above: N.L < 0, so neither diffuse nor
    // specular (GL), even though R.V would be positive with R = 2(N.L)N - L.
    RefSide m;
    m.ambient = {0.2, 0.2, 0.2};
    m.diffuse = {1, 1, 1};
    m.specular = {1, 1, 1};
    m.shininess = 1;
    RefLight l;
    l.position = {0, 9, -1, 1};
    l.ambient = {0.5, 0.5, 0.5};
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -3, 1)));
    // Without the gate the Phong term would be large here: R.V > 0.7.
    osg::Vec3d toL = unit({0, 9, -1}), v = unit({0, -3, 1});
    osg::Vec3d r = kUp * (2 * (kUp * toL)) - toL;
    EXPECT_GT(r * v, 0.7);
    expectColor(ts.towards(Vec3(0, 0, 0)), {0.1, 0.1, 0.1}, "light ambient only");
}

TEST(Lighting, DistanceAttenuationEachCoefficient) {
    RefSide m;
    m.ambient = {0.5, 0.5, 0.5};
    m.diffuse = {0.9, 0.8, 0.7};
    struct Case {
        double kc, kl, kq;
    } cases[] = {{2, 0, 0}, {0, 0.5, 0}, {0, 0, 0.25}, {0.5, 0.3, 0.1}, {1, 0, 0}};
    const osg::Vec3d p(1, 0, 0);  // d = sqrt(5) from the light at (0, 0, 2)
    osg::Vec3d eye(0, -3, 3);
    osg::Vec3d unattenuated;
    for (const Case& c : cases) {
        RefLight l;
        l.position = {0, 0, 2, 1};
        l.ambient = {0.2, 0.2, 0.2};
        l.specular = {0, 0, 0};
        l.kc = c.kc;
        l.kl = c.kl;
        l.kq = c.kq;
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
        addLight(root, l);
        TraceScene ts(root, settingsFor(Vec3(0, -3, 3)));
        osg::Vec3d want = referenceColor(p, kUp, eye, m, kZero, {l});
        std::ostringstream what;
        what << "kc " << c.kc << " kl " << c.kl << " kq " << c.kq;
        expectColor(ts.towards(Vec3(1, 0, 0)), want, what.str());
        if (c.kc == 1 && c.kl == 0 && c.kq == 0) unattenuated = want;
        EXPECT_LT(want.x(), 1.0) << "no clamping, so the attenuation shows: " << what.str();
    }
    // Each attenuated case differs from the unattenuated one well beyond the tolerance.
    for (const Case& c : cases) {
        if (c.kc == 1 && c.kl == 0 && c.kq == 0) continue;
        RefLight l;
        l.position = {0, 0, 2, 1};
        l.ambient = {0.2, 0.2, 0.2};
        l.specular = {0, 0, 0};
        l.kc = c.kc;
        l.kl = c.kl;
        l.kq = c.kq;
        EXPECT_GT(maxDiff(referenceColor(p, kUp, eye, m, kZero, {l}), unattenuated), 0.05);
    }
}

TEST(Lighting, DirectionalLightIsNotAttenuatedAndSameEverywhere) {
    RefSide m;
    m.diffuse = {0.6, 0.6, 0.6};
    RefLight l;
    l.position = {1, 2, 2, 0};  // towards the light, w = 0
    l.specular = {0, 0, 0};
    l.kc = 0;
    l.kq = 5;  // GL ignores attenuation for directional lights
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
    double nl = 2.0 / 3.0;
    for (Vec3 p : {Vec3(0, 0, 0), Vec3(-4, 3, 0), Vec3(5, -1, 0)})
        expectColor(ts.towards(p), {0.6 * nl, 0.6 * nl, 0.6 * nl}, "directional");
}

TEST(Lighting, SpotConeEdgeAndExponent) {
    RefSide m;
    m.ambient = {1, 1, 1};
    m.diffuse = {0.8, 0.8, 0.8};
    const double h = 4;
    auto atAngle = [&](double deg) { return h * std::tan(deg * kPi / 180); };
    osg::Vec3d eye(0, -6, 6);
    for (double exponent : {0.0, 10.0}) {
        RefLight l;
        l.position = {0, 0, h, 1};
        l.ambient = {0.1, 0.1, 0.1};  // spot-weighted too
        l.specular = {0, 0, 0};
        l.spotDir = {0, 0, -1};
        l.cutoffDeg = 30;
        l.exponent = exponent;
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0.05, 0.05, 0.05, 1}));
        addLight(root, l);
        TraceScene ts(root, settingsFor(Vec3(0, -6, 6)));
        const osg::Vec3d ga(0.05, 0.05, 0.05);
        for (double deg : {0.0, 10.0, 20.0, 28.0, 29.5, 30.5, 32.0, 45.0}) {
            osg::Vec3d p(atAngle(deg), 0, 0);
            osg::Vec3d want = referenceColor(p, kUp, eye, m, ga, {l});
            std::ostringstream what;
            what << "exponent " << exponent << ", " << deg << " degrees off the axis";
            expectColor(ts.towards(Vec3(float(p.x()), 0, 0)), want, what.str());
            if (deg > 30) expectColor(ts.towards(Vec3(float(p.x()), 0, 0)), ga, what.str() + " (outside: global only)");
        }
        // Just inside the edge the light is on; just outside it is off.
        double inside = referenceColor({atAngle(29.5), 0, 0}, kUp, eye, m, ga, {l}).x();
        EXPECT_GT(inside - 0.05, exponent == 0 ? 0.5 : 0.1);
        if (exponent > 0) {
            // cos(20 deg)^10 = 0.5377: the falloff is visible.
            double on = referenceColor({0, 0, 0}, kUp, eye, m, ga, {l}).x();
            double at20 = referenceColor({atAngle(20), 0, 0}, kUp, eye, m, ga, {l}).x();
            EXPECT_GT(on - at20, 0.2);
        }
    }
}

TEST(Lighting, SpotDirectionFollowsTheLight) {
    // A spot aimed sideways lights the side it points to only.
    RefSide m;
    m.diffuse = {1, 1, 1};
    RefLight l;
    l.position = {0, 0, 2, 1};
    l.specular = {0, 0, 0};
    l.spotDir = {1, 0, -1};
    l.cutoffDeg = 20;
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -6, 6)));
    osg::Vec3d eye(0, -6, 6);
    expectColor(ts.towards(Vec3(2, 0, 0)), referenceColor({2, 0, 0}, kUp, eye, m, kZero, {l}), "in the cone");
    EXPECT_GT(ts.towards(Vec3(2, 0, 0)).x, 0.3f);
    expectColor(ts.towards(Vec3(-2, 0, 0)), kZero, "behind the spot");
}

TEST(Lighting, GlobalAmbientAndEmission) {
    RefSide m;
    m.ambient = {0.5, 1, 0.8};
    m.diffuse = {1, 1, 1};
    m.emission = {0.1, 0.2, 0.3};
    {
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0.3, 0.2, 0.1, 1}));
        TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
        ASSERT_TRUE(ts.scene().lights.empty());
        expectColor(ts.pixel(16, 16), {0.1 + 0.15, 0.2 + 0.2, 0.3 + 0.08}, "emission + global ambient");
        expectColor(ts.pixel(3, 29), {0.25, 0.4, 0.38}, "the same everywhere");
    }
    {
        // No LightModel: the viewer's default global ambient 0.1.
        RefSide noEmission = m;
        noEmission.emission = {0, 0, 0};
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(noEmission), nullptr);
        TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
        expectColor(ts.pixel(16, 16), {0.05, 0.1, 0.08}, "default global ambient");
    }
}

TEST(Lighting, ResultClampedPerChannelNotNormalised) {
    RefSide m;
    m.diffuse = {1, 0.5, 0.1};
    RefLight l;
    l.position = {0, 0, 1, 0};
    l.diffuse = {3, 3, 3};
    l.specular = {0, 0, 0};
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
    expectColor(ts.towards(Vec3(0, 0, 0)), {1, 1, 0.3}, "clamped");
}

// ---- the headlight ----------------------------------------------------------

TEST(Lighting, HeadlightWithTheDefaultMaterial) {
    // osg::View's HEADLIGHT: light 0 at (0,0,1,0) in eye space = towards the
    // eye along the view axis; diffuse 0.8, no ambient; the default material
    // takes the white current colour as ambient and diffuse; global ambient 0.1.
    osg::ref_ptr<osg::Group> root = planeScene(nullptr, nullptr);
    RenderSettings s = settingsFor(Vec3(0, -5, 5));
    s.headlight = true;
    TraceScene ts(root, s);
    ASSERT_EQ(ts.scene().lights.size(), 1u);
    EXPECT_TRUE(ts.scene().lights[0].headlight);
    double v = 0.1 + 0.8 * std::cos(kPi / 4);
    // Directional: the same at the centre and at pixels far off the axis.
    expectColor(ts.pixel(16, 16), {v, v, v}, "centre");
    expectColor(ts.pixel(2, 30), {v, v, v}, "corner");
    expectColor(ts.pixel(31, 5), {v, v, v}, "other corner");

    s.headlight = false;
    TraceScene dark(root, s);
    EXPECT_TRUE(dark.scene().lights.empty());
    expectColor(dark.pixel(16, 16), {0.1, 0.1, 0.1}, "no headlight: global ambient only");
}

TEST(Lighting, HeadlightSpecularIsOne) {
    RefSide m;
    m.ambient = {0.3, 0.3, 0.3};
    m.diffuse = {0.5, 0.4, 0.2};
    m.specular = {0.5, 0.5, 0.5};
    m.shininess = 10;
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), nullptr);
    osg::Vec3d eye(0, -3, 4);
    RenderSettings s = settingsFor(Vec3(0, -3, 4));
    s.headlight = true;
    TraceScene ts(root, s);
    RefLight head;
    head.position = osg::Vec4d(unit(eye), 0);
    head.ambient = {0, 0, 0};
    head.diffuse = {0.8, 0.8, 0.8};
    head.specular = {1, 1, 1};
    const osg::Vec3d ga(0.1, 0.1, 0.1);
    // (0, -6, 0) is where the headlight's mirror reflection meets the eye (R = V).
    for (osg::Vec3d p : {osg::Vec3d(0, 0, 0), osg::Vec3d(0.3, 0.2, 0), osg::Vec3d(-1, -0.5, 0), osg::Vec3d(0, -6, 0),
                         osg::Vec3d(0.2, -5.5, 0)}) {
        osg::Vec3d want = referenceColor(p, kUp, eye, m, ga, {head});
        expectColor(ts.towards(Vec3(float(p.x()), float(p.y()), 0)), want, "headlight at " + str(p));
    }
    // The highlight is visible: at R = V the specular adds the full 0.5.
    EXPECT_NEAR(
        referenceColor({0, -6, 0}, kUp, eye, m, ga, {head}).x() - referenceColor(kZero, kUp, eye, m, ga, {head}).x(),
        0.5, 0.01);
}

TEST(Lighting, SceneLightZeroReplacesTheHeadlight) {
    RefSide m;
    m.diffuse = {0.7, 0.7, 0.7};
    RefLight l;
    l.position = {3, 0, 3, 1};
    l.specular = {0, 0, 0};
    osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
    addLight(root, l, 0);
    RenderSettings s = settingsFor(Vec3(0, -5, 5));
    s.headlight = true;
    TraceScene ts(root, s);
    ASSERT_EQ(ts.scene().lights.size(), 1u);
    EXPECT_FALSE(ts.scene().lights[0].headlight);
    expectColor(ts.towards(Vec3(0, 0, 0)), referenceColor(kZero, kUp, {0, -5, 5}, m, kZero, {l}), "scene light 0");
}

// ---- colour bindings and ColorMode ------------------------------------------

namespace {
/// Straight-down view under the headlight: N.L = 1, the default material, so
/// a geometry colour c shows as (0.1 + 0.8) c.
RenderSettings topView() {
    RenderSettings s = settingsFor(Vec3(0, 0, 5), Vec3(0, 0, 0), Vec3(0, 1, 0));
    s.headlight = true;
    return s;
}
osg::Vec3d lit(osg::Vec3d c) {
    return c * 0.9;
}
}  // namespace

TEST(Lighting, ColorBindingOverall) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-2, -2, 2, 2, 0);
    test::setOverallColor(g, {0.2f, 0.5f, 0.9f, 1});
    TraceScene ts(test::geodeOf(g), topView());
    expectColor(ts.towards(Vec3(0, 0, 0)), lit({0.2, 0.5, 0.9}), "overall");
    expectColor(ts.towards(Vec3(1.5f, -1, 0)), lit({0.2, 0.5, 0.9}), "overall, elsewhere");
}

TEST(Lighting, ColorBindingPerPrimitiveSet) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    // Set 0: left triangle, set 1: right quad.
    for (osg::Vec3 p : {osg::Vec3(-2, -1, 0), osg::Vec3(-0.5f, -1, 0), osg::Vec3(-1, 1, 0)}) v->push_back(p);
    for (osg::Vec3 p : {osg::Vec3(0, -1, 0), osg::Vec3(2, -1, 0), osg::Vec3(2, 1, 0), osg::Vec3(0, 1, 0)})
        v->push_back(p);
    g->setVertexArray(v);
    auto* n = new osg::Vec3Array;
    n->push_back({0, 0, 1});
    g->setNormalArray(n, osg::Array::BIND_OVERALL);
    auto* c = new osg::Vec4Array;
    c->push_back({0.9f, 0.1f, 0.2f, 1});
    c->push_back({0.1f, 0.3f, 0.8f, 1});
    g->setColorArray(c, osg::Array::BIND_PER_PRIMITIVE_SET);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 3, 4));
    TraceScene ts(test::geodeOf(g), topView());
    expectColor(ts.towards(Vec3(-1, -0.5f, 0)), lit({0.9, 0.1, 0.2}), "set 0");
    expectColor(ts.towards(Vec3(1, 0, 0)), lit({0.1, 0.3, 0.8}), "set 1");
    expectColor(ts.towards(Vec3(1.8f, 0.8f, 0)), lit({0.1, 0.3, 0.8}), "set 1, other triangle");
}

TEST(Lighting, ColorBindingPerVertexIsBarycentric) {
    const osg::Vec3 p0(-1, -1, 0), p1(1, -1, 0), p2(0, 1, 0);
    for (bool indexed : {false, true}) {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        auto* v = new osg::Vec3Array;
        auto* c = new osg::Vec4Array;
        if (indexed) {
            // Vertices in another order, referenced through indices.
            v->push_back(p2);
            v->push_back(p0);
            v->push_back(p1);
            c->push_back({0, 0, 1, 1});
            c->push_back({1, 0, 0, 1});
            c->push_back({0, 1, 0, 1});
            auto* e = new osg::DrawElementsUShort(GL_TRIANGLES);
            e->push_back(1);
            e->push_back(2);
            e->push_back(0);
            g->addPrimitiveSet(e);
        } else {
            v->push_back(p0);
            v->push_back(p1);
            v->push_back(p2);
            c->push_back({1, 0, 0, 1});
            c->push_back({0, 1, 0, 1});
            c->push_back({0, 0, 1, 1});
            g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
        }
        g->setVertexArray(v);
        g->setColorArray(c, osg::Array::BIND_PER_VERTEX);
        auto* n = new osg::Vec3Array;
        n->push_back({0, 0, 1});
        g->setNormalArray(n, osg::Array::BIND_OVERALL);
        TraceScene ts(test::geodeOf(g), topView());
        // Red at p0, green at p1, blue at p2: the colour is the barycentric weights.
        const double weights[][3] = {{0.2, 0.3, 0.5}, {0.6, 0.1, 0.3}, {1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.05, 0.9, 0.05}};
        for (const auto& w : weights) {
            osg::Vec3 p = p0 * float(w[0]) + p1 * float(w[1]) + p2 * float(w[2]);
            std::ostringstream what;
            what << (indexed ? "indexed" : "arrays") << ", weights " << w[0] << " " << w[1] << " " << w[2];
            expectColor(ts.towards(Vec3(p.x(), p.y(), 0)), lit({w[0], w[1], w[2]}), what.str());
        }
    }
}

TEST(Lighting, NoColorArrayIsWhite) {
    // With a white colour the global Material tracks it: (0.1 + 0.8) * 1.
    TraceScene ts(test::geodeOf(test::makeQuad(-2, -2, 2, 2, 0)), topView());
    expectColor(ts.towards(Vec3(0, 0, 0)), lit({1, 1, 1}), "white colour");
    // Without any colour, GL lights it with its initial material (ambient
    // 0.2, diffuse 0.8, no tracking), as measured in the GL view:
    // 0.1 * 0.2 + 0.8 * 0.8 = 0.66.
    osg::ref_ptr<osg::Geometry> bare = test::makeQuad(-2, -2, 2, 2, 0);
    bare->setColorArray(nullptr);
    TraceScene none(test::geodeOf(bare.get()), topView());
    expectColor(none.towards(Vec3(0, 0, 0)), {0.66, 0.66, 0.66}, "no colour: GL's initial material");
}

class ColorModeTest : public ::testing::TestWithParam<osg::Material::ColorMode> {};

TEST_P(ColorModeTest, GeometryColourReplacesTheNamedComponent) {
    const osg::Material::ColorMode mode = GetParam();
    RefSide base;
    base.ambient = {0.2, 0.1, 0.3};
    base.diffuse = {0.3, 0.2, 0.1};
    base.specular = {0.2, 0.3, 0.1};
    base.emission = {0.05, 0.1, 0.05};
    base.shininess = 8;
    const osg::Vec3d color(0.6, 0.4, 0.5);
    RefLight l;
    l.position = {1, 0, 2, 1};
    l.ambient = {0.3, 0.3, 0.3};
    l.diffuse = {0.6, 0.6, 0.6};
    l.specular = {0.5, 0.5, 0.5};
    const osg::Vec3d ga(0.2, 0.2, 0.2);
    const osg::Vec3d eye(-1, 0.3, 2.5);

    auto expected = [&](osg::Material::ColorMode cm) {
        RefSide s = base;
        switch (cm) {
            case osg::Material::AMBIENT:
                s.ambient = color;
                break;
            case osg::Material::DIFFUSE:
                s.diffuse = color;
                break;
            case osg::Material::SPECULAR:
                s.specular = color;
                break;
            case osg::Material::EMISSION:
                s.emission = color;
                break;
            case osg::Material::AMBIENT_AND_DIFFUSE:
                s.ambient = color;
                s.diffuse = color;
                break;
            default:
                break;
        }
        return referenceColor({0.1, 0, 0}, kUp, eye, s, ga, {l});
    };

    osg::ref_ptr<osg::Material> mat = materialOf(base);
    mat->setColorMode(mode);
    osg::ref_ptr<osg::Geode> geode;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-10, -10, 10, 10, 0);
    test::setOverallColor(g, f4(color));
    geode = test::geodeOf(g);
    geode->getOrCreateStateSet()->setAttribute(mat);
    geode->getOrCreateStateSet()->setAttribute(test::makeLightModel(f4(ga)));
    root->addChild(geode);
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(-1, 0.3f, 2.5f)));
    osg::Vec3d want = expected(mode);
    for (int i = 0; i < 3; ++i) EXPECT_LT(want[i], 1.0) << "no clamping in this set-up";
    expectColor(ts.towards(Vec3(0.1f, 0, 0)), want, "colour mode " + std::to_string(int(mode)));
    if (mode != osg::Material::OFF) {
        EXPECT_GT(maxDiff(want, expected(osg::Material::OFF)), 5 * kTol) << "the mode must make a visible change";
    }
}

INSTANTIATE_TEST_SUITE_P(Lighting, ColorModeTest,
                         ::testing::Values(osg::Material::AMBIENT, osg::Material::DIFFUSE, osg::Material::SPECULAR,
                                           osg::Material::EMISSION, osg::Material::AMBIENT_AND_DIFFUSE,
                                           osg::Material::OFF));

// ---- GL_LIGHTING off, two-sided lighting --------------------------------------

TEST(Lighting, LightingOffGivesTheUnlitColour) {
    RefSide m;
    m.ambient = {1, 1, 1};
    m.diffuse = {1, 1, 1};
    m.emission = {0.5, 0.5, 0.5};
    RefLight l;
    l.position = {0, 0, 2, 1};
    {
        osg::Geode* gp = nullptr;
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), nullptr, &gp);
        test::setOverallColor(gp->getDrawable(0)->asGeometry(), {0.3f, 0.6f, 0.9f, 1});
        test::setUnlit(gp);
        addLight(root, l);
        RenderSettings s = settingsFor(Vec3(0, -4, 6));
        s.headlight = true;
        TraceScene ts(root, s);
        expectColor(ts.towards(Vec3(0, 0, 0)), {0.3, 0.6, 0.9}, "unlit colour, material and lights ignored");
        expectColor(ts.towards(Vec3(-3, 2, 0)), {0.3, 0.6, 0.9}, "unlit elsewhere");
    }
    {
        osg::Geode* gp = nullptr;
        osg::ref_ptr<osg::Group> root = planeScene(nullptr, nullptr, &gp);
        test::setUnlit(gp);
        TraceScene ts(root, settingsFor(Vec3(0, -4, 6)));
        expectColor(ts.towards(Vec3(0, 0, 0)), {1, 1, 1}, "unlit without a colour array: white");
    }
}

TEST(Lighting, TwoSidedLightingUsesTheBackMaterial) {
    osg::ref_ptr<osg::Material> mat = new osg::Material;
    mat->setColorMode(osg::Material::OFF);
    mat->setAmbient(osg::Material::FRONT, {0.1f, 0.3f, 0.1f, 1});
    mat->setDiffuse(osg::Material::FRONT, {0.8f, 0.2f, 0.2f, 1});
    mat->setAmbient(osg::Material::BACK, {0.3f, 0.1f, 0.1f, 1});
    mat->setDiffuse(osg::Material::BACK, {0.2f, 0.3f, 0.8f, 1});
    mat->setSpecular(osg::Material::FRONT_AND_BACK, {0, 0, 0, 1});
    RefSide front, back;
    front.ambient = {0.1, 0.3, 0.1};
    front.diffuse = {0.8, 0.2, 0.2};
    back.ambient = {0.3, 0.1, 0.1};
    back.diffuse = {0.2, 0.3, 0.8};
    RefLight below;
    below.position = {0.5, 0, -3, 1};
    below.specular = {0, 0, 0};
    const osg::Vec3d ga(0.5, 0.5, 0.5);
    const osg::Vec3d eyeBelow(0, -2, -4), eyeAbove(0, -2, 4);
    for (bool twoSided : {true, false}) {
        osg::ref_ptr<osg::Group> root = planeScene(mat, test::makeLightModel(f4(ga), twoSided));
        addLight(root, below);
        RefLight above = below;  // placed and dimmed unlike `below`, so no symmetry hides a wrong normal
        above.position = {-2, 1, 2, 1};
        above.diffuse = {0.4, 0.4, 0.4};
        addLight(root, above, 2);
        TraceScene fromBelow(root, settingsFor(Vec3(0, -2, -4)));
        TraceScene fromAbove(root, settingsFor(Vec3(0, -2, 4)));
        const osg::Vec3d p(0.2, 0.1, 0);
        osg::Vec3d wantBack = twoSided ? referenceColor(p, -kUp, eyeBelow, back, ga, {below, above})
                                       : referenceColor(p, kUp, eyeBelow, front, ga, {below, above});
        osg::Vec3d wantFront = referenceColor(p, kUp, eyeAbove, front, ga, {below, above});
        std::string what = twoSided ? "two-sided" : "one-sided";
        expectColor(fromBelow.towards(Vec3(0.2f, 0.1f, 0)), wantBack, what + ", back face");
        expectColor(fromAbove.towards(Vec3(0.2f, 0.1f, 0)), wantFront, what + ", front face");
        // Two-sided: the back looks different; one-sided: GL lights both sides alike.
        if (twoSided) {
            EXPECT_GT(maxDiff(wantBack, wantFront), 0.1);
        } else {
            EXPECT_LT(maxDiff(wantBack, wantFront), 1e-9);
        }
    }
}

// ---- GL_LIGHTi enables and state inheritance -----------------------------------

TEST(Lighting, LightEnabledOnOneSubtreeLightsOnlyThatSubtree) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> left = test::geodeOf(test::makeQuad(-4, -2, -0.1f, 2, 0), "left");
    osg::ref_ptr<osg::Geode> right = test::geodeOf(test::makeQuad(0.1f, -2, 4, 2, 0), "right");
    root->addChild(left);
    root->addChild(right);
    root->getOrCreateStateSet()->setAttribute(test::makeLightModel({0.2f, 0.2f, 0.2f, 1}));
    // The LightSource sits at the root but enables GL_LIGHT1 on the left geode only.
    root->addChild(test::makeLight(1, {0, 0, 3, 1}, {0.6f, 0.6f, 0.6f, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                   left->getOrCreateStateSet()));
    TraceScene ts(root, settingsFor(Vec3(0, -6, 6)));
    RefSide white;
    white.ambient = {1, 1, 1};
    white.diffuse = {1, 1, 1};
    RefLight l;
    l.position = {0, 0, 3, 1};
    l.diffuse = {0.6, 0.6, 0.6};
    l.specular = {0, 0, 0};
    const osg::Vec3d ga(0.2, 0.2, 0.2);
    expectColor(ts.towards(Vec3(-1, 0, 0)), referenceColor({-1, 0, 0}, kUp, {0, -6, 6}, white, ga, {l}), "left, lit");
    expectColor(ts.towards(Vec3(1, 0, 0)), ga, "right, not lit");
}

TEST(Lighting, LightTurnedOffOnOneSubtree) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> left = test::geodeOf(test::makeQuad(-4, -2, -0.1f, 2, 0), "left");
    osg::ref_ptr<osg::Geode> right = test::geodeOf(test::makeQuad(0.1f, -2, 4, 2, 0), "right");
    root->addChild(left);
    root->addChild(right);
    root->getOrCreateStateSet()->setAttribute(test::makeLightModel({0.2f, 0.2f, 0.2f, 1}));
    root->addChild(test::makeLight(1, {0, 0, 3, 1}, {0.6f, 0.6f, 0.6f, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet()));
    right->getOrCreateStateSet()->setMode(GL_LIGHT1, osg::StateAttribute::OFF);
    TraceScene ts(root, settingsFor(Vec3(0, -6, 6)));
    EXPECT_GT(ts.towards(Vec3(-1, 0, 0)).x, 0.5f);
    expectColor(ts.towards(Vec3(1, 0, 0)), {0.2, 0.2, 0.2}, "right, light off");
}

namespace {
/// Parent group -> geode -> quad, seen from above under the straight headlight.
/// Materials with diffuse only: a pixel shows 0.8 * diffuse.
struct InheritScene {
    osg::ref_ptr<osg::Group> grand = new osg::Group, parent = new osg::Group;
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(test::makeQuad(-2, -2, 2, 2, 0), "quad");
    InheritScene() {
        grand->addChild(parent);
        parent->addChild(geode);
    }
    Vec3 centre() {
        TraceScene ts(grand, topView());
        return ts.towards(Vec3(0, 0, 0));
    }
};
osg::ref_ptr<osg::Material> diffuseOnly(osg::Vec4 d) {
    return test::makeMaterial({0, 0, 0, 1}, d);
}
const osg::Vec4 kRed(0.5f, 0, 0, 1), kGreen(0, 0.5f, 0, 1), kBlue(0, 0, 0.5f, 1);
}  // namespace

TEST(Lighting, MaterialInheritanceOverrideProtected) {
    {
        InheritScene s;  // plain inheritance: the child's own material wins; none: the parent's
        s.parent->getOrCreateStateSet()->setAttribute(diffuseOnly(kRed));
        expectColor(s.centre(), {0.4, 0, 0}, "inherited from the parent");
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen));
        expectColor(s.centre(), {0, 0.4, 0}, "the child's own");
    }
    {
        InheritScene s;  // the parent's OVERRIDE beats the child's material
        s.parent->getOrCreateStateSet()->setAttribute(diffuseOnly(kRed), osg::StateAttribute::OVERRIDE);
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen));
        expectColor(s.centre(), {0.4, 0, 0}, "parent OVERRIDE");
        // ... unless the child is PROTECTED.
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen), osg::StateAttribute::PROTECTED);
        expectColor(s.centre(), {0, 0.4, 0}, "child PROTECTED");
    }
    {
        InheritScene s;  // the outermost OVERRIDE wins over an inner OVERRIDE
        s.grand->getOrCreateStateSet()->setAttribute(diffuseOnly(kBlue), osg::StateAttribute::OVERRIDE);
        s.parent->getOrCreateStateSet()->setAttribute(diffuseOnly(kRed), osg::StateAttribute::OVERRIDE);
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen));
        expectColor(s.centre(), {0, 0, 0.4}, "grandparent OVERRIDE");
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen),
                                                     osg::StateAttribute::PROTECTED | osg::StateAttribute::OVERRIDE);
        expectColor(s.centre(), {0, 0.4, 0}, "PROTECTED child under two overrides");
    }
    {
        InheritScene s;  // a material set on the drawable itself is the nearest
        s.geode->getOrCreateStateSet()->setAttribute(diffuseOnly(kRed));
        s.geode->getDrawable(0)->getOrCreateStateSet()->setAttribute(diffuseOnly(kGreen));
        expectColor(s.centre(), {0, 0.4, 0}, "drawable's own state set");
    }
}

TEST(Lighting, ModeInheritanceOverrideProtected) {
    {
        InheritScene s;
        s.parent->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::ON);
        expectColor(s.centre(), {1, 1, 1}, "GL_LIGHTING OFF|OVERRIDE beats the child's ON");
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::ON | osg::StateAttribute::PROTECTED);
        expectColor(s.centre(), {0.9, 0.9, 0.9}, "the PROTECTED child's ON");
    }
    {
        InheritScene s;
        s.parent->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::ON);
        expectColor(s.centre(), {0.9, 0.9, 0.9}, "without OVERRIDE the child's ON wins");
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::INHERIT);
        expectColor(s.centre(), {1, 1, 1}, "INHERIT takes the parent's OFF");
    }
    {
        InheritScene s;  // GL_LIGHT0 (the headlight) off by OVERRIDE from the grandparent
        s.grand->getOrCreateStateSet()->setMode(GL_LIGHT0, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHT0, osg::StateAttribute::ON);
        expectColor(s.centre(), {0.1, 0.1, 0.1}, "GL_LIGHT0 OFF|OVERRIDE");
        s.geode->getOrCreateStateSet()->setMode(GL_LIGHT0, osg::StateAttribute::ON | osg::StateAttribute::PROTECTED);
        expectColor(s.centre(), {0.9, 0.9, 0.9}, "GL_LIGHT0 ON|PROTECTED");
    }
}

// ---- interpolated shading normals ---------------------------------------------------

TEST(Lighting, ShadingNormalIsInterpolatedBarycentrically) {
    // One flat triangle with three different vertex normals (the thesis shaded
    // flat; Specula interpolates): N = normalize(w n0 + u n1 + v n2).
    const osg::Vec3 p0(-1, -1, 0), p1(1, -1, 0), p2(0, 1, 0);
    const osg::Vec3d n0 = unit({-0.5, 0, 1}), n1 = unit({0.5, 0.2, 1}), n2 = unit({0, 0.7, 1});
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back(p0);
    v->push_back(p1);
    v->push_back(p2);
    g->setVertexArray(v);
    auto* n = new osg::Vec3Array;
    n->push_back(osg::Vec3(n0));
    n->push_back(osg::Vec3(n1));
    n->push_back(osg::Vec3(n2));
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
    RefSide m;
    m.diffuse = {0.9, 0.9, 0.9};
    RefLight l;
    l.position = {0.6, -0.3, 1, 0};
    l.specular = {0, 0, 0};
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g);
    geode->getOrCreateStateSet()->setAttribute(materialOf(m));
    geode->getOrCreateStateSet()->setAttribute(test::makeLightModel({0, 0, 0, 1}));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(geode);
    addLight(root, l);
    TraceScene ts(root, settingsFor(Vec3(0, -1, 5)));
    const double weights[][3] = {{0.2, 0.3, 0.5}, {0.7, 0.2, 0.1}, {0.1, 0.8, 0.1}};
    osg::Vec3d first;
    for (const auto& w : weights) {
        osg::Vec3d p = osg::Vec3d(p0) * w[0] + osg::Vec3d(p1) * w[1] + osg::Vec3d(p2) * w[2];
        osg::Vec3d nn = n0 * w[0] + n1 * w[1] + n2 * w[2];
        osg::Vec3d want = referenceColor(p, nn, {0, -1, 5}, m, kZero, {l});
        expectColor(ts.towards(Vec3(float(p.x()), float(p.y()), 0)), want, "barycentric normal at " + str(p));
        if (&w == &weights[0])
            first = want;
        else
            EXPECT_GT(maxDiff(want, first), 0.02) << "the normal varies across the triangle";
    }
}

TEST(Lighting, ShininessZeroGivesFullSpecularWhereRDotVIsZeroOrNegative) {
    // GL 2.1 (section 2.14.1): the specular factor is max(R.V, 0)^s with 0^0 = 1, so with
    // shininess 0 a lit point (N.L > 0) adds S_light * S_material in full, whatever R.V is.
    // A directional light along (0, 1, 1): L = (0, a, a), a = 1/sqrt 2, R = 2(N.L)N - L = (0, -a, a).
    // Seen from (0, k, k), V = (0, a, a) is perpendicular to R (R.V = 0); from (0, 3, 1),
    // R.V = a (1 - 3) / sqrt 10 < 0. Diffuse, ambient and emission are zero, so the pixel is
    // the specular term alone: (0.6, 0.5, 0.4).
    RefSide m;
    m.specular = {0.6, 0.5, 0.4};
    m.shininess = 0;
    RefLight l;
    l.position = {0, 1, 1, 0};
    l.diffuse = {0, 0, 0};
    const osg::Vec3d want(0.6, 0.5, 0.4);
    struct Case {
        const char* what;
        osg::Vec3d eye;
        double rDotV;  // exact, from the geometry above
    } cases[] = {{"R.V = 0", {0, 4, 4}, 0.0}, {"R.V < 0", {0, 3, 1}, -2 / std::sqrt(20.0)}};
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), test::makeLightModel({0, 0, 0, 1}));
        addLight(root, l);
        TraceScene ts(root, settingsFor(Vec3(float(c.eye.x()), float(c.eye.y()), float(c.eye.z()))));
        test::Recorder rec;
        const Vec3 got = ts.towards(Vec3(0, 0, 0), &rec);
        ASSERT_TRUE(rec.rays[0].hasHit) << c.what;
        ASSERT_EQ(rec.rays[0].lights.size(), 1u) << c.what;
        const LightTerm& lt = rec.rays[0].lights[0];
        EXPECT_GT(lt.nDotL, 0.7f) << c.what << ": the point is lit";
        // The case really is the one named, as the tracer computes it in float (Phong's R.V).
        const Vec3 n = rec.rays[0].surface.n, L = normalize(Vec3(0, 1, 1));
        const Vec3 r = n * (2.f * dot(n, L)) - L, v = normalize(-rec.rays[0].ray.dir);
        if (c.rDotV == 0)
            EXPECT_LE(dot(r, v), 0.f) << c.what << ": the base must reach the clamp";
        else
            EXPECT_NEAR(dot(r, v), c.rDotV, 1e-5) << c.what;
        EXPECT_EQ(lt.specularFactor, 1.f) << c.what;
        expectColor(got, want, c.what);
        // The reference model agrees (its pow(0, 0) is C's, also 1).
        expectColor(got, referenceColor(kZero, kUp, c.eye, m, kZero, {l}), std::string(c.what) + ", reference");
    }
}

// GL_SEPARATE_SPECULAR_COLOR: the texture modulates the primary colour (emission, ambient,
// diffuse) and the specular is added after it; with SINGLE_COLOR the texture modulates the
// sum. Expected values from the formula, per GL 2.1 section 3.9 (colour sum).
TEST(Lighting, SeparateSpecularIsAddedAfterTheTexture) {
    RefSide m;
    m.ambient = {0.2, 0.2, 0.2};
    m.diffuse = {0.7, 0.6, 0.5};
    m.specular = {0.6, 0.6, 0.6};
    m.shininess = 8;
    RefLight l;
    l.position = {0.5, 0, 2, 1};
    l.diffuse = {0.8, 0.8, 0.8};
    l.specular = {0.9, 0.9, 0.9};
    const osg::Vec3d ga(0.1, 0.1, 0.1), eye(-0.5, 0, 2), p(0, 0, 0);
    const osg::Vec3d texel(0.25, 0.5, 0.75);
    // The two parts apart: primary without the specular, specular alone.
    RefSide primaryOnly = m, specularOnly;
    primaryOnly.specular = {0, 0, 0};
    specularOnly.specular = m.specular;
    specularOnly.shininess = m.shininess;
    const osg::Vec3d primary = referenceColor(p, kUp, eye, primaryOnly, ga, {l});
    const osg::Vec3d specular = referenceColor(p, kUp, eye, specularOnly, kZero, {l});
    auto clamp = [](osg::Vec3d c) {
        for (int i = 0; i < 3; ++i) c[i] = std::min(1.0, std::max(0.0, c[i]));
        return c;
    };
    const osg::Vec3d separate = clamp(mul(primary, texel) + specular);
    const osg::Vec3d single = mul(referenceColor(p, kUp, eye, m, ga, {l}), texel);
    EXPECT_GT(specular.x(), 0.3) << "the highlight must be at p";
    EXPECT_GT(maxDiff(separate, single), 0.2) << "the two colour controls must differ at p";

    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(1, 1, 1, GL_RGB, GL_FLOAT);
    auto* px = reinterpret_cast<float*>(img->data());
    for (int i = 0; i < 3; ++i) px[i] = float(texel[i]);
    img->setInternalTextureFormat(GL_RGB32F_ARB);
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img);
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::REPEAT);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::REPEAT);
    for (bool separateSpecular : {true, false}) {
        osg::ref_ptr<osg::LightModel> lm = test::makeLightModel(f4(ga));
        lm->setColorControl(separateSpecular ? osg::LightModel::SEPARATE_SPECULAR_COLOR
                                             : osg::LightModel::SINGLE_COLOR);
        osg::Geode* geode = nullptr;
        osg::ref_ptr<osg::Group> root = planeScene(materialOf(m), lm, &geode);
        geode->getOrCreateStateSet()->setTextureAttributeAndModes(0, tex.get(), osg::StateAttribute::ON);
        addLight(root, l);
        TraceScene ts(root, settingsFor(Vec3(-0.5f, 0, 2)));
        expectColor(ts.towards(Vec3(0, 0, 0)), separateSpecular ? separate : single,
                    separateSpecular ? "separate specular" : "single colour");
    }
}
