// `specula bench --vs-povray`: the POV-Ray row in all three formats with
// POV-Ray's own reported times, the statistics parser, and the clear failure when
// povray is not on PATH. The tests that run POV-Ray skip when it is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <sstream>

#include "core/base/error.h"
#include "eval/bench.h"
#include "eval/povray_run.h"
#include "tests/test_util.h"

using namespace specula;
using nlohmann::json;

namespace {

std::string scene() {
    return test::sourcePath("scenes/mirror-lights.osgt");
}

bool havePovray() {
    return !findPovray().empty();
}

// A statistics block in the format POV-Ray 3.7.0.10 (Debian 12) prints on stderr, copied from a run,
// with the trace time changed to over a minute (the seconds in parentheses are what counts).
const char* kPovLog = R"(Parser Time
  Parse Time:       0 hours  0 minutes  0 seconds (0.004 seconds)
              using 1 thread(s) with 0.000 CPU-seconds total
  Bounding Time:    0 hours  0 minutes  0 seconds (0.002 seconds)
              using 1 thread(s) with 0.001 CPU-seconds total
----------------------------------------------------------------------------
Render Statistics
Image Resolution 64 x 48
----------------------------------------------------------------------------
Pixels:             3072   Samples:               0   Smpls/Pxl: 0.00
Rays:               3072   Saved:                 0   Max Level: 1/3
----------------------------------------------------------------------------
Shadow Ray Tests:              2477   Succeeded:                   184
Shadow Cache Hits:              183
----------------------------------------------------------------------------
Render Time:
  Photon Time:      No photons
  Radiosity Time:   No radiosity
  Trace Time:       0 hours  1 minutes  5 seconds (65.016 seconds)
              using 2 thread(s) with 129.503 CPU-seconds total
POV-Ray finished
)";

size_t column(const std::vector<std::string>& head, const std::string& name) {
    for (size_t i = 0; i < head.size(); ++i)
        if (head[i] == name) return i;
    ADD_FAILURE() << "no CSV column " << name;
    return 0;
}

}  // namespace

TEST(PovrayStats, ParsesTheReportedTimesAndCounts) {
    PovrayStats s = parsePovrayStats(kPovLog);
    EXPECT_DOUBLE_EQ(s.parse, 0.004);
    EXPECT_DOUBLE_EQ(s.bounding, 0.002);
    EXPECT_DOUBLE_EQ(s.trace, 65.016);
    EXPECT_DOUBLE_EQ(s.traceCpu, 129.503);
    EXPECT_EQ(s.traceThreads, 2);
    EXPECT_EQ(s.rays, 3072u);
    EXPECT_EQ(s.shadowTests, 2477u);
    EXPECT_EQ(s.maxLevelReached, 1);
    EXPECT_EQ(s.maxTraceLevel, 3);
}

TEST(PovrayStats, NoTraceTimeIsAnError) {
    std::string failed =
        "Parse Error: Cannot open input file.\nFatal error in parser: Cannot parse input.\nRender failed\n";
    EXPECT_THROW(parsePovrayStats(failed), Error);
    std::string log = kPovLog;
    log.erase(log.find("  Trace Time:"));
    EXPECT_THROW(parsePovrayStats(log), Error);
}

