// `specula bench`: the report holds every contract field in all
// three formats, runs are interleaved, `none` extrapolates only when marked,
// the thesis rows are quoted as such, and the scaling study writes its CSV
// and summary.
#include "eval/bench.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/test_util.h"

using namespace specula;
using nlohmann::json;

namespace {

std::string scene() {
    return test::sourcePath("scenes/mirror-lights.osgt");
}

BenchOptions tinyOptions() {
    BenchOptions o;
    o.scenes = {scene()};
    o.accels = {AccelKind::Embree, AccelKind::KdTree, AccelKind::None};
    o.threads = {1, 2};
    o.base.width = 24;
    o.base.height = 14;
    o.base.depth = 2;
    o.repeat = 2;
    return o;
}

/// The Markdown table rows (lines starting with '|') after the header and rule.
std::vector<std::string> markdownRows(const std::string& md) {
    std::vector<std::string> rows;
    std::istringstream in(md);
    std::string line;
    int seen = 0;
    while (std::getline(in, line))
        if (!line.empty() && line[0] == '|' && ++seen > 2) rows.push_back(line);
    return rows;
}

void expectStat(const json& s, const std::string& what) {
    ASSERT_TRUE(s.is_object()) << what;
    for (const char* k : {"median", "min", "max"}) ASSERT_TRUE(s.contains(k) && s[k].is_number()) << what << "." << k;
    EXPECT_LE(s["min"].get<double>(), s["median"].get<double>()) << what;
    EXPECT_LE(s["median"].get<double>(), s["max"].get<double>()) << what;
}

void expectContractRow(const json& row) {
    ASSERT_TRUE(row.contains("settings"));
    for (const char* k : {"accel", "threads", "width", "height", "depth"})
        EXPECT_TRUE(row["settings"].contains(k)) << "settings." << k;
    ASSERT_TRUE(row.contains("stages_s"));
    for (const char* st : {"prepare", "build", "render", "total"}) expectStat(row["stages_s"][st], st);
    ASSERT_TRUE(row.contains("rays"));
    ASSERT_TRUE(row.contains("mrays_per_s"));
    ASSERT_TRUE(row.contains("speedup"));
    if (row["quoted"].get<bool>()) {
        EXPECT_TRUE(row["rays"].is_null());
        return;
    }
    for (const char* k : {"primary", "shadow", "reflection", "refraction", "total"})
        EXPECT_TRUE(row["rays"][k].is_number_unsigned()) << "rays." << k;
    EXPECT_GT(row["mrays_per_s"].get<double>(), 0);
    EXPECT_GT(row["speedup"].get<double>(), 0);
    expectStat(row["render_cpu_s"], "render_cpu_s");
}

}  // namespace

TEST(Bench, MedianMinMax) {
    BenchStat odd = benchStat({3, 1, 2});
    EXPECT_EQ(odd.median, 2);
    EXPECT_EQ(odd.min, 1);
    EXPECT_EQ(odd.max, 3);
    BenchStat even = benchStat({4, 1, 2, 10});
    EXPECT_EQ(even.median, 3);
    EXPECT_EQ(even.max, 10);
}

