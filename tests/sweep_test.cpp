// The speed/accuracy sweep: image error metrics, Pareto marking,
// and `specula sweep` output in its three formats.
#include "eval/sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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

TEST(Sweep, ParetoFrontOnEachMetric) {
    // Row 1 is slower than row 0 and better in RMSE and PSNR but worse in SSIM and FLIP:
    // on RMSE or PSNR both rows are on the front, on SSIM or FLIP row 0 dominates row 1.
    std::vector<SweepRow> rows(2);
    rows[0].timeMedian = 1.0;
    rows[0].error.rmse = 0.05;
    rows[0].error.psnr = 26.0;
    rows[0].error.ssim = 0.95;
    rows[0].error.flip = 0.02;
    rows[1].timeMedian = 2.0;
    rows[1].error.rmse = 0.01;
    rows[1].error.psnr = 40.0;
    rows[1].error.ssim = 0.90;
    rows[1].error.flip = 0.04;
    for (ErrorMetric m : {ErrorMetric::Rmse, ErrorMetric::Psnr}) {
        markPareto(rows, m);
        EXPECT_TRUE(rows[0].pareto && rows[1].pareto) << toString(m);
    }
    for (ErrorMetric m : {ErrorMetric::Ssim, ErrorMetric::Flip}) {
        markPareto(rows, m);
        EXPECT_TRUE(rows[0].pareto) << toString(m);
        EXPECT_FALSE(rows[1].pareto) << toString(m);
    }
    // Higher is better for PSNR and SSIM: a faster row with higher PSNR dominates.
    rows[0].error.psnr = 45.0;
    markPareto(rows, ErrorMetric::Psnr);
    EXPECT_FALSE(rows[1].pareto);
    EXPECT_EQ(parseErrorMetric("flip", "--metric"), ErrorMetric::Flip);
    EXPECT_THROW(parseErrorMetric("mse", "--metric"), Error);
}

namespace {
nlohmann::json readJson(const fs::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}
/// The front recomputed from a sweep JSON's rows on `metric` (higher PSNR/SSIM better).
std::vector<bool> frontOf(const nlohmann::json& rows, const std::string& metric) {
    const bool higher = metric == "psnr" || metric == "ssim";
    auto cost = [&](const nlohmann::json& r) {
        double v = r[metric].is_null() ? INFINITY : r[metric].get<double>();
        return higher ? -v : v;
    };
    std::vector<bool> front;
    for (const auto& r : rows) {
        bool dominated = false;
        for (const auto& o : rows) {
            if (&o == &r) continue;
            double ot = o["time_s"], rt = r["time_s"];
            if (ot <= rt && cost(o) <= cost(r) && (ot < rt || cost(o) < cost(r))) dominated = true;
        }
        front.push_back(!dominated);
    }
    return front;
}
}  // namespace

TEST(Sweep, CliErrorMapsOnePerRowAndNothingOnABadFolder) {
    fs::path dir = fs::temp_directory_path() / "specula_sweep_maps_test";
    fs::remove_all(dir);
    fs::create_directories(dir / "maps");
    std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    const std::string common =
        "sweep " + scene +
        " --width 40 --height 24 --vary depth=0,2 --vary spp=1,2 --reference \"--spp 4 --depth 4\""
        " --repeat 1 --quiet";
    std::string log;
    ASSERT_EQ(test::runSpecula(
                  common + " --out " + (dir / "s.json").string() + " --error-maps " + (dir / "maps").string(), &log),
              0)
        << log;
    nlohmann::json j = readJson(dir / "s.json");
    ASSERT_EQ(j["rows"].size(), 4u);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir / "maps")) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    const std::vector<std::string> expected{"0_depth=0_spp=1.png", "1_depth=0_spp=2.png", "2_depth=2_spp=1.png",
                                            "3_depth=2_spp=2.png"};
    EXPECT_EQ(names, expected);  // one per row, named by the row's settings, nothing else (no temporary files)
    for (size_t i = 0; i < expected.size(); ++i) {
        Image img = readImage((dir / "maps" / expected[i]).string());
        EXPECT_EQ(img.width, 40);
        EXPECT_EQ(img.height, 24);
        // Every pixel is a colour of the ramp's range; a row with error has pixels off black.
        double brightest = 0;
        for (const Vec3& p : img.pixels) brightest = std::max(brightest, double(p.x + p.y + p.z));
        const double flip = j["rows"][i]["flip"];
        EXPECT_GT(flip, 0.0);
        EXPECT_LT(flip, 1.0);
        EXPECT_GT(brightest, 0.1) << expected[i];
        const double ssim = j["rows"][i]["ssim"];
        EXPECT_GT(ssim, 0.0);
        EXPECT_LT(ssim, 1.0);
    }

    // A folder that does not exist, or a file: refused before any render, no table written.
    for (fs::path bad : {dir / "missing", dir / "s.json"}) {
        fs::remove(dir / "t.json");
        EXPECT_NE(
            test::runSpecula(common + " --out " + (dir / "t.json").string() + " --error-maps " + bad.string(), &log), 0)
            << bad;
        EXPECT_NE(log.find(bad.string()), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(dir / "t.json"));
        EXPECT_FALSE(fs::exists(dir / "missing"));
    }
    // A folder that cannot be written (not as root: root writes anywhere).
    if (geteuid() != 0) {
        fs::create_directories(dir / "ro");
        fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        EXPECT_NE(test::runSpecula(common + " --error-maps " + (dir / "ro").string(), &log), 0);
        EXPECT_TRUE(fs::is_empty(dir / "ro"));
        fs::permissions(dir / "ro", fs::perms::owner_all);
    }
    EXPECT_NE(test::runSpecula(common + " --error-maps " + (dir / "maps").string() + " --shard 0/2 --out " +
                                   (dir / "p.json").string(),
                               &log),
              0);
    EXPECT_FALSE(fs::exists(dir / "p.json"));
    fs::remove_all(dir);
}

