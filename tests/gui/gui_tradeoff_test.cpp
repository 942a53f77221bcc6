// The trade-off panel: a sweep in the background on the scene
// being edited, one plotted point per row with the Pareto front, a click on
// a point applies its settings and re-renders; cancel and bad input.
#include <gtest/gtest.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "app/gui/scene_edits.h"
#include "panels/tradeoff_panel.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

using gui::PlotPoint;

void drawPanel(test::HeadlessImGui& ui, AppState& app, Commands& cmd) {
    ui.frame([&] {
        ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
        ImGui::SetNextWindowSize(ImVec2(900, 700), ImGuiCond_Always);
        tradeoff_panel::draw(app, cmd);
    });
}

int settingValue(const SweepRow& r, const std::string& key) {
    for (const auto& [k, v] : r.varied)
        if (k == key) return std::stoi(v);
    ADD_FAILURE() << "row has no " << key;
    return -1;
}

TEST(GuiTradeoff, SweepOfTheEditedScenePlotsEveryRowAndAClickedPointIsApplied) {
    RenderSettings rs;
    rs.width = 64;
    rs.height = 36;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    // An edit first: the sweep must trace the graph as edited, not the file.
    std::vector<LightNode> lights = findLights(app.doc->root.get());
    ASSERT_GE(lights.size(), 2u);
    Commands cmd;
    cmd.removeLight(lights[0].source.get());
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    const TimingRecord* live = app.history.lastComplete();
    ASSERT_NE(live, nullptr);
    const uint64_t liveRays = live->rays.total();

    app.tradeoff.axes = "depth=1,2\nspp=1,2";
    app.tradeoff.repeat = 1;
    cmd.startSweep();
    s.execute(cmd);
    EXPECT_TRUE(app.tradeoff.error.empty()) << app.tradeoff.error;
    ASSERT_TRUE(s.sweep().wait(300));
    s.update();
    const SweepStatus& st = app.tradeoff.status;
    ASSERT_EQ(st.state, SweepState::Done) << st.message;
    ASSERT_NE(st.result, nullptr);
    const SweepResult& r = *st.result;
    ASSERT_EQ(r.rows.size(), 4u);
    EXPECT_EQ(st.rendersDone, st.rendersTotal);
    EXPECT_EQ(st.rendersTotal, 5 * 2);  // (4 rows + reference) x (warm-up + 1 repeat)
    // The row with the live settings (depth 2, 1 spp) traced exactly the rays the live render did.
    bool foundLive = false;
    for (const SweepRow& row : r.rows)
        if (settingValue(row, "depth") == 2 && settingValue(row, "spp") == 1) {
            foundLive = true;
            EXPECT_EQ(row.rays.total(), liveRays) << "the sweep did not trace the edited scene with the live camera";
        }
    EXPECT_TRUE(foundLive);

    test::HeadlessImGui ui;
    for (int f = 0; f < 3; ++f) drawPanel(ui, app, cmd);
    EXPECT_TRUE(ui.windowDrawn("Trade-off"));
    const TradeoffState& t = app.tradeoff;

    // One point per row, with the row's median time and RMSE; the front is
    // the set of rows no other row beats in both (computed here afresh).
    ASSERT_EQ(t.plot.points.size(), r.rows.size());
    std::vector<size_t> front;
    for (size_t i = 0; i < r.rows.size(); ++i) {
        const PlotPoint& p = t.plot.points[i];
        EXPECT_EQ(p.row, i);
        EXPECT_EQ(p.time, r.rows[i].timeMedian);
        EXPECT_EQ(p.rmse, r.rows[i].error.rmse);
        bool dominated = false;
        for (size_t j = 0; j < r.rows.size(); ++j) {
            const SweepRow &a = r.rows[j], &b = r.rows[i];
            if (j != i && a.timeMedian <= b.timeMedian && a.error.rmse <= b.error.rmse &&
                (a.timeMedian < b.timeMedian || a.error.rmse < b.error.rmse))
                dominated = true;
        }
        EXPECT_EQ(p.pareto, !dominated) << "row " << i;
        if (!dominated) front.push_back(i);
    }
    std::sort(front.begin(), front.end(), [&](size_t a, size_t b) {
        return r.rows[a].timeMedian != r.rows[b].timeMedian ? r.rows[a].timeMedian < r.rows[b].timeMedian
                                                            : r.rows[a].error.rmse < r.rows[b].error.rmse;
    });
    EXPECT_EQ(t.plot.front, front);
    ASSERT_FALSE(front.empty());

    // Drawn inside the plot area, time to the right and error upwards.
    for (const PlotPoint& p : t.plot.points) {
        EXPECT_GE(p.sx, t.plotX0);
        EXPECT_LE(p.sx, t.plotX1);
        EXPECT_GE(p.sy, t.plotY0);
        EXPECT_LE(p.sy, t.plotY1);
    }
    for (const PlotPoint& a : t.plot.points)
        for (const PlotPoint& b : t.plot.points) {
            if (a.time < b.time) EXPECT_LT(a.sx, b.sx);
            if (a.rmse < b.rmse) EXPECT_GT(a.sy, b.sy);
        }

    // Click the point of a row whose settings differ from the live ones, at
    // a place no other point shares: ImGui floors the mouse position, so the
    // mouse lands up to 1.42 px from the point, and no other point may be
    // that close (3 px apart; under a sanitizer the rows' times crowd).
    int k = -1;
    for (size_t i = 0; i < t.plot.points.size() && k < 0; ++i) {
        const SweepRow& row = r.rows[t.plot.points[i].row];
        if (sameSettings(row.settings, app.live)) continue;
        bool alone = true;
        for (size_t j = 0; j < t.plot.points.size(); ++j)
            if (j != i &&
                std::hypot(t.plot.points[j].sx - t.plot.points[i].sx, t.plot.points[j].sy - t.plot.points[i].sy) < 3.f)
                alone = false;
        if (alone) k = int(i);
    }
    ASSERT_GE(k, 0) << "every other point overlaps another on screen";
    const SweepRow& chosen = r.rows[t.plot.points[size_t(k)].row];
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(t.plot.points[size_t(k)].sx, t.plot.points[size_t(k)].sy);
    drawPanel(ui, app, cmd);
    EXPECT_EQ(t.hovered, k);
    EXPECT_EQ(t.applied, -1);
    io.MouseDown[0] = true;
    drawPanel(ui, app, cmd);
    io.MouseDown[0] = false;
    drawPanel(ui, app, cmd);
    EXPECT_EQ(t.applied, k);
    EXPECT_TRUE(sameSettings(app.edit, chosen.settings));
    EXPECT_EQ(app.edit.camera.eye, app.live.camera.eye);  // the camera stays

    // The session applies the settings and re-renders with them.
    const uint64_t jobBefore = s.lastJob();
    s.update();
    EXPECT_NE(s.lastJob(), jobBefore);
    EXPECT_TRUE(sameSettings(app.live, chosen.settings));
    ASSERT_TRUE(s.waitForRender(120));
    const TimingRecord* after = app.history.lastComplete();
    ASSERT_NE(after, nullptr);
    EXPECT_EQ(after->job, s.lastJob());
    EXPECT_EQ(after->settings.depth, settingValue(chosen, "depth"));
    EXPECT_EQ(after->settings.spp, settingValue(chosen, "spp"));
    EXPECT_EQ(after->rays.total(), chosen.rays.total());

    // Opening another scene forgets the sweep: its rows belong to the old one.
    ASSERT_TRUE(s.loadScene(std::string(SPECULA_SOURCE_DIR) + "/scenes/two-mirrors.osgt"));
    s.update();
    EXPECT_EQ(app.tradeoff.status.state, SweepState::Idle);
    EXPECT_TRUE(app.tradeoff.plot.points.empty());
    EXPECT_FALSE(applyPoint(app, 0));
}

