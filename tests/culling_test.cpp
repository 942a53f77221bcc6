// Model only what a scene requires: the exact culling rules save
// shadow rays without changing a single byte; the approximate threshold
// saves more and its error is measured, never assumed.
#include <gtest/gtest.h>

#include <cmath>

#include "core/scene/loader.h"
#include "eval/image_compare.h"
#include "tests/test_util.h"

using namespace specula;

namespace {
struct CullRun {
    Image image;
    RayCounts rays;
};
CullRun renderWith(PreparedScene& ps, RenderSettings s) {
    ThreadPool pool(2);
    RenderOutcome o = renderPrepared(ps, s, pool);
    return {std::move(o.image), o.rays};
}
}  // namespace

TEST(Culling, ExactRulesSaveRaysAndChangeNothing) {
    RenderSettings s;
    s.width = 120;
    s.height = 72;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    RenderSettings naive = s;
    naive.cullExact = false;
    CullRun culled = renderWith(ps, s), all = renderWith(ps, naive);
    EXPECT_EQ(toRGB8(culled.image), toRGB8(all.image));
    EXPECT_EQ(culled.rays.primary, all.rays.primary);
    EXPECT_LT(culled.rays.shadow, all.rays.shadow);  // the spot light and back-facing lights cost nothing
    std::printf("exact culling: %llu -> %llu shadow rays\n", (unsigned long long)all.rays.shadow,
                (unsigned long long)culled.rays.shadow);
}

TEST(Culling, ThresholdTradesRaysForMeasuredError) {
    RenderSettings s;
    s.width = 120;
    s.height = 72;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    CullRun exact = renderWith(ps, s);
    RenderSettings approx = s;
    approx.cullThreshold = 0.1f;  // drops the dim directional light and the far attenuated one
    CullRun cut = renderWith(ps, approx);
    EXPECT_LT(cut.rays.shadow, exact.rays.shadow);
    ImageError e = compareImages(cut.image, exact.image);
    // Each dropped light contributed below the threshold (before clamping and texturing).
    EXPECT_GT(e.maxError, 0.0);
    EXPECT_LE(e.maxError, 2 * 0.1 + 1e-6);
    std::printf("threshold 0.1: %llu -> %llu shadow rays, RMSE %.4f, max %.4f\n", (unsigned long long)exact.rays.shadow,
                (unsigned long long)cut.rays.shadow, e.rmse, e.maxError);
}

// The approximate rule weighs a light by attenuation times spot factor: under a narrow spot
// (exponent 40) the plane is lit near the axis and the light is dropped off it, exactly where
// spot x diffuse falls below the threshold (computed here from cos^40, per pixel).
TEST(Culling, ThresholdCountsTheSpotFactor) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> plane = test::geodeOf(test::makeQuad(-4, -4, 4, 4, 0).get(), "plane");
    plane->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {0.5f, 0.5f, 0.5f, 1}).get());
    root->addChild(plane.get());
    osg::StateSet* rs = root->getOrCreateStateSet();
    rs->setAttribute(test::makeLightModel({0, 0, 0, 1}).get());
    osg::ref_ptr<osg::LightSource> ls = test::makeLight(0, {0, 0, 2, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, rs);
    ls->getLight()->setDirection({0, 0, -1});
    ls->getLight()->setSpotCutoff(89);
    ls->getLight()->setSpotExponent(40);
    root->addChild(ls.get());
    RenderSettings s;
    s.width = 24;
    s.height = 24;
    s.threads = 1;
    s.headlight = false;
    s.camera.eye = Vec3{0, 0, 6};
    s.camera.center = Vec3{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    s.camera.fovyDeg = 50;
    s.cullThreshold = 0.2f;
    test::TraceScene ts(root.get(), s);
    RayCounts rays;
    const Image img = test::renderGraph(root.get(), s, &rays);
    uint64_t wantCulled = 0, lit = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const Ray r = ts.tracer().primaryRay(x, y);
            const Vec3 p = r.origin + r.dir * (-r.origin.z / r.dir.z);
            const double d2 = double(p.x) * p.x + double(p.y) * p.y + 4.0;
            const double cosA = 2.0 / std::sqrt(d2);  // angle off the spot axis = angle of incidence
            const double spot = std::pow(cosA, 40), diffuse = 0.5 * spot * cosA;
            const bool culled = 0.5 * spot < 0.2;  // the rule weighs (Dl Dm + Sl Sm) = 0.5 by att x spot
            wantCulled += culled;
            lit += !culled;
            EXPECT_NEAR(img.at(x, y).x, culled ? 0.0 : diffuse, 2e-3) << "pixel " << x << "," << y;
        }
    EXPECT_EQ(rays.culledThreshold, wantCulled);
    EXPECT_GT(lit, 10u) << "some pixels must keep the light";
    EXPECT_GT(wantCulled, 10u) << "some pixels must drop it";
}