TEST(BenchPovray, RowInJsonCsvAndMarkdown) {
    SPECULA_REQUIRE_OR_SKIP(havePovray(), "povray is not installed (apt-get install povray)");
    BenchOptions o;
    o.scenes = {scene()};
    o.accels = {AccelKind::Embree};
    o.threads = {1, 2};
    o.base.width = 160;
    o.base.height = 96;
    o.base.depth = 2;
    o.repeat = 2;
    o.vsPovray = true;
    std::vector<std::string> progress;
    o.progress = [&](const std::string& s) { progress.push_back(s); };
    BenchReport rep = runBench(o);
    ASSERT_EQ(rep.rows.size(), 4u);  // embree 1, 2 threads; POV-Ray 1, 2 threads

    // Interleaved: both runs 1 (POV-Ray included) before any run 2.
    std::vector<std::string> runs;
    for (const std::string& p : progress)
        if (p.find(": run ") != std::string::npos) runs.push_back(p);
    ASSERT_EQ(runs.size(), 8u);
    for (size_t i = 0; i < 4; ++i) EXPECT_NE(runs[i].find("run 1/2"), std::string::npos) << runs[i];
    EXPECT_NE(runs[3].find("povray"), std::string::npos) << runs[3];

    json j = json::parse(benchJson(rep).dump());
    ASSERT_EQ(j["rows"].size(), 4u);
    for (int k = 0; k < 2; ++k) {
        const json& row = j["rows"][2 + k];
        SCOPED_TRACE(row.dump());
        const int threads = k + 1;
        EXPECT_TRUE(row["external"].get<bool>());
        EXPECT_EQ(row["settings"]["accel"], "povray");
        EXPECT_EQ(row["settings"]["threads"], threads);
        EXPECT_EQ(row["settings"]["width"], 160);
        EXPECT_EQ(row["settings"]["height"], 96);
        EXPECT_EQ(row["settings"]["depth"], 2);
        EXPECT_EQ(row["settings"]["antialias"], false);
        for (const char* st : {"prepare", "build", "render", "total"}) {
            const json& s = row["stages_s"][st];
            ASSERT_TRUE(s.is_object()) << st;
            EXPECT_LE(s["min"].get<double>(), s["median"].get<double>()) << st;
            EXPECT_LE(s["median"].get<double>(), s["max"].get<double>()) << st;
            EXPECT_GE(s["min"].get<double>(), 0) << st;
        }
        const double trace = row["stages_s"]["render"]["median"].get<double>();
        EXPECT_GT(trace, 0) << "POV-Ray's reported Trace Time";
        EXPECT_NEAR(row["stages_s"]["total"]["median"].get<double>(),
                    row["stages_s"]["prepare"]["median"].get<double>() +
                        row["stages_s"]["build"]["median"].get<double>() + trace,
                    0.01 + 0.5 * trace);  // medians of sums vs sums of medians
        EXPECT_TRUE(row["rays"].is_null());
        EXPECT_TRUE(row["mrays_per_s"].is_null());
        EXPECT_GT(row["speedup"].get<double>(), 0);
        const json& p = row["povray"];
        // Its own report: the thread count we asked for, max_trace_level = depth + 1, one ray per pixel at least.
        EXPECT_EQ(p["trace_threads"], threads);
        EXPECT_EQ(p["max_trace_level"], 3);
        EXPECT_GE(p["rays"].get<uint64_t>(), 160u * 96u);
        // The same scene, resolution and depth: POV-Ray's "Rays" (camera + reflected +
        // refracted) match Specula's non-shadow rays (measured: 15606 = 15360 + 246 exactly).
        const json& sr = j["rows"][k]["rays"];
        const double specula =
            double(sr["primary"].get<uint64_t>() + sr["reflection"].get<uint64_t>() + sr["refraction"].get<uint64_t>());
        EXPECT_NEAR(double(p["rays"].get<uint64_t>()), specula, 0.01 * specula);
        EXPECT_GT(p["shadow_ray_tests"].get<uint64_t>(), 0u);
        // The process lives longer than its trace.
        EXPECT_GE(p["wall_s"]["median"].get<double>(), trace);
        EXPECT_GT(p["export_s"].get<double>(), 0);
        EXPECT_EQ(p["stage_source"]["render"], "Trace Time");
    }
    // Specula's rows are unchanged by the POV-Ray rows.
    for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(j["rows"][k]["settings"]["accel"], "embree");
        EXPECT_FALSE(j["rows"][k]["external"].get<bool>());
        EXPECT_EQ(j["rows"][k]["rays"]["primary"], 160u * 96u);
    }

    auto csv = test::parseCsv(benchCsv(rep));
    ASSERT_EQ(csv.size(), 5u);
    const auto& head = csv[0];
    for (size_t r = 1; r < csv.size(); ++r) ASSERT_EQ(csv[r].size(), head.size()) << "row " << r;
    for (size_t r = 3; r < 5; ++r) {
        EXPECT_EQ(csv[r][column(head, "accel")], "povray");
        EXPECT_EQ(csv[r][column(head, "external")], "1");
        EXPECT_GT(std::stod(csv[r][column(head, "render_median")]), 0);
        EXPECT_GT(std::stod(csv[r][column(head, "povray_wall_s")]), 0);
        EXPECT_EQ(csv[r][column(head, "rays_total")], "");
        EXPECT_EQ(csv[r][column(head, "threads")], std::to_string(r - 2));
    }
    EXPECT_EQ(csv[1][column(head, "external")], "0");

    std::string md = benchMarkdown(rep);
    EXPECT_NE(md.find("| POV-Ray (external), 1 thread |"), std::string::npos) << md;
    EXPECT_NE(md.find("| POV-Ray (external), 2 threads |"), std::string::npos) << md;
    EXPECT_NE(md.find("Embree against POV-Ray, both 2 threads"), std::string::npos) << md;
    EXPECT_NE(md.find("prepare = Parse Time, build = Bounding Time, render = Trace Time"), std::string::npos) << md;
    // Every table line has the same number of cells.
    std::istringstream in(md);
    std::string line;
    while (std::getline(in, line))
        if (!line.empty() && line[0] == '|') {
            EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 10) << line;
        }
}

