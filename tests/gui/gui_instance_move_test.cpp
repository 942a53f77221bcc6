// Transform edits that move instances only (Session::applyTransformEdit):
// the render scene is updated, not re-extracted, the render thread builds a
// new top level over the same bottom levels (counted by the accelerator
// itself), and the image is the one a fresh load of the edited graph gives.
// A mirror reached by one path gets there from its second move on; a scene
// without instances re-extracts every time and says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <osg/MatrixTransform>

#include "app/gui/scene_edits.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

RenderSettings small() {
    return test::sized(160, 90);
}

/// Eight copies of one sphere ("copy0" .. "copy7") over a floor, with a light.
osg::ref_ptr<osg::Group> copies() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball =
        specula::test::geodeOf(specula::test::makeSphere({0, 0, 0}, 1.f, 16, 10).get(), "ball");
    for (int i = 0; i < 8; ++i) {
        osg::ref_ptr<osg::MatrixTransform> t =
            new osg::MatrixTransform(osg::Matrixd::translate(2.5 * (i % 4) - 3.75, 0, 2.5 * (i / 4) - 1.25));
        t->setName("copy" + std::to_string(i));
        t->addChild(ball.get());
        if (i == 5) t->addDescription("Photorealism: Material.reflectiveColor 0.7 0.7 0.7");
        root->addChild(t.get());
    }
    root->addChild(specula::test::geodeOf(specula::test::makeQuad(-8, -8, 8, 8, -2.5).get(), "floor").get());
    root->addChild(specula::test::makeLight(1, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                            root->getOrCreateStateSet())
                       .get());
    return root;
}

void move(Session& s, osg::MatrixTransform* t, const osg::Vec3d& by) {
    Commands cmd;
    cmd.editTransform(t, t->getMatrix() * osg::Matrixd::translate(by), "transform");
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_EQ(s.state().progress.state, RenderState::Done) << s.state().progress.error;
}

void expectFreshImage(Session& s, const std::string& what) {
    AppState& app = s.state();
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, app.live), &why))
        << what << ": not the image of the edited graph loaded afresh: " << why;
}

TEST(GuiInstanceMove, ATransformEditOnAnInstancedSceneRebuildsNoBottomLevelBvh) {
    Session s(small());
    osg::ref_ptr<osg::Group> root = copies();
    ASSERT_TRUE(s.openGraph(root, "copies"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    ASSERT_EQ(app.scene->instances.size(), 8u);
    const Image before = app.result;
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "copy6");
    ASSERT_NE(t, nullptr);
    std::vector<osg::Matrixd> earlier;
    for (int k = 0; k < 3; ++k) {  // a drag: several moves
        earlier.push_back(t->getMatrix());
        move(s, t, osg::Vec3d(0.3, -0.2, 0.25));
        const EditCost& e = app.lastEdit;
        EXPECT_EQ(e.job, s.lastJob());
        EXPECT_TRUE(e.instanceUpdate) << "move " << k << " re-extracted: " << e.fullReason;
        EXPECT_FALSE(e.reextracted);
        EXPECT_TRUE(e.geometryChanged);
        ASSERT_TRUE(e.known);
        EXPECT_EQ(e.bottomLevelBuilds, 0u) << "move " << k << " rebuilt a bottom-level BVH";
        EXPECT_EQ(e.topLevelCommits, 1u);
        EXPECT_EQ(e.bvhBuilds, 1u);
        expectFreshImage(s, "move " + std::to_string(k));
    }
    EXPECT_FALSE(test::sameImage(app.result, before)) << "the moves changed nothing";
    // Undo and redo set the matrix back on the same node and move instances
    // only (the moves may be one coalesced step: a drag).
    const osg::Matrixd last = t->getMatrix();
    for (const char* step : {"undo", "redo"}) {
        ASSERT_TRUE(std::string(step) == "undo" ? s.undo() : s.redo()) << step;
        ASSERT_TRUE(s.waitForRender(60));
        EXPECT_EQ(test::transformNamed(app.doc->root.get(), "copy6"), t) << step << " replaced the graph";
        if (std::string(step) == "undo")
            EXPECT_NE(std::find(earlier.begin(), earlier.end(), t->getMatrix()), earlier.end()) << "undo";
        else
            EXPECT_EQ(t->getMatrix(), last) << "redo";
        EXPECT_TRUE(app.lastEdit.instanceUpdate) << step << ": " << app.lastEdit.fullReason;
        ASSERT_TRUE(app.lastEdit.known);
        EXPECT_EQ(app.lastEdit.bottomLevelBuilds, 0u) << step << " rebuilt a bottom-level BVH";
        EXPECT_EQ(app.lastEdit.topLevelCommits, 1u) << step;
        expectFreshImage(s, step);
    }
}

TEST(GuiInstanceMove, AMirrorMovedTwiceIsReextractedOnceThenMovesInstancesOnly) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "Mirror.xform");
    ASSERT_NE(t, nullptr);
    const double d = 0.02 * double(app.scene->boundRadius);
    move(s, t, osg::Vec3d(d, 0, 0));
    EXPECT_TRUE(app.lastEdit.reextracted);
    EXPECT_FALSE(app.lastEdit.instanceUpdate);
    EXPECT_EQ(app.lastEdit.fullReason, "the scene has no instances");  // nothing in it is shared
    ASSERT_TRUE(app.lastEdit.known);
    EXPECT_GE(app.lastEdit.bottomLevelBuilds, 2u) << "the mirror should be a bottom level of its own now";
    expectFreshImage(s, "first move");
    for (int k = 0; k < 2; ++k) {
        move(s, t, osg::Vec3d(k ? -d : d, 0, 0));
        EXPECT_TRUE(app.lastEdit.instanceUpdate) << app.lastEdit.fullReason;
        EXPECT_FALSE(app.lastEdit.reextracted);
        ASSERT_TRUE(app.lastEdit.known);
        EXPECT_EQ(app.lastEdit.bottomLevelBuilds, 0u);
        EXPECT_EQ(app.lastEdit.topLevelCommits, 1u);
        expectFreshImage(s, "move " + std::to_string(k + 2));
    }
}