TEST(Bench, ReportHoldsEveryFieldInAllThreeFormats) {
    BenchOptions o = tinyOptions();
    std::vector<std::string> progress;
    o.progress = [&](const std::string& s) { progress.push_back(s); };
    BenchReport rep = runBench(o);
    ASSERT_EQ(rep.rows.size(), 6u);

    // Interleaved: run 1 of every configuration before any run 2.
    std::vector<std::string> runs;
    for (const std::string& p : progress)
        if (p.find(": run ") != std::string::npos) runs.push_back(p);
    ASSERT_EQ(runs.size(), 12u);
    for (size_t i = 0; i < 6; ++i) EXPECT_NE(runs[i].find("run 1/2"), std::string::npos) << runs[i];
    for (size_t i = 6; i < 12; ++i) EXPECT_NE(runs[i].find("run 2/2"), std::string::npos) << runs[i];

    // JSON: the contract.
    json j = json::parse(benchJson(rep).dump());
    EXPECT_TRUE(j["machine"]["cpu"].is_string());
    EXPECT_GE(j["machine"]["cores"].get<int>(), 1);
    EXPECT_EQ(j["scene"], scene());
    ASSERT_EQ(j["rows"].size(), 6u);
    for (const json& row : j["rows"]) {
        SCOPED_TRACE(row.dump());
        expectContractRow(row);
        EXPECT_EQ(row["settings"]["width"], 24);
        EXPECT_EQ(row["settings"]["height"], 14);
        EXPECT_EQ(row["settings"]["depth"], 2);
        EXPECT_EQ(row["rays"]["primary"], 24u * 14u);
        EXPECT_FALSE(row["extrapolated"].get<bool>());
    }
    EXPECT_EQ(j["rows"][0]["speedup"].get<double>(), 1.0);
    // Same scene, same settings: every accelerator casts the same rays.
    for (const json& row : j["rows"]) EXPECT_EQ(row["rays"], j["rows"][0]["rays"]);

    // CSV: a header and one line per row, every field there and numeric where it should be.
    auto csv = test::parseCsv(benchCsv(rep));
    ASSERT_EQ(csv.size(), 7u);
    const auto& head = csv[0];
    for (const char* col : {"accel", "threads", "width", "height", "depth", "prepare_median", "build_min", "render_max",
                            "total_median", "rays_primary", "rays_shadow", "rays_reflection", "rays_refraction",
                            "rays_total", "mrays_per_s", "speedup", "render_cpu_median", "cpu", "cores"})
        EXPECT_NE(std::find(head.begin(), head.end(), col), head.end()) << col;
    for (size_t r = 1; r < csv.size(); ++r) {
        ASSERT_EQ(csv[r].size(), head.size()) << "row " << r;
        for (size_t c = 0; c < head.size(); ++c) {
            bool positive =
                head[c].find("_median") != std::string::npos || head[c] == "mrays_per_s" || head[c] == "speedup";
            if (positive) {
                EXPECT_GT(std::stod(csv[r][c]), 0) << head[c];
            }
        }
    }

    // Markdown: one table line per row, with the same number of cells.
    std::string md = benchMarkdown(rep);
    auto lines = markdownRows(md);
    ASSERT_EQ(lines.size(), 6u) << md;
    for (const std::string& l : lines) EXPECT_EQ(std::count(l.begin(), l.end(), '|'), 10) << l;
    EXPECT_NE(md.find("Embree against OSG's kd-tree path"), std::string::npos) << md;
}

TEST(Bench, ThesisRowsAreQuotedNotMeasured) {
    EXPECT_TRUE(thesisRows(64, 64).empty());
    std::vector<BenchRow> q = thesisRows(510, 302);
    ASSERT_EQ(q.size(), 2u);
    EXPECT_TRUE(q[0].quoted);
    EXPECT_EQ(q[0].settings.accel, AccelKind::KdTree);
    EXPECT_DOUBLE_EQ(q[0].total.median, 353.7);
    EXPECT_DOUBLE_EQ(q[1].render.median, 404.78);
    ASSERT_EQ(thesisRows(1240, 754).size(), 1u);

    // A cheap real run at the thesis's resolution: Embree only.
    test::TempDir dir;
    std::string out;
    std::string jsonPath = dir.file("t.json");
    int rc = test::runSpecula("bench " + test::shellQuote(scene()) +
                                  " --accel embree --threads 2 --repeat 1 --with-thesis --quiet --out " +
                                  test::shellQuote(jsonPath),
                              &out);
    ASSERT_EQ(rc, 0) << out;
    json j = json::parse(test::readFileBytes(jsonPath));
    ASSERT_EQ(j["rows"].size(), 3u);
    EXPECT_TRUE(j["rows"][0]["quoted"].get<bool>());
    EXPECT_NE(j["rows"][0]["label"].get<std::string>().find("quoted, not measured"), std::string::npos);
    for (const json& row : j["rows"]) expectContractRow(row);
    EXPECT_FALSE(j["rows"][2]["quoted"].get<bool>());
    EXPECT_GT(j["rows"][2]["speedup"].get<double>(), 1.0) << "against the thesis's 353.7 s";
    EXPECT_NE(out.find("against the thesis's quoted kd-tree time"), std::string::npos) << out;
}

TEST(Bench, NoneExtrapolatesOnlyWhenMarked) {
    BenchOptions o = tinyOptions();
    o.accels = {AccelKind::None};
    o.threads = {2};
    o.repeat = 1;
    o.noneBudgetSeconds = 1e-9;  // nothing fits: trace a subset
    BenchReport rep = runBench(o);
    ASSERT_EQ(rep.rows.size(), 1u);
    const BenchRow& r = rep.rows[0];
    EXPECT_TRUE(r.extrapolated);
    EXPECT_GT(r.rowStride, 1);
    EXPECT_LT(r.tracedFraction, 1.0);
    EXPECT_EQ(r.rays.primary, 24u * 14u) << "scaled back to the whole image";
    json j = benchJson(rep);
    EXPECT_TRUE(j["rows"][0]["extrapolated"].get<bool>());
    std::string md = benchMarkdown(rep);
    EXPECT_NE(md.find("extrapolated from"), std::string::npos) << md;
    EXPECT_NE(md.find("every k-th image row"), std::string::npos) << md;

    o.noneBudgetSeconds = 1e9;  // everything fits: the whole image, not extrapolated
    BenchReport full = runBench(o);
    EXPECT_FALSE(full.rows[0].extrapolated);
    EXPECT_EQ(full.rows[0].tracedFraction, 1.0);
}

