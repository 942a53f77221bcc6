// The background renderer: tiles stream in centre first, cancellation, and
// an edit during a render cancelling and restarting it 200 times with
// nothing leaked (run under ThreadSanitizer too: see tests/gui/README).
#include <gtest/gtest.h>

#include <chrono>
#include <osg/Geode>
#include <osg/MatrixTransform>
#include <random>
#include <thread>

#include "app/gui/scene_edits.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

std::shared_ptr<const RenderScene> extractDefault(const RenderSettings& s, osg::ref_ptr<osg::Node>& root) {
    root = loadSceneFile(test::defaultScene());
    std::vector<std::string> w;
    return std::make_shared<const RenderScene>(extractScene(root.get(), test::defaultScene(), extractOptionsFor(s), w));
}

TEST(GuiController, TilesStreamInAndAssembleTheEngineImage) {
    RenderSettings s;
    s.width = 100;
    s.height = 60;
    s.tileSize = 8;
    osg::ref_ptr<osg::Node> root;
    RenderController c;
    RenderJob job;
    job.scene = extractDefault(s, root);
    job.settings = s;
    job.geometryGeneration = 1;
    c.submit(job);
    Image img;
    std::vector<TileRect> rects;
    // Poll as the UI does while it renders.
    while (c.busy()) {
        c.takeDirty(img, rects);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(c.waitIdle(10));
    c.takeDirty(img, rects);
    EXPECT_EQ(c.progress().state, RenderState::Done);
    // A loaded machine may finish the render before the first poll: the
    // first take is then the whole (resized) image. A second pass at the same
    // size streams tile by tile whatever the timing: every tile a rectangle.
    std::vector<PassReport> firstReports = c.takeReports();
    ASSERT_EQ(firstReports.size(), 1u);
    job.geometryGeneration = 1;
    c.submit(job);
    ASSERT_TRUE(c.waitIdle(10));
    std::vector<TileRect> second;
    c.takeDirty(img, second);
    const size_t tiles =
        size_t((s.width + s.tileSize - 1) / s.tileSize) * size_t((s.height + s.tileSize - 1) / s.tileSize);
    EXPECT_EQ(second.size(), tiles);
    for (const TileRect& r : second) EXPECT_LE((r.x1 - r.x0) * (r.y1 - r.y0), s.tileSize * s.tileSize);
    rects.insert(rects.end(), second.begin(), second.end());
    // Every pixel covered by some rectangle, and the image is the engine's.
    std::vector<int> covered(size_t(s.width * s.height), 0);
    for (const TileRect& r : rects)
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x) covered[size_t(y * s.width + x)] = 1;
    EXPECT_EQ(std::count(covered.begin(), covered.end(), 0), 0);
    std::string why;
    EXPECT_TRUE(test::sameImage(img, test::engineRender(root.get(), test::defaultScene(), s), &why)) << why;
    const std::vector<PassReport>& reports = firstReports;
    EXPECT_TRUE(reports[0].completed);
    EXPECT_FALSE(reports[0].accelReused);
    EXPECT_EQ(reports[0].rays.primary, uint64_t(s.width * s.height));
}

TEST(GuiController, ReusesTheBvhOnlyForTheSameGeometry) {
    RenderSettings s;
    s.width = 32;
    s.height = 18;
    osg::ref_ptr<osg::Node> root;
    auto scene = extractDefault(s, root);
    RenderController c;
    RenderJob job;
    job.scene = scene;
    job.settings = s;
    job.geometryGeneration = 7;
    c.submit(job);
    ASSERT_TRUE(c.waitIdle(30));
    c.submit(job);
    ASSERT_TRUE(c.waitIdle(30));
    EXPECT_EQ(c.buildCount(), 1u);
    job.geometryGeneration = 8;
    c.submit(job);
    ASSERT_TRUE(c.waitIdle(30));
    EXPECT_EQ(c.buildCount(), 2u);
    std::vector<PassReport> r = c.takeReports();
    ASSERT_EQ(r.size(), 3u);
    EXPECT_FALSE(r[0].accelReused);
    EXPECT_TRUE(r[1].accelReused);
    EXPECT_EQ(r[1].times.build, 0.0);
    EXPECT_FALSE(r[2].accelReused);
    // sameGeometry: a copy is the same, a moved vertex is not.
    RenderScene moved = *scene;
    EXPECT_TRUE(sameGeometry(*scene, moved));
    moved.positions[0].x += 1e-3f;
    EXPECT_FALSE(sameGeometry(*scene, moved));
}

TEST(GuiController, CancelStopsBetweenTiles) {
    RenderSettings s;
    s.width = 640;
    s.height = 360;
    s.spp = 16;  // long enough to be cancelled in flight
    osg::ref_ptr<osg::Node> root;
    RenderController c;
    RenderJob job;
    job.scene = extractDefault(s, root);
    job.settings = s;
    c.submit(job);
    const double deadline = nowSeconds() + 30;
    while (c.progress().tilesDone == 0 && nowSeconds() < deadline)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    c.cancel();
    ASSERT_TRUE(c.waitIdle(30));
    RenderProgress p = c.progress();
    EXPECT_EQ(p.state, RenderState::Cancelled);
    EXPECT_LT(p.tilesDone, p.tilesTotal);
    std::vector<PassReport> r = c.takeReports();
    ASSERT_EQ(r.size(), 1u);
    EXPECT_FALSE(r[0].completed);
}

