// Undo / redo of every kind of scene edit: each step back or forward
// renders exactly (float for float, so byte for byte) the image that step
// rendered before; shading steps keep the BVH; Revert to file reads the
// file again as an undoable step.
#include <gtest/gtest.h>

#include <functional>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>

#include "app/gui/scene_edits.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

using test::drawableNamed;
using test::lightNumber;
using test::linkOf;

RenderSettings small() {
    RenderSettings s;
    s.width = 96;
    s.height = 54;
    return s;
}

osg::MatrixTransform* firstTransform(osg::Node* root) {
    struct Finder : osg::NodeVisitor {
        Finder() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
        void apply(osg::MatrixTransform& t) override {
            if (!found) found = &t;
        }
        osg::MatrixTransform* found = nullptr;
    } f;
    root->accept(f);
    return f.found;
}

struct Step {
    std::string label;
    bool keepsBvh;
    std::function<void(Session&, Commands&)> apply;
};

TEST(GuiUndo, EveryKindOfEditIsUndoneAndRedoneToTheSameImage) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    ASSERT_EQ(app.edits.entries().size(), 1u);
    const std::vector<Step> steps = {
        {"light", true,
         [](Session& s, Commands& cmd) {
             lightNumber(s.state(), 1)->setDiffuse({1.0f, 0.2f, 0.1f, 1});
             cmd.sceneEdited(EditScope::Shading, "light");
         }},
        {"material", true,
         [](Session& s, Commands& cmd) {
             const DrawableRecord* d = drawableNamed(s.state(), "ShinySphere");
             ASSERT_NE(d, nullptr);
             osg::Material* m = effectiveMaterial(linkOf(s.state(), d).nodePath).material;
             if (!m) m = addMaterial(linkOf(s.state(), d).nodePath);
             m->setDiffuse(osg::Material::FRONT_AND_BACK, {0.1f, 0.9f, 0.3f, 1});
             cmd.sceneEdited(EditScope::Shading, "material");
         }},
        {"Photorealism", true,
         [](Session& s, Commands& cmd) {
             const DrawableRecord* d = drawableNamed(s.state(), "ShinySphere");
             ASSERT_NE(d, nullptr);
             setPhotorealismValue(*linkOf(s.state(), d).nodePath.back(), "reflectiveColor", "0.2 0.9 0.2");
             cmd.sceneEdited(EditScope::Shading, "Photorealism");
         }},
        {"transform", false,
         [](Session& s, Commands& cmd) {
             osg::MatrixTransform* t = firstTransform(s.state().doc->root.get());
             ASSERT_NE(t, nullptr);
             t->setMatrix(t->getMatrix() * osg::Matrix::translate(0.3, 0.1, 0.2));
             cmd.sceneEdited(EditScope::Geometry, "transform");
         }},
        {"camera", true,
         [](Session& s, Commands&) {
             CameraDef c = s.state().scene->camera;
             c.eye = c.eye + Vec3(0.5f, -0.3f, 0.4f);
             c.fovyDeg = 35;
             s.setUserCamera(c);
         }},
        {"add light", true, [](Session&, Commands& cmd) { cmd.addLight(); }},
    };
    std::vector<Image> images{app.result};
    for (const Step& st : steps) {
        Commands cmd;
        st.apply(s, cmd);
        s.execute(cmd);
        ASSERT_TRUE(s.waitForRender(60)) << st.label;
        EXPECT_FALSE(test::sameImage(app.result, images.back())) << st.label << " changed nothing";
        images.push_back(app.result);
        EXPECT_EQ(app.edits.entries().back().label, st.label);
    }
    ASSERT_EQ(app.edits.entries().size(), steps.size() + 1) << "an edit was not recorded, or two were merged";
    const CameraOverride movedCamera = app.live.camera;

    std::string why;
    for (size_t k = steps.size(); k-- > 0;) {
        const size_t builds = s.controller().buildCount();
        Commands cmd;
        cmd.undo();
        s.execute(cmd);
        ASSERT_TRUE(s.waitForRender(60));
        EXPECT_TRUE(test::sameImage(app.result, images[k], &why)) << "undo of " << steps[k].label << ": " << why;
        if (steps[k].keepsBvh)
            EXPECT_EQ(s.controller().buildCount(), builds) << "undo of " << steps[k].label << " rebuilt the BVH";
        else
            EXPECT_GT(s.controller().buildCount(), builds) << "undo of " << steps[k].label << " kept the old BVH";
    }
    EXPECT_FALSE(app.edits.canUndo());
    EXPECT_FALSE(app.doc->dirty) << "back at the file's state";
    EXPECT_FALSE(app.userCamera);
    EXPECT_FALSE(s.undo()) << "nothing before the opened file";

    for (size_t k = 0; k < steps.size(); ++k) {
        Commands cmd;
        cmd.redo();
        s.execute(cmd);
        ASSERT_TRUE(s.waitForRender(60));
        EXPECT_TRUE(test::sameImage(app.result, images[k + 1], &why)) << "redo of " << steps[k].label << ": " << why;
    }
    EXPECT_FALSE(app.edits.canRedo());
    EXPECT_TRUE(app.doc->dirty);
    EXPECT_TRUE(app.userCamera);
    EXPECT_EQ(*app.live.camera.eye, *movedCamera.eye);

    // A step of the history list, then an edit there drops the steps after it.
    ASSERT_TRUE(s.jumpToHistory(2));
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, images[2], &why)) << why;
    lightNumber(app, 1)->setDiffuse({0.2f, 0.2f, 1.0f, 1});
    s.sceneEdited(EditScope::Shading, "light");
    EXPECT_EQ(app.edits.entries().size(), 4u);
    EXPECT_FALSE(app.edits.canRedo());
}

TEST(GuiUndo, ADraggedSliderIsOneStepAndRevertToFileIsUndoable) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const Image opened = app.result;
    // A drag: an edit every frame, one history step.
    for (int i = 0; i < 10; ++i) {
        lightNumber(app, 1)->setDiffuse({0.1f * float(i), 0.5f, 0.5f, 1});
        s.sceneEdited(EditScope::Shading, "light");
    }
    EXPECT_EQ(app.edits.entries().size(), 2u);
    ASSERT_TRUE(s.waitForRender(60));
    const Image edited = app.result;
    // A different kind of edit is its own step even right after.
    s.setUserCamera(app.scene->camera);
    EXPECT_EQ(app.edits.entries().size(), 3u);
    ASSERT_TRUE(s.undo());
    ASSERT_TRUE(s.waitForRender(60));
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, edited, &why)) << why;

    ASSERT_TRUE(s.revertToFile());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, opened, &why)) << "revert: " << why;
    EXPECT_FALSE(app.doc->dirty);
    EXPECT_EQ(app.edits.entries().back().label, "revert to file");
    ASSERT_TRUE(s.undo());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, edited, &why)) << "undo of the revert: " << why;
    EXPECT_TRUE(app.doc->dirty);
}

}  // namespace
}  // namespace specula::gui
