// The speed/accuracy sweep: image error metrics, Pareto marking,
// and `specula sweep` output in its three formats.
#include "eval/sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/base/error.h"
#include "eval/image_compare.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

TEST(ImageCompare, KnownDifferences) {
    Image a(2, 2), b(2, 2);
    for (auto& p : a.pixels) p = Vec3(0.5f);
    b = a;
    ImageError same = compareImages(a, b);
    EXPECT_EQ(same.rmse, 0.0);
    EXPECT_TRUE(std::isinf(same.psnr));
    b.at(1, 1) = Vec3(0.5f, 0.5f, 0.6f);  // one channel of one pixel off by 0.1
    ImageError e = compareImages(b, a);
    EXPECT_NEAR(e.rmse, std::sqrt(0.01 / 12.0), 1e-6);
    EXPECT_NEAR(e.psnr, 20 * std::log10(1 / std::sqrt(0.01 / 12.0)), 1e-3);
    EXPECT_NEAR(e.maxError, 0.1, 1e-6);
    EXPECT_DOUBLE_EQ(e.fracOver1_255, 0.25);
    b.at(0, 0) = Vec3(NAN, 0, 0);
    EXPECT_EQ(compareImages(b, a).nonFinite, 1u);
    EXPECT_THROW(compareImages(Image(2, 3), a), Error);
}

TEST(Sweep, ParetoFront) {
    std::vector<SweepRow> rows(4);
    rows[0].timeMedian = 1.0;
    rows[0].error.rmse = 0.10;  // fast, rough: front
    rows[1].timeMedian = 2.0;
    rows[1].error.rmse = 0.01;  // slow, exact: front
    rows[2].timeMedian = 2.5;
    rows[2].error.rmse = 0.05;  // dominated by row 1
    rows[3].timeMedian = 1.5;
    rows[3].error.rmse = 0.05;  // front
    markPareto(rows);
    EXPECT_TRUE(rows[0].pareto);
    EXPECT_TRUE(rows[1].pareto);
    EXPECT_FALSE(rows[2].pareto);
    EXPECT_TRUE(rows[3].pareto);
}

TEST(Sweep, AxisParsingValidates) {
    SweepAxis a = parseSweepAxis("depth=0,1,2");
    EXPECT_EQ(a.key, "depth");
    EXPECT_EQ(a.values.size(), 3u);
    EXPECT_THROW(parseSweepAxis("depth"), Error);
    EXPECT_THROW(parseSweepAxis("depth=-1"), Error);
    EXPECT_THROW(parseSweepAxis("colour=1"), Error);
    EXPECT_THROW(parseSweepAxis("width=100,200"), Error);
    EXPECT_THROW(parseSweepAxis("mip=off,fuzzy"), Error);
}

TEST(Sweep, CliWritesAllFormatsWithContractFields) {
    fs::path dir = fs::temp_directory_path() / "specula_sweep_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    for (const char* ext : {"json", "csv", "md"}) {
        std::string out = (dir / (std::string("s.") + ext)).string();
        std::string log;
        int rc = test::runSpecula("sweep " + scene +
                                      " --width 48 --height 32 --vary depth=0,2 --vary spp=1,4 "
                                      "--reference \"--spp 16 --depth 6\" --repeat 1 --out " +
                                      out,
                                  &log);
        ASSERT_EQ(rc, 0) << log;
        std::ifstream f(out);
        std::stringstream ss;
        ss << f.rdbuf();
        std::string text = ss.str();
        ASSERT_FALSE(text.empty());
        if (std::string(ext) == "json") {
            nlohmann::json j = nlohmann::json::parse(text);
            ASSERT_EQ(j["rows"].size(), 4u);
            for (const auto& row : j["rows"])
                for (const char* k :
                     {"settings", "time_s", "speedup", "rmse", "psnr", "max_error", "frac_over_1_255", "pareto"})
                    EXPECT_TRUE(row.contains(k)) << k;
            EXPECT_TRUE(j.contains("reference"));
            EXPECT_EQ(j["reference"]["settings"]["spp"], 16);
            // More bounces and samples can only bring the image closer to the deep reference.
            double rmseShallow = j["rows"][0]["rmse"], rmseDeep = j["rows"][3]["rmse"];
            EXPECT_LT(rmseDeep, rmseShallow);
            bool anyPareto = false;
            for (const auto& row : j["rows"]) anyPareto |= row["pareto"].get<bool>();
            EXPECT_TRUE(anyPareto);
        } else if (std::string(ext) == "csv") {
            EXPECT_EQ(text.rfind("settings,time_s,speedup,rays,rmse,psnr,max_error,frac_over_1_255,pareto", 0), 0u);
            EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
        } else {
            EXPECT_NE(text.find("| settings |"), std::string::npos);
        }
    }
    std::string log;
    EXPECT_NE(test::runSpecula("sweep " + scene + " --vary depth=1 --out " + (dir / "x.txt").string(), &log), 0);
    EXPECT_FALSE(fs::exists(dir / "x.txt"));
}
