// Transform edits in the workbench, headless: moving a transform moves its
// object in the traced image where its projection says; undo gives back
// the image before the edit float for float (so byte for byte), redo the
// edited one; the transform panel's fields compose what osg composes
// (30 degrees about Z is osg::Matrix::rotate's matrix); a
// PositionAttitudeTransform keeps its pivot; NaN, a scale of 0 and a
// sheared PositionAttitudeTransform matrix are refused with the node named
// and leave the scene as it was. Each edit says what it rebuilt (EditCost).
#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <limits>
#include <osg/Geode>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>
#include <osg/PositionAttitudeTransform>

#include "app/gui/layout.h"
#include "app/gui/scene_edits.h"
#include "core/base/error.h"
#include "core/render/tracer.h"
#include "core/scene/loader.h"
#include "panels/timings_panel.h"
#include "panels/transform_panel.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

RenderSettings small() {
    RenderSettings s;
    s.width = 160;
    s.height = 90;
    return s;
}

struct Centroid {
    double x = 0, y = 0;
    size_t n = 0;
};
Centroid centroid(const std::vector<uint8_t>& mask, int w) {
    Centroid c;
    for (size_t i = 0; i < mask.size(); ++i)
        if (mask[i]) {
            c.x += double(i % size_t(w)) + 0.5;
            c.y += double(i / size_t(w)) + 0.5;
            ++c.n;
        }
    if (c.n) c.x /= double(c.n), c.y /= double(c.n);
    return c;
}

/// Where the pinhole camera puts scene-frame point `p` (pixels, y down).
osg::Vec2d project(const CameraDef& cam, int w, int h, const osg::Vec3d& p) {
    const osg::Vec3d eye(cam.eye.x, cam.eye.y, cam.eye.z), centre(cam.center.x, cam.center.y, cam.center.z);
    osg::Vec3d f = centre - eye, up(cam.up.x, cam.up.y, cam.up.z);
    f.normalize();
    osg::Vec3d r = f ^ up;
    r.normalize();
    const osg::Vec3d u = r ^ f;
    const osg::Vec3d d = p - eye;
    const double t = std::tan(osg::DegreesToRadians(double(cam.fovyDeg)) / 2);
    const double xn = (d * r) / (d * f) / (t * double(w) / double(h)), yn = (d * u) / (d * f) / t;
    return {(xn + 1) / 2 * w, (1 - yn) / 2 * h};
}

void run(Session& s, Commands& cmd) {
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
}