TEST(GuiTradeoff, RunsOffTheUiThreadCancelsAndRefusesBadAxes) {
    RenderSettings rs;
    rs.width = 320;
    rs.height = 180;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    Commands cmd;

    for (const char* bad : {"depth=", "nonsense=1,2", "spp=0", "   \n  "}) {
        app.tradeoff.axes = bad;
        EXPECT_FALSE(s.startSweep()) << bad;
        EXPECT_FALSE(app.tradeoff.error.empty()) << bad;
        EXPECT_EQ(s.sweep().status().state, SweepState::Idle) << bad;
    }

    // A sweep far longer than this test: the command returns while it runs.
    app.tradeoff.axes = "spp=1,4,16\ndepth=2,8";
    app.tradeoff.repeat = 5;
    cmd.startSweep();
    s.execute(cmd);
    EXPECT_TRUE(app.tradeoff.error.empty()) << app.tradeoff.error;
    EXPECT_EQ(s.sweep().status().state, SweepState::Running);
    test::HeadlessImGui ui;
    for (int f = 0; f < 3; ++f) {
        s.update();
        drawPanel(ui, app, cmd);
    }
    EXPECT_EQ(app.tradeoff.status.state, SweepState::Running);
    EXPECT_TRUE(cmd.empty()) << "drawing a running sweep queued a command";
    cmd.cancelSweep();
    s.execute(cmd);
    const double t0 = nowSeconds();
    ASSERT_TRUE(s.sweep().wait(60));
    EXPECT_LT(nowSeconds() - t0, 10.0) << "cancel did not stop the sweep";
    s.update();
    EXPECT_EQ(app.tradeoff.status.state, SweepState::Cancelled);
    EXPECT_EQ(app.tradeoff.status.result, nullptr);
    EXPECT_TRUE(app.tradeoff.plot.points.empty());
    drawPanel(ui, app, cmd);
}

