// `specula bench --culling`: the rays and time each culling rule
// saves, with identical images for the exact rules and the threshold's error
// measured.
#include "eval/bench_culling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

using namespace specula;

namespace {

CullingReport smallReport() {
    CullingOptions o;
    o.scene = test::sourcePath("scenes/mirror-lights.osgt");
    o.base.width = 96;
    o.base.height = 60;
    o.base.threads = 2;
    o.repeat = 2;
    o.thresholds = {0.1f, 0.3f};
    return runCullingBench(o);
}

const CullingRow& row(const CullingReport& r, const std::string& label) {
    for (const CullingRow& x : r.rows)
        if (x.label == label) return x;
    throw std::runtime_error("no row " + label);
}

}  // namespace

TEST(BenchCulling, EachRuleSavesWhatItCountsAndExactRulesChangeNothing) {
    CullingReport r = smallReport();
    ASSERT_EQ(r.rows.size(), 6u);
    const CullingRow& none = r.rows[0];
    EXPECT_EQ(none.label, "no culling");
    EXPECT_EQ(none.rays.culledSpotCone + none.rays.culledBackFacing + none.rays.culledThreshold, 0u);
    EXPECT_TRUE(none.identical8);
    EXPECT_EQ(none.raysSaved, 0);

    const CullingRow& spot = row(r, "spot cone only");
    const CullingRow& back = row(r, "back-facing only");
    const CullingRow& exact = row(r, "exact rules (default)");
    // The default scene has a spot light and walls facing away from lights:
    // both rules skip rays, each only its own.
    EXPECT_GT(spot.rays.culledSpotCone, 0u);
    EXPECT_EQ(spot.rays.culledBackFacing, 0u);
    EXPECT_GT(back.rays.culledBackFacing, 0u);
    EXPECT_EQ(back.rays.culledSpotCone, 0u);
    EXPECT_EQ(exact.rays.culledSpotCone, spot.rays.culledSpotCone);
    EXPECT_EQ(exact.rays.culledBackFacing, back.rays.culledBackFacing);
    // Saved rays are exactly the skipped ones (no glass: one shadow ray per skip).
    for (const CullingRow* x : {&spot, &back, &exact}) {
        EXPECT_EQ(x->raysSaved, double(x->rays.culledSpotCone + x->rays.culledBackFacing)) << x->label;
        EXPECT_TRUE(x->exact) << x->label;
        EXPECT_TRUE(x->identical8) << x->label << ": an exact rule changed the image";
        EXPECT_EQ(x->error.maxError, 0) << x->label;
        EXPECT_EQ(x->rays.primary, none.rays.primary);
        EXPECT_EQ(x->rays.reflection, none.rays.reflection);
    }
    // The thresholds skip more, and more for the larger one; the error is measured.
    const CullingRow& t1 = row(r, "exact + threshold 0.1");
    const CullingRow& t2 = row(r, "exact + threshold 0.3");
    EXPECT_FALSE(t1.exact);
    EXPECT_GT(t1.rays.culledThreshold, 0u);
    EXPECT_GE(t2.rays.culledThreshold, t1.rays.culledThreshold);
    EXPECT_LT(t2.rays.shadow, exact.rays.shadow);
    EXPECT_GT(t2.error.maxError, 0) << "dropping lights below 0.3 of full intensity must show";
    EXPECT_LE(t1.error.rmse, t2.error.rmse);
    for (const CullingRow& x : r.rows) {
        EXPECT_GT(x.render.median, 0) << x.label;
        EXPECT_LE(x.render.min, x.render.median);
        EXPECT_LE(x.render.median, x.render.max);
    }
}

TEST(BenchCulling, MarkdownCsvAndJsonHoldEveryRow) {
    CullingReport r = smallReport();
    nlohmann::json j = cullingJson(r);
    ASSERT_EQ(j["rows"].size(), r.rows.size());
    for (const auto& x : j["rows"]) {
        for (const char* k :
             {"label", "settings", "exact", "render_s", "rays", "shadow_rays_culled", "shadow_rays_saved",
              "seconds_saved", "identical_8bit", "rmse", "psnr", "max_error", "frac_over_1_255"})
            EXPECT_TRUE(x.contains(k)) << k;
        for (const char* k : {"median", "min", "max"}) EXPECT_TRUE(x["render_s"].contains(k)) << k;
        for (const char* k : {"spot_cone", "back_facing", "threshold"})
            EXPECT_TRUE(x["shadow_rays_culled"].contains(k));
    }
    EXPECT_TRUE(j["rows"][0]["psnr"].is_null()) << "identical images have infinite PSNR: null";
    EXPECT_TRUE(j.contains("machine"));
    std::string csv = cullingCsv(r);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), long(r.rows.size() + 1));
    std::string md = cullingMarkdown(r);
    for (const CullingRow& x : r.rows) EXPECT_NE(md.find("| " + x.label + " |"), std::string::npos) << x.label;
    EXPECT_NE(md.find("identical"), std::string::npos);
}

TEST(BenchCulling, CliWritesTheTableAndRefusesBadThresholds) {
    test::TempDir dir;
    const std::string scene = test::sourcePath("scenes/spot-attenuation.osgt");
    std::string out;
    int rc = test::runSpecula(
        "bench '" + scene + "' --culling --width 40 --height 24 --repeat 1 --quiet --out '" + dir.file("c.json") + "'",
        &out);
    ASSERT_EQ(rc, 0) << out;
    nlohmann::json j = nlohmann::json::parse(test::readFileBytes(dir.file("c.json")));
    EXPECT_EQ(j["rows"].size(), 7u);  // none, 2 single rules, exact, 3 default thresholds
    EXPECT_EQ(j["rows"][3]["identical_8bit"], true);

    rc = test::runSpecula("bench '" + scene + "' --culling --thresholds 0.1,1.5 --out '" + dir.file("bad.json") + "'",
                          &out);
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("--thresholds"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("bad.json")));
    rc = test::runSpecula("bench '" + scene + "' --thresholds 0.1", &out);
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find("--culling"), std::string::npos) << out;
}