TEST(GuiTransform, AMoveShowsWhereItsProjectionSaysAndUndoRedoGiveTheImagesBack) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::NodePath path;
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform", &path);
    ASSERT_NE(t, nullptr);
    const Image before = app.result;
    const std::vector<uint8_t> maskBefore = test::traceMask(s, t);
    const Centroid c0 = centroid(maskBefore, app.live.width);
    ASSERT_GT(c0.n, 30u) << "the torus is hardly in view";
    const size_t steps = app.edits.entries().size();

    // Along the camera's right, a tenth of the scene's radius, in world terms (as a drag does).
    const CameraDef cam = app.scene->camera;
    osg::Vec3d right = osg::Vec3d(cam.center.x - cam.eye.x, cam.center.y - cam.eye.y, cam.center.z - cam.eye.z) ^
                       osg::Vec3d(cam.up.x, cam.up.y, cam.up.z);
    right.normalize();
    const osg::Vec3d delta = right * (0.2 * app.scene->boundRadius);
    const osg::Matrixd moved = translatedInWorld(path, t->getMatrix(), delta);
    const osg::Vec3d origin(app.scene->origin.x, app.scene->origin.y, app.scene->origin.z);
    const osg::Vec3d centreBefore =
        t->getBound().center() * osg::computeLocalToWorld(osg::NodePath(path.begin(), path.end() - 1)) - origin;
    Commands cmd;
    cmd.editTransform(t, moved, "transform");
    run(s, cmd);
    EXPECT_TRUE(app.transformError.empty()) << app.transformError;
    EXPECT_EQ(app.edits.entries().size(), steps + 1);
    EXPECT_EQ(app.edits.entries().back().label, "transform");
    const osg::Vec3d centreAfter =
        t->getBound().center() * osg::computeLocalToWorld(osg::NodePath(path.begin(), path.end() - 1)) - origin;
    EXPECT_LT((centreAfter - centreBefore - delta).length(), 1e-5 * app.scene->boundRadius)
        << "the subtree did not move by the world delta";

    // The object's pixels moved as its centre's projection did.
    const std::vector<uint8_t> maskAfter = test::traceMask(s, t);
    const Centroid c1 = centroid(maskAfter, app.live.width);
    const osg::Vec2d p0 = project(cam, app.live.width, app.live.height, centreBefore);
    const osg::Vec2d p1 = project(cam, app.live.width, app.live.height, centreAfter);
    std::printf("[   info   ] torus centroid (%.2f, %.2f) -> (%.2f, %.2f); projected centre moved (%.2f, %.2f)\n", c0.x,
                c0.y, c1.x, c1.y, p1.x() - p0.x(), p1.y() - p0.y());
    ASSERT_GT(p1.x() - p0.x(), 4.0) << "the test's move is too small to see";
    EXPECT_NEAR(c1.x - c0.x, p1.x() - p0.x(), 1.0);
    EXPECT_NEAR(c1.y - c0.y, p1.y() - p0.y(), 1.0);
    // And the traced colours changed there: on nearly every pixel the torus left or newly covers.
    size_t uncovered = 0, changed = 0, elsewhere = 0;
    for (size_t i = 0; i < maskBefore.size(); ++i) {
        const bool differs = !(app.result.pixels[i] == before.pixels[i]);
        if (maskBefore[i] != maskAfter[i]) {
            ++uncovered;
            changed += differs;
        }
    }
    (void)elsewhere;
    ASSERT_GT(uncovered, 20u);
    EXPECT_GE(double(changed), 0.95 * double(uncovered)) << changed << " of " << uncovered;

    // What it re-prepared: everything, the first time (the torus was
    // flattened); its subtree is instanced from now on, so the BVH has a
    // bottom level per prototype and one for the flat triangles, and a top level.
    EXPECT_EQ(app.lastEdit.what, "transform");
    EXPECT_EQ(app.lastEdit.job, s.lastJob());
    EXPECT_TRUE(app.lastEdit.reextracted);
    EXPECT_FALSE(app.lastEdit.instanceUpdate);
    EXPECT_TRUE(app.lastEdit.geometryChanged);
    ASSERT_TRUE(app.lastEdit.known);
    ASSERT_FALSE(app.scene->prototypes.empty()) << "the edited subtree was not instanced";
    const uint32_t bottom = uint32_t(app.scene->prototypes.size()) + 1;
    EXPECT_EQ(app.lastEdit.bottomLevelBuilds, bottom);
    EXPECT_EQ(app.lastEdit.topLevelCommits, 1u);
    EXPECT_EQ(app.lastEdit.bvhBuilds, bottom + 1);
    EXPECT_EQ(app.lastEdit.triangles, app.scene->triangleCount());
    {
        // The Timings panel says so.
        test::HeadlessImGui ui(900, 900);
        Commands none;
        clearNotedControls();
        ui.frame([&] { timings_panel::draw(app, none); });
        auto it = notedTexts().find("Timings.lastEdit");
        ASSERT_NE(it, notedTexts().end());
        EXPECT_EQ(it->second, "last edit (transform): " + std::to_string(bottom + 1) + " BVH builds, " +
                                  std::to_string(bottom) + " bottom-level, 1 top-level re-commits");
    }
    const Image edited = app.result;

    std::string why;
    ASSERT_TRUE(s.undo());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, before, &why)) << "undo: " << why;
    t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform");  // undo put a copy of the graph in place
    ASSERT_NE(t, nullptr);
    EXPECT_NE(t->getMatrix(), moved);
    ASSERT_TRUE(s.redo());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, edited, &why)) << "redo: " << why;
    t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->getMatrix(), moved);

    // A light edit, by contrast, builds nothing.
    test::lightNumber(app, 1)->setDiffuse({0.9f, 0.3f, 0.2f, 1});
    s.sceneEdited(EditScope::Shading, "light");
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_TRUE(app.lastEdit.known);
    EXPECT_EQ(app.lastEdit.bvhBuilds, 0u);
    EXPECT_FALSE(app.lastEdit.geometryChanged);
}

