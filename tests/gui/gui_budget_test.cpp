// The workbench's time budget: a budget job renders the chosen settings as a
// preview that always completes, then refines at full size until the budget
// is spent, keeping the best image so far (each tile the full render's if it
// finished in time, else the preview's); and the view copied as a command
// line carries the budget.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/gui/command_line.h"
#include "app/gui/render_controller.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

struct TileCount {
    int full = 0;     // the full render's, where that differs from the preview
    int preview = 0;  // the preview's, where that differs from the full render
    int same = 0;     // tiles where the two agree (the background)
};

/// Every tile of `img` is exactly `full`'s or exactly `preview` enlarged as the
/// workbench shows it (each preview pixel over scale x scale pixels); false,
/// with the first mismatch in `why`, when a tile is neither.
bool countTiles(const Image& img, const Image& full, const Image& preview, int scale, int tileSize, TileCount& n,
                std::string& why) {
    for (const TileRect& t : centreFirstTiles(img.width, img.height, tileSize)) {
        bool isFull = true, isPreview = true;
        for (int y = t.y0; y < t.y1; ++y)
            for (int x = t.x0; x < t.x1; ++x) {
                const Vec3 v = img.at(x, y), f = full.at(x, y), p = preview.at(x / scale, y / scale);
                isFull = isFull && v.x == f.x && v.y == f.y && v.z == f.z;
                isPreview = isPreview && v.x == p.x && v.y == p.y && v.z == p.z;
            }
        if (!isFull && !isPreview) {
            why = "tile at " + std::to_string(t.x0) + "," + std::to_string(t.y0) +
                  " is neither the full render's nor the preview's";
            return false;
        }
        (isFull && isPreview ? n.same : isFull ? n.full : n.preview)++;
    }
    return true;
}

TEST(GuiBudget, RefinementStopsAtTheBudgetWithTheBestImageSoFar) {
    const std::string cache = test::tempDir("budget-cache");
    setenv("SPECULA_CACHE_DIR", cache.c_str(), 1);
    RenderSettings s;
    s.width = 120;  // divisible by the preview scale: the preview sees the same camera
    s.height = 72;
    s.tileSize = 8;
    s.threads = 2;
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::defaultScene());
    std::vector<std::string> warnings;
    RenderJob job;
    job.scene = std::make_shared<const RenderScene>(
        extractScene(root.get(), test::defaultScene(), extractOptionsFor(s), warnings));
    job.settings = s;
    job.geometryGeneration = 1;
    RenderController c;
    Image img;
    std::vector<TileRect> rects;
    const int scale = RenderController::kLowResScale;
    const int tiles = int(centreFirstTiles(s.width, s.height, s.tileSize).size());
    // A budget spent before the refinement starts, one below the cheapest render (mostly stopped
    // part way), one about the size of a render, and one never spent.
    for (double budget : {1e-3, 1.0, 30.0, 1e7}) {
        SCOPED_TRACE("budget " + std::to_string(budget) + " ms");
        job.budgetMs = budget;
        c.submit(job);
        ASSERT_TRUE(c.waitIdle(300));
        c.takeDirty(img, rects);
        const RenderProgress progress = c.progress();
        const std::vector<PassReport> reports = c.takeReports();
        EXPECT_EQ(progress.state, RenderState::Done) << "a budget stop is a finished render, not a cancelled one";
        EXPECT_NE(progress.budget.find("predicted"), std::string::npos) << progress.budget;
        ASSERT_EQ(reports.size(), 2u) << "the preview and the refinement";
        ASSERT_EQ(reports[0].passScale, scale);
        EXPECT_TRUE(reports[0].completed) << "the preview always completes";
        ASSERT_EQ(reports[1].passScale, 1);
        EXPECT_EQ(progress.budgetStopped, !reports[1].completed);
        // Both passes use the chosen settings; the budget changes nothing else.
        EXPECT_EQ(reports[0].settings.depth, reports[1].settings.depth);
        EXPECT_EQ(reports[0].settings.spp, reports[1].settings.spp);
        EXPECT_EQ(reports[1].settings.width, s.width);
        EXPECT_EQ(reports[1].settings.tileSize, s.tileSize);
        const Image preview = test::engineRender(root.get(), test::defaultScene(), reports[0].settings);
        const Image full = test::engineRender(root.get(), test::defaultScene(), reports[1].settings);
        ASSERT_EQ(preview.width, s.width / scale);
        std::string why;
        TileCount n;
        ASSERT_TRUE(countTiles(img, full, preview, scale, s.tileSize, n, why)) << why;
        ASSERT_GE(n.full + n.preview, tiles / 5) << "the scene should differ between preview and full size";
        if (budget < 1) {
            EXPECT_TRUE(progress.budgetStopped);
            EXPECT_EQ(n.full, 0) << "the budget was spent before the refinement: the preview stays";
            EXPECT_EQ(reports[1].rays.primary, 0u);
        } else if (budget > 1e6) {
            EXPECT_FALSE(progress.budgetStopped);
            EXPECT_EQ(n.preview, 0) << "an unspent budget refines every tile";
        } else if (reports[1].completed) {
            EXPECT_EQ(n.preview, 0);
        } else {
            // Stopped part way: every tile is the full render's or the preview's (countTiles), and
            // the stop may land after the last tile was written but before the pass was marked
            // complete (seen under ASan), so no count of preview tiles is owed.
            EXPECT_LE(n.full, tiles);
        }
        std::cout << "[budget] " << budget << " ms: " << n.full << " tiles refined, " << n.preview
                  << " left as the preview, " << n.same << " alike; " << progress.budget << "\n";
    }
    unsetenv("SPECULA_CACHE_DIR");
}

TEST(GuiBudget, CopiedCommandLineCarriesTheBudget) {
    const std::string cache = test::tempDir("budget-cli-cache");
    setenv("SPECULA_CACHE_DIR", cache.c_str(), 1);
    RenderSettings small;
    small.width = 96;
    small.height = 60;
    Session s(small);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    app.program = SPECULA_BINARY;
    const std::string out = test::tempDir("budget-cli") + "/view.png";
    EXPECT_EQ(viewCommandLine(app, out).find("--budget-ms"), std::string::npos) << "no budget, no flag";
    app.budgetMs = 250;
    s.update();  // applies the budget: a new render, calibrated for it
    ASSERT_TRUE(s.waitForRender(300));
    ASSERT_EQ(app.liveBudgetMs, 250);
    const std::string line = viewCommandLine(app, out);
    ASSERT_NE(line.find(" --budget-ms 250 "), std::string::npos) << line;
    const std::string timings = test::tempDir("budget-cli") + "/t.json";
    ASSERT_EQ(std::system((line + " --timings " + timings + " >/dev/null").c_str()), 0) << line;
    std::ifstream in(timings);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["budget_ms"].get<double>(), 250);
    // The command's calibration is the workbench's: the same scene, size, threads and settings.
    EXPECT_TRUE(j["budget_calibration"]["cached"].get<bool>()) << j["budget_calibration"].dump();
    unsetenv("SPECULA_CACHE_DIR");
}

}  // namespace
}  // namespace specula::gui
