// The workbench's background jobs with every accelerator on every bundled
// scene (scenes/*.osgt) at a tiny size, headless: the render controller's
// image and the AOV runner's buffer equal the engine's, and the trade-off
// panel's sweep runner finishes with a row per value. Before that, the case
// that killed the window: Run sweep with the accelerator set to kdtree or
// none on the default scene (the sweep's scene cache moved prepared scenes
// the OSG accelerators referred to by address).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <tuple>

#include "core/base/thread_pool.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

namespace fs = std::filesystem;

RenderSettings tiny(AccelKind accel) {
    RenderSettings s;
    s.width = 24;
    s.height = 16;
    s.threads = 1;  // CTest runs cases side by side
    s.tileSize = 8;
    s.accel = accel;
    return s;
}

std::vector<std::string> bundledScenes() {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(std::string(SPECULA_SOURCE_DIR) + "/scenes"))
        if (e.path().extension() == ".osgt") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

/// Runs the trade-off panel's sweep as its button does and waits for it.
void runPanelSweep(Session& s, const std::string& axes) {
    AppState& app = s.state();
    app.tradeoff.axes = axes;
    app.tradeoff.repeat = 1;
    Commands cmd;
    cmd.startSweep();
    s.execute(cmd);
    ASSERT_TRUE(app.tradeoff.error.empty()) << app.tradeoff.error;
    ASSERT_TRUE(s.sweep().wait(300)) << "the sweep did not finish";
    s.update();
    ASSERT_TRUE(s.waitForRender(120));  // the OSG accelerators' live render restarts after the sweep starts
}

class GuiSweepCrash : public ::testing::TestWithParam<AccelKind> {};

TEST_P(GuiSweepCrash, RunSweepOnTheDefaultSceneFinishes) {
    Session s(tiny(GetParam()));
    test::loadAndRender(s, test::defaultScene());
    runPanelSweep(s, "depth=1,2\naccel=embree,kdtree,none");
    const SweepStatus& st = s.state().tradeoff.status;
    ASSERT_EQ(st.state, SweepState::Done) << st.message;
    ASSERT_NE(st.result, nullptr);
    ASSERT_EQ(st.result->rows.size(), 6u);
    const char* accels[] = {"embree", "kdtree", "none"};
    for (size_t i = 0; i < 6; ++i) {
        EXPECT_STREQ(toString(st.result->rows[i].settings.accel), accels[i % 3]);
        EXPECT_EQ(st.result->rows[i].rays.primary, uint64_t(24 * 16));
    }
    // The workbench lives on: the live render with the same accelerator still equals the engine's.
    std::string why;
    EXPECT_TRUE(test::sameImage(
        s.state().result, test::engineRender(s.state().doc->root.get(), s.state().doc->path, s.state().live), &why))
        << why;
}

INSTANTIATE_TEST_SUITE_P(Accels, GuiSweepCrash, ::testing::Values(AccelKind::KdTree, AccelKind::None),
                         [](const ::testing::TestParamInfo<AccelKind>& i) { return std::string(toString(i.param)); });

// The sweep runner on its own, given a graph (as the session gives it a copy).
TEST(GuiSweepRunner, OsgAcceleratorsOnAGivenGraph) {
    for (AccelKind k : {AccelKind::KdTree, AccelKind::None}) {
        SCOPED_TRACE(toString(k));
        SweepOptions opt;
        opt.scene = test::defaultScene();
        opt.graph = loadSceneFile(opt.scene);
        opt.base = tiny(k);
        opt.axes = {parseSweepAxis("spp=1,2")};
        opt.reference = defaultReference(opt.base);
        opt.repeat = 1;
        SweepRunner runner;
        runner.start(std::move(opt));
        ASSERT_TRUE(runner.wait(300));
        SweepStatus st = runner.status();
        ASSERT_EQ(st.state, SweepState::Done) << st.message;
        ASSERT_EQ(st.result->rows.size(), 2u);
        EXPECT_EQ(st.rendersDone, st.rendersTotal);
        for (const SweepRow& r : st.result->rows) EXPECT_EQ(r.settings.accel, k);
    }
}

using JobCase = std::tuple<std::string, AccelKind>;
class GuiJobsMatrix : public ::testing::TestWithParam<JobCase> {};

std::vector<uint8_t> engineAov(osg::Node* root, const std::string& name, const RenderSettings& s, AovKind kind) {
    PreparedScene ps = prepareSceneGraph(root, name, s);
    ThreadPool pool(s.threads);
    AovBuffers b;
    EXPECT_TRUE(computeAovs(ps.scene, *ps.accel, s, pool, b));
    return toRGB8(aovImage(b, kind, AovEncoding::Display));
}

TEST_P(GuiJobsMatrix, RenderAovAndSweep) {
    const auto& [path, accel] = GetParam();
    Session s(tiny(accel));
    test::loadAndRender(s, path);
    AppState& app = s.state();
    ASSERT_EQ(app.live.accel, accel);

    // The render controller.
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, app.live), &why))
        << "render: " << why;
    const TimingRecord* live = app.history.lastComplete();
    ASSERT_NE(live, nullptr);
    const uint64_t liveRays = live->rays.total();

    // The AOV runner, with the render's accelerator.
    app.view.buffer = AovKind::Normal;
    ASSERT_TRUE(s.waitForAov(120)) << app.log.lastError();
    EXPECT_TRUE(toRGB8(app.aov.shown) == engineAov(app.doc->root.get(), app.doc->path, app.live, AovKind::Normal))
        << "the AOV runner's normals differ from the engine's";
    app.view.buffer.reset();
    s.update();

    // The sweep runner: its 1-spp row is the live render, ray for ray.
    runPanelSweep(s, "spp=1,2");
    const SweepStatus& st = app.tradeoff.status;
    ASSERT_EQ(st.state, SweepState::Done) << st.message;
    ASSERT_EQ(st.result->rows.size(), 2u);
    for (const SweepRow& r : st.result->rows) EXPECT_EQ(r.settings.accel, accel);
    EXPECT_EQ(st.result->rows[0].rays.total(), liveRays);
    EXPECT_EQ(st.result->rows[1].rays.primary, 2 * st.result->rows[0].rays.primary);
}

INSTANTIATE_TEST_SUITE_P(Scenes, GuiJobsMatrix,
                         ::testing::Combine(::testing::ValuesIn(bundledScenes()),
                                            ::testing::Values(AccelKind::Embree, AccelKind::KdTree, AccelKind::None)),
                         [](const ::testing::TestParamInfo<JobCase>& i) {
                             std::string n = fs::path(std::get<0>(i.param)).stem().string();
                             std::replace(n.begin(), n.end(), '-', '_');
                             return n + "_" + toString(std::get<1>(i.param));
                         });

}  // namespace
}  // namespace specula::gui