osg::Matrixd expectNear(const osg::Matrixd& a, const osg::Matrixd& b, double tol = 1e-12) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(a(r, c), b(r, c), tol) << "element (" << r << ", " << c << ")";
    return a;
}

TEST(GuiTransform, PanelFieldsComposeWhatOsgComposes) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::NodePath path;
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "Mirror.xform", &path);
    ASSERT_NE(t, nullptr);
    // Selecting a drawable under it: the panel edits the nearest transform above.
    const DrawableRecord* d = test::drawableNamed(app, "Mirror.xform");
    ASSERT_NE(d, nullptr);
    app.selection.set(test::linkOf(app, d).nodePath);
    test::HeadlessImGui ui(900, 900);
    Commands cmd;
    for (int i = 0; i < 2; ++i)
        ui.frame([&] {
            ImGui::SetNextWindowSize(ImVec2(600, 600), ImGuiCond_Always);
            transform_panel::draw(app, cmd);
        });
    EXPECT_TRUE(ui.windowDrawn("Transform"));
    EXPECT_TRUE(cmd.empty()) << "showing the transform edited it";
    ASSERT_EQ(app.transformFields.node, t) << "the panel shows another node than the nearest transform";
    const osg::Vec3d trans = t->getMatrix().getTrans();
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(app.transformFields.translation[i], trans[i]);

    // 30 degrees about Z, scale 1, the translation kept: osg's rotate then translate.
    TransformFields f = app.transformFields;
    f.axisAngle = false;
    f.euler[0] = f.euler[1] = 0;
    f.euler[2] = 30;
    f.scale[0] = f.scale[1] = f.scale[2] = 1;
    const osg::Matrixd expected =
        osg::Matrixd::rotate(osg::DegreesToRadians(30.0), osg::Z_AXIS) * osg::Matrixd::translate(trans);
    cmd.editTransform(t, transform_panel::fieldsMatrix(f, *t));
    run(s, cmd);
    expectNear(t->getMatrix(), expected);
    // Read back, the fields say 30 about Z; as axis and angle, 30 about +Z.
    TransformFields back;
    transform_panel::fillFields(back, *t);
    EXPECT_NEAR(back.euler[0], 0, 1e-9);
    EXPECT_NEAR(back.euler[1], 0, 1e-9);
    EXPECT_NEAR(back.euler[2], 30, 1e-9);
    EXPECT_NEAR(back.angle, 30, 1e-9);
    EXPECT_NEAR(back.axis[2], 1, 1e-9);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back.scale[i], 1, 1e-12);
    // The same rotation given as axis and angle composes the same matrix.
    f.axisAngle = true;
    f.axis[0] = f.axis[1] = 0;
    f.axis[2] = 2;  // normalised when applied
    f.angle = 30;
    expectNear(transform_panel::fieldsMatrix(f, *t), expected);

    // Euler angles round-trip through the matrix (also at the gimbal lock, as one rotation).
    for (const osg::Vec3d e : {osg::Vec3d(10, 20, 30), osg::Vec3d(-170, 45, 100), osg::Vec3d(0, 90, 40)}) {
        const osg::Quat q = rotationFromEuler(e);
        expectNear(osg::Matrixd::rotate(q),
                   osg::Matrixd::rotate(osg::DegreesToRadians(e.x()), osg::X_AXIS, osg::DegreesToRadians(e.y()),
                                        osg::Y_AXIS, osg::DegreesToRadians(e.z()), osg::Z_AXIS));
        expectNear(osg::Matrixd::rotate(rotationFromEuler(eulerFromRotation(q))), osg::Matrixd::rotate(q), 1e-9);
        if (e.y() != 90) {
            const osg::Vec3d r = eulerFromRotation(q);
            EXPECT_NEAR(r.x(), e.x(), 1e-9);
            EXPECT_NEAR(r.y(), e.y(), 1e-9);
            EXPECT_NEAR(r.z(), e.z(), 1e-9);
        }
    }
    // X then Y then Z about fixed axes: a point on X turned 90 about X stays, then 90 about Z goes to Y.
    const osg::Vec3d p = osg::Vec3d(1, 0, 0) * osg::Matrixd::rotate(rotationFromEuler({90, 0, 90}));
    EXPECT_NEAR(p.y(), 1, 1e-12);
}