/// A small untextured scene (extraction takes well under a millisecond, so
/// 200 edits stay fast): a floor, a wall, a mirror, a box of quads, two lights.
osg::ref_ptr<osg::Group> smallScene(osg::Light*& editable) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    auto addQuad = [&](osg::ref_ptr<osg::Geometry> g, osg::Matrix m, osg::Vec4 diffuse) {
        auto* xf = new osg::MatrixTransform(m);
        auto* geode = new osg::Geode;
        geode->addDrawable(g.get());
        geode->getOrCreateStateSet()->setAttribute(
            specula::test::makeMaterial({0.2f, 0.2f, 0.2f, 1}, diffuse, {0.5f, 0.5f, 0.5f, 1}, 20));
        xf->addChild(geode);
        root->addChild(xf);
        return geode;
    };
    addQuad(specula::test::makeQuad(-2, -2, 2, 2, 0), osg::Matrix::identity(), {0.8f, 0.8f, 0.8f, 1});
    addQuad(specula::test::makeQuad(-2, -2, 2, 2, 0),
            osg::Matrix::rotate(osg::PI_2, 1, 0, 0) * osg::Matrix::translate(0, 2, 0), {0.6f, 0.7f, 0.9f, 1});
    osg::Geode* mirror =
        addQuad(specula::test::makeQuad(-0.8f, -0.8f, 0.8f, 0.8f, 0),
                osg::Matrix::rotate(osg::PI_2, 0, 1, 0) * osg::Matrix::translate(1.5f, 0, 1), {0.1f, 0.1f, 0.1f, 1});
    setPhotorealismValue(*mirror, "reflectiveColor", "0.8 0.8 0.8");
    for (int k = 0; k < 4; ++k)
        addQuad(specula::test::makeQuad(-0.4f, -0.4f, 0.4f, 0.4f, 0.4f),
                osg::Matrix::rotate(osg::PI_2 * k, 0, 0, 1) * osg::Matrix::translate(-0.5f, 0, 0.1f),
                {0.9f, 0.3f, 0.2f, 1});
    osg::StateSet* ss = root->getOrCreateStateSet();
    auto l1 =
        specula::test::makeLight(1, {1, -2, 3, 1}, {0.7f, 0.7f, 0.7f, 1}, {0.5f, 0.5f, 0.5f, 1}, {0, 0, 0, 1}, ss);
    auto l2 =
        specula::test::makeLight(2, {-0.3f, 0.5f, 0.6f, 0}, {0.3f, 0.3f, 0.3f, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, ss);
    root->addChild(l1);
    root->addChild(l2);
    editable = l1->getLight();
    return root;
}

TEST(GuiController, EditDuringRenderCancelsAndRestarts200Times) {
    RenderSettings rs;
    rs.width = 480;
    rs.height = 270;
    Session s(rs);
    osg::Light* light = nullptr;
    ASSERT_TRUE(s.openGraph(smallScene(light), "small-scene"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    std::vector<std::weak_ptr<const RenderScene>> scenes;
    std::mt19937 rng(12345);
    const uint64_t builds = s.controller().buildCount();
    for (int i = 0; i < 200; ++i) {
        light->setDiffuse(osg::Vec4(0.2f + 0.004f * float(i), 0.5f, 0.5f, 1.f));
        Commands cmd;
        cmd.sceneEdited(EditScope::Shading);
        s.execute(cmd);
        scenes.push_back(app.scene);
        s.update();
        if (i % 2 == 0) {
            // Every other edit waits for tiles of this render to arrive, so
            // the next one lands mid-render whatever the machine's speed.
            const double until = nowSeconds() + 0.5;
            for (;;) {
                RenderProgress p = s.controller().progress();
                if (p.job == s.lastJob() && (p.tilesDone > 0 || p.state == RenderState::Done)) break;
                if (nowSeconds() > until) break;
                std::this_thread::sleep_for(std::chrono::microseconds(100));
            }
        } else {
            // The others at random points: before the first tile, mid-render, after.
            std::this_thread::sleep_for(std::chrono::microseconds(rng() % 3000));
        }
    }
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.progress.state, RenderState::Done);
    EXPECT_EQ(app.progress.job, s.lastJob());
    EXPECT_EQ(s.controller().buildCount(), builds) << "light edits rebuilt the BVH";
    size_t cancelled = 0, completed = 0;
    for (const TimingRecord& r : app.history.records()) (r.completed ? completed : cancelled)++;
    EXPECT_GE(cancelled, 20u) << "too few edits landed during a render";
    // The last image is exactly the engine's render of the final graph.
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, rs), &why)) << why;
    // Nothing kept: every superseded extraction has been released.
    s.controller().releaseRetired();
    size_t alive = 0;
    for (const auto& w : scenes) alive += w.expired() ? 0 : 1;
    EXPECT_EQ(alive, 1u) << "extractions still referenced after their renders ended";
    std::printf("[   info   ] 200 edits: %zu renders cancelled, %zu completed\n", cancelled, completed);
}

}  // namespace
}  // namespace specula::gui
