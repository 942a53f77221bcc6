// The Timings panel's benchmark: the table `specula bench` writes (same
// columns, chosen configurations, repeats, median and min-max), with the
// camera and every setting recorded; the job log stays a separate export.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/gui/file_actions.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

std::string readText(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string firstLine(const std::string& text) {
    return text.substr(0, text.find('\n'));
}

/// The Markdown table's header line.
std::string tableHeader(const std::string& md) {
    std::istringstream in(md);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("| configuration", 0) == 0) return line;
    return "";
}

TEST(GuiBenchExport, WritesTheBenchTableForTheChosenConfigurations) {
    RenderSettings rs;
    rs.width = 48;
    rs.height = 27;
    rs.depth = 3;
    Session s(rs);
    const std::string scene = std::string(SPECULA_SOURCE_DIR) + "/scenes/glass.osgt";
    test::loadAndRender(s, scene);
    AppState& app = s.state();
    // Nothing benched yet: no table to export.
    const std::string dir = test::tempDir("bench-export");
    EXPECT_NE(runFileAction(s, FileAction::ExportBench, dir + "/none.md"), "");

    app.bench.embree = true;
    app.bench.kdtree = true;
    app.bench.none = false;
    app.bench.threads = "1,2";
    app.bench.repeat = 2;
    Commands cmd;
    cmd.startBench();
    s.execute(cmd);
    ASSERT_TRUE(s.benchRunner().wait(300)) << "the benchmark did not finish";
    s.update();
    ASSERT_EQ(app.bench.status.state, BenchState::Done) << app.bench.status.message;
    ASSERT_NE(app.bench.status.report, nullptr);
    const BenchReport& rep = *app.bench.status.report;
    ASSERT_EQ(rep.rows.size(), 4u);  // 2 accelerators x 2 thread counts
    EXPECT_EQ(rep.repeat, 2);
    for (const BenchRow& r : rep.rows) {
        EXPECT_EQ(r.runs, 2) << r.label;
        EXPECT_LE(r.total.min, r.total.median) << r.label;
        EXPECT_LE(r.total.median, r.total.max) << r.label;
        EXPECT_EQ(r.settings.depth, 3);
        EXPECT_EQ(r.settings.width, 48);
    }
    EXPECT_EQ(rep.rows[0].label, "embree, 1 thread");
    EXPECT_EQ(rep.rows[3].label, "kdtree, 2 threads");

    const std::string md = dir + "/gui.md", csv = dir + "/gui.csv", json = dir + "/gui.json";
    ASSERT_EQ(runFileAction(s, FileAction::ExportBench, md), "");
    ASSERT_EQ(runFileAction(s, FileAction::ExportBench, csv), "");
    ASSERT_EQ(runFileAction(s, FileAction::ExportBench, json), "");
    const std::string mdText = readText(md);
    // The camera and every setting are recorded, and the command that measures the same.
    EXPECT_NE(mdText.find("Camera (the scene's home view): eye ("), std::string::npos) << mdText;
    EXPECT_NE(mdText.find("\"fresnel\""), std::string::npos) << mdText;
    EXPECT_NE(mdText.find(" bench "), std::string::npos);
    EXPECT_NE(mdText.find("--accel embree,kdtree --threads 1,2 --repeat 2"), std::string::npos) << mdText;
    const nlohmann::json j = nlohmann::json::parse(readText(json));
    EXPECT_EQ(j["tool"], "specula bench");
    EXPECT_EQ(j["rows"].size(), 4u);
    EXPECT_EQ(j["rows"][0]["stages_s"]["total"].size(), 3u);  // median, min, max

    // The same columns as the CLI's table.
    const std::string cliMd = dir + "/cli.md", cliCsv = dir + "/cli.csv";
    for (const std::string& out : {cliMd, cliCsv}) {
        const std::string line = std::string(SPECULA_BINARY) + " bench '" + scene +
                                 "' --accel embree --threads 1 --repeat 1 --width 16 --height 9 --quiet --out " + out +
                                 " >/dev/null";
        ASSERT_EQ(std::system(line.c_str()), 0) << line;
    }
    EXPECT_EQ(firstLine(readText(csv)), firstLine(readText(cliCsv)));
    ASSERT_FALSE(tableHeader(readText(cliMd)).empty());
    EXPECT_EQ(tableHeader(mdText), tableHeader(readText(cliMd)));

    // The job log is its own export: every pass, not the table.
    const std::string log = dir + "/jobs.csv";
    ASSERT_EQ(runFileAction(s, FileAction::ExportJobLog, log), "");
    EXPECT_NE(firstLine(readText(log)), firstLine(readText(cliCsv)));
}

TEST(GuiBenchExport, ABadChoiceIsRefusedWithAReason) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 18;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    app.bench.threads = "1,x";
    EXPECT_FALSE(s.startBench());
    EXPECT_NE(app.bench.error.find("'x'"), std::string::npos) << app.bench.error;
    app.bench.threads = "1";
    app.bench.embree = app.bench.kdtree = app.bench.none = false;
    EXPECT_FALSE(s.startBench());
    EXPECT_FALSE(app.bench.error.empty());
}

}  // namespace
}  // namespace specula::gui