TEST(GuiTransform, APositionAttitudeTransformIsEditedAroundItsPivotAndUndone) {
    // The torus under a PositionAttitudeTransform with a pivot: pivot and
    // position equal, so the scene starts as the file has it.
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::defaultScene());
    osg::MatrixTransform* mt = test::transformNamed(root.get(), "ColorTorus.xform");
    ASSERT_NE(mt, nullptr);
    osg::ref_ptr<osg::PositionAttitudeTransform> pat = new osg::PositionAttitudeTransform;
    pat->setName("Torus.pat");
    const osg::Vec3d pivot = mt->getBound().center() * osg::Matrixd::inverse(mt->getMatrix());
    pat->setPivotPoint(pivot);
    pat->setPosition(pivot);
    while (mt->getNumChildren()) {
        pat->addChild(mt->getChild(0));
        mt->removeChild(0u);
    }
    mt->addChild(pat);
    Session s(small());
    ASSERT_TRUE(s.openGraph(root, test::defaultScene()));
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    const Image before = app.result;
    app.selection.set({root.get(), mt, pat.get()});

    TransformFields f;
    transform_panel::fillFields(f, *pat);
    ASSERT_TRUE(f.decomposable);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.translation[i], pivot[i], 1e-9) << "the fields are not its position";
    f.translation[0] += 0.3;
    f.euler[2] = 25;
    f.scale[1] = 1.5;
    Commands cmd;
    cmd.editTransform(pat.get(), transform_panel::fieldsMatrix(f, *pat));
    run(s, cmd);
    EXPECT_TRUE(app.transformError.empty()) << app.transformError;
    EXPECT_NEAR((pat->getPosition() - (pivot + osg::Vec3d(0.3, 0, 0))).length(), 0, 1e-9);
    EXPECT_NEAR((pat->getPivotPoint() - pivot).length(), 0, 0) << "the pivot moved";
    EXPECT_NEAR((pat->getScale() - osg::Vec3d(1, 1.5, 1)).length(), 0, 1e-9);
    const osg::Quat want(osg::DegreesToRadians(25.0), osg::Z_AXIS);
    EXPECT_NEAR(std::fabs((pat->getAttitude() * want.inverse()).w()), 1.0, 1e-9);
    EXPECT_FALSE(test::sameImage(app.result, before)) << "the edit changed nothing";
    const Image edited = app.result;
    std::string why;
    ASSERT_TRUE(s.undo());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, before, &why)) << "undo: " << why;
    ASSERT_TRUE(s.redo());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, edited, &why)) << "redo: " << why;
}