TEST(GuiInstanceMove, WithoutInstancesEveryMoveReextractsAndIsCountedSo) {
    RenderSettings settings = small();
    settings.instancing = InstancingMode::Off;
    Session s(settings);
    osg::ref_ptr<osg::Group> root = copies();
    ASSERT_TRUE(s.openGraph(root, "copies"));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    ASSERT_TRUE(app.scene->instances.empty());
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "copy2");
    for (int k = 0; k < 2; ++k) {
        move(s, t, osg::Vec3d(0.2, 0, 0));
        EXPECT_TRUE(app.lastEdit.reextracted);
        EXPECT_FALSE(app.lastEdit.instanceUpdate);
        EXPECT_EQ(app.lastEdit.fullReason, "the scene has no instances");
        ASSERT_TRUE(app.lastEdit.known);
        EXPECT_EQ(app.lastEdit.bottomLevelBuilds, 1u) << "one BVH over every triangle";
        EXPECT_EQ(app.lastEdit.topLevelCommits, 0u);
        expectFreshImage(s, "move " + std::to_string(k));
    }
}

// An undo restores a snapshot of the graph (a new live graph): the copy of a
// transform the user had edited stays instanced, so the restored step traces
// as it did and the transform's next move is again an instance move.
TEST(GuiInstanceMove, AnEditedTransformStaysInstancedThroughAnUndoOfALaterEdit) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "Mirror.xform");
    ASSERT_NE(t, nullptr);
    const double d = 0.02 * double(app.scene->boundRadius);
    move(s, t, osg::Vec3d(d, 0, 0));
    ASSERT_TRUE(app.lastEdit.reextracted);
    const size_t instances = app.scene->instances.size();
    ASSERT_GT(instances, 0u) << "the moved mirror should be traced as an instance";
    const Image moved = app.result;
    // A light edit, then its undo: back to the moved step's snapshot.
    test::lightNumber(app, 1)->setDiffuse({1.0f, 0.2f, 0.1f, 1});
    Commands cmd;
    cmd.sceneEdited(EditScope::Shading, "light");
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    const osg::Node* before = app.doc->root.get();
    Commands undo;
    undo.undo();
    s.execute(undo);
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_NE(app.doc->root.get(), before) << "the undo should restore the snapshot, not edit in place";
    EXPECT_EQ(app.scene->instances.size(), instances) << "the restored step lost the mirror's instancing";
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, moved, &why)) << "the restored step traces differently: " << why;
    osg::MatrixTransform* again = test::transformNamed(app.doc->root.get(), "Mirror.xform");
    ASSERT_NE(again, nullptr);
    ASSERT_NE(again, t);
    move(s, again, osg::Vec3d(-d, 0, 0));
    EXPECT_TRUE(app.lastEdit.instanceUpdate) << "re-extracted: " << app.lastEdit.fullReason;
    EXPECT_FALSE(app.lastEdit.reextracted);
    expectFreshImage(s, "the move after the undo");
}

}  // namespace
}  // namespace specula::gui