TEST(Bench, CliWritesEachFormat) {
    // Two runs: --out FILE.json, then --out FILE.csv; the Markdown table goes
    // to stdout every time (and to FILE.md with --out FILE.md, the same text).
    test::TempDir dir;
    for (const char* ext : {"json", "csv"}) {
        SCOPED_TRACE(ext);
        std::string path = dir.file(std::string("b.") + ext);
        std::string out;
        int rc = test::runSpecula("bench " + test::shellQuote(scene()) +
                                      " --accel embree,none --threads 1,2 --width 16 --height 10 --repeat 1 --quiet"
                                      " --out " +
                                      test::shellQuote(path),
                                  &out);
        ASSERT_EQ(rc, 0) << out;
        EXPECT_EQ(markdownRows(out).size(), 4u) << out;
        std::string text = test::readFileBytes(path);
        if (std::string(ext) == "json") {
            json j = json::parse(text, nullptr, false);
            ASSERT_FALSE(j.is_discarded());
            ASSERT_EQ(j["rows"].size(), 4u);
            for (const json& row : j["rows"]) expectContractRow(row);
        } else {
            auto csv = test::parseCsv(text);
            ASSERT_EQ(csv.size(), 5u);
            for (const auto& r : csv) EXPECT_EQ(r.size(), csv[0].size());
        }
    }
}

TEST(Bench, CliRejectsBadInput) {
    test::TempDir dir;
    std::string out;
    std::string bad = dir.file("b.txt");
    EXPECT_EQ(test::runSpecula("bench " + test::shellQuote(scene()) + " --out " + test::shellQuote(bad), &out), 1);
    EXPECT_NE(out.find("--out"), std::string::npos) << out;
    EXPECT_FALSE(test::fileExists(bad));
    EXPECT_EQ(test::runSpecula("bench " + test::shellQuote(scene()) + " --accel optix", &out), 1);
    EXPECT_NE(out.find("optix"), std::string::npos) << out;
    EXPECT_EQ(test::runSpecula("bench --threads 1", &out), 1);
    EXPECT_NE(out.find("SCENE"), std::string::npos) << out;
}

TEST(Bench, PowerLawFit) {
    std::vector<double> x{1e3, 1e4, 1e5, 1e6}, y;
    for (double v : x) y.push_back(3.0 * std::pow(v, 1.5));
    PowerFit f = fitPowerLaw(x, y);
    EXPECT_NEAR(f.exponent, 1.5, 1e-9);
    EXPECT_NEAR(f.r2, 1.0, 1e-9);
    EXPECT_EQ(f.points, 4);
    y = {1, 2, 1, 2};
    EXPECT_LT(fitPowerLaw(x, y).r2, 0.5);
}

TEST(Bench, ScalingSceneHasTheAskedTriangleCount) {
    for (size_t n : {1000u, 20000u}) {
        osg::ref_ptr<osg::Node> root = makeScalingScene(n);
        PreparedScene ps = prepareSceneGraph(root.get(), "generated", RenderSettings());
        EXPECT_NEAR(double(ps.scene.triangleCount()), double(n), 0.05 * double(n));
        EXPECT_TRUE(ps.scene.features.mirrors);
        EXPECT_GE(ps.scene.lights.size(), 2u);
    }
}

TEST(Bench, QuickScalingStudyWritesCsvAndSummary) {
    test::TempDir dir;
    std::string csvPath = dir.file("scaling.csv"), mdPath = dir.file("scaling.md");
    std::string out;
    int rc = test::runSpecula("bench --scaling --quick --quiet --out " + test::shellQuote(csvPath), &out);
    ASSERT_EQ(rc, 0) << out;
    auto csv = test::parseCsv(test::readFileBytes(csvPath));
    ScalingOptions q = ScalingOptions::quick();
    ASSERT_EQ(csv.size(), 1 + q.triangles.size() * q.resolutions.size() * q.threads.size());
    const auto& head = csv[0];
    for (const char* col : {"triangles", "width", "height", "threads", "accel", "render_median", "build_median",
                            "rays_total", "mrays_per_s"})
        EXPECT_NE(std::find(head.begin(), head.end(), col), head.end()) << col;
    for (size_t r = 1; r < csv.size(); ++r) ASSERT_EQ(csv[r].size(), head.size());
    std::string md = test::readFileBytes(mdPath);
    EXPECT_NE(md.find("exponent"), std::string::npos) << md;
    EXPECT_NE(md.find("Where it bends"), std::string::npos) << md;
    EXPECT_NE(out.find("Scaling study"), std::string::npos);
}