TEST(GuiTransform, NanZeroScaleAndShearAreRefusedAndChangeNothing) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "Mirror.xform");
    ASSERT_NE(t, nullptr);
    const osg::Matrixd original = t->getMatrix();
    const Image before = app.result;
    const size_t steps = app.edits.entries().size();
    const uint64_t job = s.lastJob();
    TransformFields f;
    transform_panel::fillFields(f, *t);

    struct Bad {
        const char* what;
        std::function<void(TransformFields&)> set;
        const char* says;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<Bad> bad = {
        {"NaN translation", [nan](TransformFields& g) { g.translation[1] = nan; }, "translation y is nan"},
        {"NaN angle", [nan](TransformFields& g) { g.euler[0] = nan; }, "rotation is not a finite number"},
        {"zero scale", [](TransformFields& g) { g.scale[2] = 0; }, "scale z is 0"},
        {"infinite scale", [](TransformFields& g) { g.scale[0] = std::numeric_limits<double>::infinity(); },
         "scale x is inf"},
    };
    auto unchanged = [&](const char* what) {
        EXPECT_EQ(t->getMatrix(), original) << what << " changed the matrix";
        EXPECT_EQ(app.edits.entries().size(), steps) << what << " was recorded as a step";
        EXPECT_EQ(s.lastJob(), job) << what << " started a render";
    };
    // Typed into the panel's fields: refused by the panel, naming the field.
    for (const Bad& b : bad) {
        app.transformFields = f;
        b.set(app.transformFields);
        Commands cmd;
        const size_t errors = app.log.errorCount();
        EXPECT_FALSE(transform_panel::submitFields(app, cmd, *t)) << b.what;
        EXPECT_TRUE(cmd.empty()) << b.what << " was sent as an edit";
        s.execute(cmd);
        EXPECT_NE(app.transformError.find(b.says), std::string::npos) << b.what << ": " << app.transformError;
        EXPECT_NE(app.transformError.find("\"Mirror.xform\""), std::string::npos)
            << b.what << ": the node is not named";
        EXPECT_NE(app.transformError.find("unchanged"), std::string::npos) << app.transformError;
        EXPECT_EQ(app.log.errorCount(), errors + 1) << b.what << ": not in the log";
        unchanged(b.what);
    }
    {
        // The panel shows the last refusal.
        test::HeadlessImGui ui(900, 900);
        Commands none;
        app.selection.set(osg::NodePath{app.doc->root.get(), t});
        clearNotedControls();
        ui.frame([&] { transform_panel::draw(app, none); });
        auto it = notedTexts().find("Transform.error");
        ASSERT_NE(it, notedTexts().end()) << "the panel does not show why the edit was refused";
        EXPECT_EQ(it->second, app.transformError);
        EXPECT_TRUE(none.empty());
    }
    // The same values as a matrix (a drag, an API call): refused by the session.
    for (const Bad& b : bad) {
        TransformFields g = f;
        b.set(g);
        Commands cmd;
        cmd.editTransform(t, transform_panel::fieldsMatrix(g, *t));
        app.transformError.clear();
        const size_t errors = app.log.errorCount();
        s.execute(cmd);
        const bool zero = std::string(b.what) == "zero scale";
        EXPECT_NE(app.transformError.find(zero ? "singular" : "not a finite number"), std::string::npos)
            << b.what << ": " << app.transformError;
        EXPECT_NE(app.transformError.find("\"Mirror.xform\""), std::string::npos) << b.what;
        EXPECT_EQ(app.log.errorCount(), errors + 1) << b.what << ": not in the log";
        unchanged(b.what);
    }
    // A valid edit from the fields clears the message.
    app.transformFields = f;
    app.transformFields.translation[0] += 0.01;
    {
        Commands cmd;
        EXPECT_TRUE(transform_panel::submitFields(app, cmd, *t));
        EXPECT_FALSE(cmd.empty());
        s.execute(cmd);
        EXPECT_TRUE(app.transformError.empty()) << app.transformError;
        ASSERT_TRUE(s.undo());
        t = test::transformNamed(app.doc->root.get(), "Mirror.xform");  // undo put a copy of the graph in place
        ASSERT_NE(t, nullptr);
        EXPECT_EQ(t->getMatrix(), original);
    }
    // Not a transform at all, and a PositionAttitudeTransform given a shear.
    TransformEdit geode;
    geode.node = nullptr;
    EXPECT_FALSE(s.applyTransformEdit(geode));
    osg::ref_ptr<osg::PositionAttitudeTransform> pat = new osg::PositionAttitudeTransform;
    pat->setName("loose.pat");
    TransformEdit shear;
    shear.node = pat;
    shear.matrix = osg::Matrixd::scale(1, 3, 1) * osg::Matrixd::rotate(0.5, osg::Z_AXIS) * osg::Matrixd::scale(2, 1, 1);
    EXPECT_THROW(validateTransformEdit(shear), specula::Error);
    EXPECT_FALSE(s.applyTransformEdit(shear));
    EXPECT_NE(app.transformError.find("shear"), std::string::npos) << app.transformError;
    EXPECT_EQ(pat->getScale(), osg::Vec3d(1, 1, 1));
    // A shear is fine for a MatrixTransform (its fields then edit only the translation).
    TransformEdit mtShear;
    mtShear.node = t;
    mtShear.matrix = shear.matrix * osg::Matrixd::translate(original.getTrans());
    EXPECT_NO_THROW(validateTransformEdit(mtShear));

    ASSERT_TRUE(s.waitForRender(60));
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, before, &why)) << "a refused edit changed the image: " << why;
    EXPECT_FALSE(app.doc->dirty);
    (void)unchanged;
}

}  // namespace
}  // namespace specula::gui
