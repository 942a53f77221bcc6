// Model only what a scene requires: the exact culling rules save
// shadow rays without changing a single byte; the approximate threshold
// saves more and its error is measured, never assumed.
#include <gtest/gtest.h>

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
