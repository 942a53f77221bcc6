// The workbench's copies of the graph keep its sharing (core/scene/graph_copy.h):
// on an instanced scene, undo, redo and history jumps of light, material and
// camera steps leave the live graph instanced (the same instances, the same
// unique triangles), and the sweep and the benchmark trace the instanced
// scene, not a flattened copy (a memory budget the flattened form exceeds
// lets them finish).
#include <gtest/gtest.h>

#include <osg/MatrixTransform>

#include "app/gui/scene_edits.h"
#include "core/scene/graph_counts.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

constexpr int kCopies = 24;

RenderSettings small() {
    RenderSettings s;
    s.width = 96;
    s.height = 54;
    s.depth = 3;
    return s;
}

/// kCopies transforms of one sphere's Geode over a floor, with a light.
osg::ref_ptr<osg::Group> copies() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball =
        specula::test::geodeOf(specula::test::makeSphere({0, 0, 0}, 1.f, 16, 10).get(), "ball");
    for (int i = 0; i < kCopies; ++i) {
        osg::ref_ptr<osg::MatrixTransform> t =
            new osg::MatrixTransform(osg::Matrixd::translate(2.5 * (i % 6) - 6.25, 0, 2.5 * (i / 6) - 3.75));
        t->setName("copy" + std::to_string(i));
        t->addChild(ball.get());
        root->addChild(t.get());
    }
    root->addChild(specula::test::geodeOf(specula::test::makeQuad(-9, -9, 9, 9, -5).get(), "floor").get());
    root->addChild(specula::test::makeLight(1, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                            root->getOrCreateStateSet())
                       .get());
    return root;
}

struct Shape {
    GraphCounts counts;
    size_t instances = 0, protoTriangles = 0, flatTriangles = 0;
};

Shape shapeOf(Session& s) {
    AppState& app = s.state();
    Shape sh;
    sh.counts = countGraph(app.doc->root.get());
    sh.instances = app.scene->instances.size();
    sh.protoTriangles = app.scene->protoTriangles.size();
    sh.flatTriangles = app.scene->triangleCount();
    return sh;
}

void expectInstanced(Session& s, const Shape& opened, const std::string& what) {
    const Shape now = shapeOf(s);
    EXPECT_EQ(now.counts.instances, opened.counts.instances) << what << ": the live graph lost its sharing";
    EXPECT_EQ(now.counts.trianglesUnique, opened.counts.trianglesUnique) << what;
    EXPECT_EQ(now.counts.trianglesDrawn, opened.counts.trianglesDrawn) << what;
    EXPECT_EQ(now.counts.sharedSubgraphs, 1u) << what;
    EXPECT_EQ(now.instances, size_t(kCopies)) << what << ": extraction flattened the copies";
    EXPECT_EQ(now.protoTriangles, opened.protoTriangles) << what;
    EXPECT_EQ(now.flatTriangles, opened.flatTriangles) << what;
    // The history's snapshots are instanced too (each one is what a restore copies).
    for (size_t k = 0; k < s.state().edits.entries().size(); ++k)
        EXPECT_EQ(countGraph(s.state().edits.entries()[k].graph.get()).instances, opened.counts.instances)
            << what << ": history step " << k;
}

void run(Session& s, const std::function<void(Commands&)>& f, const std::string& what) {
    Commands cmd;
    f(cmd);
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60)) << what;
    ASSERT_EQ(s.state().progress.state, RenderState::Done) << what << ": " << s.state().progress.error;
}