TEST(BenchPovray, CliWritesTheRowAndCleansUp) {
    SPECULA_REQUIRE_OR_SKIP(havePovray(), "povray is not installed (apt-get install povray)");
    test::TempDir dir, tmp;
    const std::string out = dir.file("b.json");
    // The POV-Ray scene and its log go to a folder under TMPDIR, removed afterwards.
    const std::string cmd = "TMPDIR=" + test::shellQuote(tmp.path()) + " " + std::string(SPECULA_BINARY) + " bench " +
                            test::shellQuote(scene()) +
                            " --accel embree --threads 1 --width 96 --height 64 --repeat 1 --vs-povray --quiet --out " +
                            test::shellQuote(out) + " > " + test::shellQuote(dir.file("log.txt")) + " 2>&1";
    const int status = std::system(cmd.c_str());
    const std::string log = test::readFileBytes(dir.file("log.txt"));
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
    json j = json::parse(test::readFileBytes(out));
    ASSERT_EQ(j["rows"].size(), 2u);
    EXPECT_EQ(j["rows"][1]["settings"]["accel"], "povray");
    EXPECT_GT(j["rows"][1]["stages_s"]["render"]["median"].get<double>(), 0);
    EXPECT_NE(log.find("| POV-Ray (external), 1 thread |"), std::string::npos) << log;
    const auto left = tmp.list();
    EXPECT_TRUE(left.empty()) << "left behind in TMPDIR: " << left.front();
}

TEST(BenchPovray, WithoutPovrayOnPathFailsClearlyAndWritesNothing) {
    test::TempDir dir, emptyBin;
    for (const char* ext : {"json", "md", "csv"}) {
        SCOPED_TRACE(ext);
        const std::string out = dir.file(std::string("b.") + ext);
        const std::string cmd = "PATH=" + test::shellQuote(emptyBin.path()) + " " + std::string(SPECULA_BINARY) +
                                " bench " + test::shellQuote(scene()) +
                                " --accel embree --threads 1 --width 16 --height 10 --repeat 1 --vs-povray --out " +
                                test::shellQuote(out) + " 2>&1";
        FILE* p = popen(cmd.c_str(), "r");
        ASSERT_NE(p, nullptr);
        std::string text;
        char buf[4096];
        size_t n;
        while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
        int status = pclose(p);
        ASSERT_TRUE(WIFEXITED(status)) << text;
        EXPECT_EQ(WEXITSTATUS(status), 1) << text;
        EXPECT_NE(text.find("povray"), std::string::npos) << text;
        EXPECT_NE(text.find("apt-get install povray"), std::string::npos) << text;
        EXPECT_EQ(text.find("| embree"), std::string::npos) << "nothing measured: " << text;
        EXPECT_FALSE(test::fileExists(out));
    }
    EXPECT_TRUE(dir.list().empty());
    // The same through the library.
    BenchOptions o;
    o.scenes = {scene()};
    o.vsPovray = true;
    const char* old = std::getenv("PATH");
    std::string saved = old ? old : "";
    setenv("PATH", emptyBin.path().c_str(), 1);
    EXPECT_THROW(runBench(o), Error);
    EXPECT_TRUE(findPovray().empty());
    setenv("PATH", saved.c_str(), 1);
}