// Cancel stops the render in flight, not only between renders: the
// reference (16 spp at 2560x1440, ~59M primary rays: more than a second
// on this machine even when it is idle; at 1280x720 a quiet machine
// finished it inside the wait below) is cut short.
TEST(GuiTradeoff, CancelCutsTheRenderInFlightShort) {
    RenderSettings rs;
    rs.width = 2560;
    rs.height = 1440;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    const TimingRecord* live = s.state().history.lastComplete();
    ASSERT_NE(live, nullptr);
    AppState& app = s.state();
    app.tradeoff.axes = "depth=1,2";
    ASSERT_TRUE(s.startSweep()) << app.tradeoff.error;
    // Past the preparation (the live render's prepare and build, with margin), into the reference render.
    const double tStart = nowSeconds();
    const double margin = std::max(0.5, 3 * (live->times.prepare + live->times.build));
    while (nowSeconds() - tStart < margin) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(s.sweep().status().rendersDone, 0);
    s.sweep().cancel();
    const double t0 = nowSeconds();
    ASSERT_TRUE(s.sweep().wait(120));
    const double stopped = nowSeconds() - t0;
    // One 1 spp frame of this size takes `live->times.render`; the reference is 16 of them.
    EXPECT_LT(stopped, std::max(1.0, 4 * live->times.render)) << "the reference render ran on after cancel";
    EXPECT_EQ(s.sweep().status().state, SweepState::Cancelled);
    EXPECT_EQ(s.sweep().status().rendersDone, 0);
}

}  // namespace
}  // namespace specula::gui