TEST(GuiShare, UndoRedoAndHistoryStepsKeepAnInstancedSceneInstanced) {
    Session s(small());
    ASSERT_TRUE(s.openGraph(copies(), "copies"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    ASSERT_EQ(app.scene->instances.size(), size_t(kCopies));
    const Shape opened = shapeOf(s);
    ASSERT_EQ(opened.counts.instances, uint64_t(kCopies));
    std::vector<Image> images{app.result};

    run(
        s,
        [&](Commands& cmd) {
            test::lightNumber(app, 1)->setDiffuse({1.0f, 0.3f, 0.2f, 1});
            cmd.sceneEdited(EditScope::Shading, "light");
        },
        "light");
    images.push_back(app.result);
    run(
        s,
        [&](Commands& cmd) {
            const DrawableRecord* d = test::drawableNamed(app, "ball");
            ASSERT_NE(d, nullptr);
            const osg::NodePath& path = test::linkOf(app, d).nodePath;
            osg::Material* m = effectiveMaterial(path).material;
            if (!m) m = addMaterial(path);
            m->setDiffuse(osg::Material::FRONT_AND_BACK, {0.1f, 0.9f, 0.3f, 1});
            cmd.sceneEdited(EditScope::Shading, "material");
        },
        "material");
    images.push_back(app.result);
    CameraDef c = app.scene->camera;
    c.eye = c.eye + Vec3(0.5f, -0.3f, 0.4f);
    s.setUserCamera(c);
    ASSERT_TRUE(s.waitForRender(60));
    images.push_back(app.result);
    ASSERT_EQ(app.edits.entries().size(), 4u);
    expectInstanced(s, opened, "after the edits");

    std::string why;
    for (size_t k = 3; k-- > 0;) {
        run(
            s, [](Commands& cmd) { cmd.undo(); }, "undo");
        EXPECT_TRUE(test::sameImage(app.result, images[k], &why)) << "undo to step " << k << ": " << why;
        expectInstanced(s, opened, "undo to step " + std::to_string(k));
    }
    // The camera step from the opened file: its graph is the material step's, copied.
    ASSERT_TRUE(s.jumpToHistory(3));
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, images[3], &why)) << "jump to the camera step: " << why;
    expectInstanced(s, opened, "jump to the camera step");
    ASSERT_TRUE(s.jumpToHistory(1));
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, images[1], &why)) << "jump to the light step: " << why;
    expectInstanced(s, opened, "jump to the light step");
    run(
        s, [](Commands& cmd) { cmd.redo(); }, "redo");
    EXPECT_TRUE(test::sameImage(app.result, images[2], &why)) << "redo of the material: " << why;
    expectInstanced(s, opened, "redo of the material");
    // An edit after the restores edits the live (instanced) graph, not a snapshot.
    const size_t steps = app.edits.entries().size();
    run(
        s,
        [&](Commands& cmd) {
            test::lightNumber(app, 1)->setDiffuse({0.2f, 0.2f, 1.0f, 1});
            cmd.sceneEdited(EditScope::Shading, "light");
        },
        "light again");
    EXPECT_EQ(app.edits.entries().size(), steps);  // the camera step went; this one came
    EXPECT_FALSE(test::sameImage(app.result, images[2]));
    expectInstanced(s, opened, "an edit after the restores");
}

/// Sets the memory budget for the test's length, back to the default after.
struct BudgetScope {
    explicit BudgetScope(uint64_t bytes) { setMemoryBudgetDefault(bytes); }
    ~BudgetScope() { setMemoryBudgetDefault(0); }
};

TEST(GuiShare, TheSweepAndTheBenchmarkTraceTheInstancedScene) {
    osg::ref_ptr<osg::Group> root = copies();
    const GraphCounts counts = countGraph(root.get());
    // A budget the instanced form fits in four times over and the flattened form exceeds.
    const uint64_t budget = 4 * estimateInstancedBytes(counts);
    ASSERT_GT(estimateFlattenedBytes(counts), budget);
    BudgetScope scope(budget);
    Session s(small());
    ASSERT_TRUE(s.openGraph(root, "copies"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    ASSERT_EQ(app.progress.state, RenderState::Done) << app.progress.error;
    ASSERT_EQ(app.scene->instances.size(), size_t(kCopies));

    app.tradeoff.axes = "depth=1,2";
    app.tradeoff.repeat = 1;
    Commands cmd;
    cmd.startSweep();
    s.execute(cmd);
    EXPECT_TRUE(app.tradeoff.error.empty()) << app.tradeoff.error;
    ASSERT_TRUE(s.sweep().wait(300));
    s.update();
    EXPECT_EQ(app.tradeoff.status.state, SweepState::Done) << app.tradeoff.status.message;

    app.bench.embree = true;
    app.bench.kdtree = false;
    app.bench.none = false;
    app.bench.threads = "1";
    app.bench.repeat = 1;
    cmd.startBench();
    s.execute(cmd);
    ASSERT_TRUE(s.benchRunner().wait(300)) << "the benchmark did not finish";
    s.update();
    EXPECT_EQ(app.bench.status.state, BenchState::Done) << app.bench.status.message;
}

}  // namespace
}  // namespace specula::gui