TEST(Sweep, CliMetricChoosesTheFront) {
    fs::path dir = fs::temp_directory_path() / "specula_sweep_metric_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string scene = test::sourcePath("scenes/mirror-lights.osgt");
    for (const char* metric : {"rmse", "psnr", "ssim", "flip"}) {
        fs::path out = dir / (std::string(metric) + ".json");
        std::string log;
        ASSERT_EQ(test::runSpecula("sweep " + scene +
                                       " --width 40 --height 24 --vary mip=off,trilinear --vary spp=1,2 --repeat 1 "
                                       "--quiet --metric " +
                                       metric + " --out " + out.string(),
                                   &log),
                  0)
            << log;
        nlohmann::json j = readJson(out);
        EXPECT_EQ(j["metric"], metric);
        std::vector<bool> expect = frontOf(j["rows"], metric);
        for (size_t i = 0; i < expect.size(); ++i) EXPECT_EQ(j["rows"][i]["pareto"].get<bool>(), expect[i]) << metric;
    }
    std::string log;
    EXPECT_NE(test::runSpecula("sweep " + scene + " --vary spp=1 --metric mse", &log), 0);
    EXPECT_NE(log.find("not a metric"), std::string::npos) << log;
    fs::remove_all(dir);
}

// The front changes with the metric where it should: a sharded sweep's part
// file with its rows' times and errors set so that RMSE and SSIM disagree
// (row 1 slower, better RMSE, worse SSIM), merged on each metric.
TEST(Sweep, CliMergeTakesTheFrontOnTheChosenMetric) {
    fs::path dir = fs::temp_directory_path() / "specula_sweep_merge_metric_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    std::string log;
    ASSERT_EQ(test::runSpecula("sweep " + scene +
                                   " --width 32 --height 20 --vary depth=0,2 --repeat 1 --quiet --metric flip "
                                   "--shard 0/1 --out " +
                                   (dir / "part.json").string(),
                               &log),
              0)
        << log;
    nlohmann::json part = readJson(dir / "part.json");
    EXPECT_EQ(part["metric"], "flip");
    ASSERT_EQ(part["rows"].size(), 2u);
    part["rows"][0]["times_s"] = {0.01};
    part["rows"][1]["times_s"] = {0.02};
    part["rows"][0]["rmse"] = 0.05;
    part["rows"][1]["rmse"] = 0.01;
    part["rows"][0]["ssim"] = 0.95;
    part["rows"][1]["ssim"] = 0.90;
    part["rows"][0]["flip"] = 0.02;
    part["rows"][1]["flip"] = 0.04;
    {
        std::ofstream f(dir / "part.json");
        f << part.dump(1);
    }
    auto merged = [&](const std::string& flag) {
        fs::path out = dir / "merged.json";
        fs::remove(out);
        EXPECT_EQ(test::runSpecula("merge " + (dir / "part.json").string() + flag + " --out " + out.string(), &log), 0)
            << log;
        return readJson(out);
    };
    nlohmann::json onRmse = merged(" --metric rmse"), onSsim = merged(" --metric ssim"), onPart = merged("");
    EXPECT_EQ(onRmse["metric"], "rmse");
    EXPECT_TRUE(onRmse["rows"][0]["pareto"].get<bool>() && onRmse["rows"][1]["pareto"].get<bool>());
    EXPECT_EQ(onSsim["metric"], "ssim");
    EXPECT_TRUE(onSsim["rows"][0]["pareto"].get<bool>());
    EXPECT_FALSE(onSsim["rows"][1]["pareto"].get<bool>());
    EXPECT_EQ(onPart["metric"], "flip");  // the shards' own metric
    EXPECT_FALSE(onPart["rows"][1]["pareto"].get<bool>());
    EXPECT_NE(test::runSpecula(
                  "merge " + (dir / "part.json").string() + " --metric l2 --out " + (dir / "x.json").string(), &log),
              0);
    EXPECT_FALSE(fs::exists(dir / "x.json"));
    fs::remove_all(dir);
}