namespace specula::gui {
namespace {

// The panel's "front on" choice (--metric): re-plots the shown sweep on the
// chosen error (higher SSIM and PSNR better) and the next sweep runs with it.
TEST(GuiTradeoff, FrontMetricChoiceReplotsAndDrivesTheNextSweep) {
    RenderSettings rs;
    rs.width = 48;
    rs.height = 28;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    Commands cmd;

    // Row 1: slower, better RMSE and PSNR, worse SSIM and FLIP.
    auto made = std::make_shared<SweepResult>();
    made->rows.resize(2);
    for (int i = 0; i < 2; ++i) {
        made->rows[size_t(i)].settings = app.live;
        made->rows[size_t(i)].varied = {{"depth", std::to_string(i + 1)}};
    }
    made->rows[0].timeMedian = 0.01, made->rows[1].timeMedian = 0.02;
    made->rows[0].error.rmse = 0.05, made->rows[1].error.rmse = 0.01;
    made->rows[0].error.psnr = 26, made->rows[1].error.psnr = 40;
    made->rows[0].error.ssim = 0.95, made->rows[1].error.ssim = 0.90;
    made->rows[0].error.flip = 0.02, made->rows[1].error.flip = 0.04;
    markPareto(made->rows);
    SweepStatus st;
    st.state = SweepState::Done;
    st.result = made;
    TradeoffState& t = app.tradeoff;
    setStatus(t, st);
    test::HeadlessImGui ui;
    drawPanel(ui, app, cmd);
    ASSERT_EQ(t.plot.points.size(), 2u);
    EXPECT_TRUE(t.plot.points[0].pareto && t.plot.points[1].pareto);
    EXPECT_EQ(t.plot.front.size(), 2u);

    setMetric(t, ErrorMetric::Ssim);
    drawPanel(ui, app, cmd);
    EXPECT_EQ(t.plot.metric, ErrorMetric::Ssim);
    EXPECT_TRUE(t.plot.points[0].pareto);
    EXPECT_FALSE(t.plot.points[1].pareto);
    EXPECT_EQ(t.plot.front, std::vector<size_t>{0});
    EXPECT_EQ(t.plot.points[1].error, 0.90);
    EXPECT_LT(t.plot.points[0].sy, t.plot.points[1].sy);  // the higher SSIM is drawn higher
    EXPECT_TRUE(made->rows[1].pareto) << "re-plotting changed the sweep's own rows";

    setMetric(t, ErrorMetric::Flip);
    drawPanel(ui, app, cmd);
    EXPECT_FALSE(t.plot.points[1].pareto);
    EXPECT_GT(t.plot.points[1].error, t.plot.points[0].error);
    EXPECT_GT(t.plot.points[0].sy, t.plot.points[1].sy);  // the lower FLIP is drawn lower

    setMetric(t, ErrorMetric::Psnr);
    EXPECT_TRUE(t.plot.points[1].pareto);

    // The next sweep takes its front on the chosen metric.
    setMetric(t, ErrorMetric::Flip);
    t.axes = "depth=1,2";
    t.repeat = 1;
    cmd.startSweep();
    s.execute(cmd);
    ASSERT_TRUE(t.error.empty()) << t.error;
    ASSERT_TRUE(s.sweep().wait(300));
    s.update();
    ASSERT_EQ(t.status.state, SweepState::Done) << t.status.message;
    const SweepResult& r = *t.status.result;
    EXPECT_EQ(r.metric, ErrorMetric::Flip);
    EXPECT_EQ(t.plot.metric, ErrorMetric::Flip);
    ASSERT_EQ(r.rows.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        const SweepRow &a = r.rows[i], &b = r.rows[1 - i];
        EXPECT_TRUE(std::isfinite(a.error.ssim) && std::isfinite(a.error.flip));
        bool dominated = b.timeMedian <= a.timeMedian && b.error.flip <= a.error.flip &&
                         (b.timeMedian < a.timeMedian || b.error.flip < a.error.flip);
        EXPECT_EQ(a.pareto, !dominated);
        EXPECT_EQ(t.plot.points[i].pareto, !dominated);
        EXPECT_EQ(t.plot.points[i].error, a.error.flip);
    }
    drawPanel(ui, app, cmd);
}

}  // namespace
}  // namespace specula::gui
