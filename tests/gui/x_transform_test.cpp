// Transform edits under X: after a transform is moved, OSG's GL view and the
// tracer cover the same pixels (as the coverage test holds for the scene as
// loaded) and the object's pixels changed in the same places in both; and a Ctrl + left drag in the workbench's GL
// view, driven through ImGui's GLFW back end, moves the selected transform in the view plane at the grabbed point's
// depth, leaves the camera alone, and is one undo step.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <cstdlib>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>

#include "app/gui/scene_edits.h"
#include "app/gui/workbench.h"
#include "core/render/tracer.h"
#include "glview/gl_reference.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)"

double differ(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    size_t n = 0;
    for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
    return double(n) / double(a.size());
}

size_t count(const std::vector<uint8_t>& a) {
    size_t n = 0;
    for (uint8_t v : a) n += v;
    return n;
}

TEST(GuiTransformGl, AfterAMoveGlAndTheTraceCoverTheSamePixels) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    RenderSettings rs;
    rs.width = 320;
    rs.height = 180;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    osg::NodePath path;
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform", &path);
    ASSERT_NE(t, nullptr);
    const glview::GlReference glBefore = glview::renderGlReference(app.doc->root.get(), *app.scene, app.live, 0);
    const std::vector<uint8_t> torusBefore = test::traceMask(s, t);
    EXPECT_LT(differ(glBefore.coverage, test::traceMask(s)), 0.005);

    // Moved up and turned: the torus's pixels change in both views.
    Commands cmd;
    cmd.editTransform(t, osg::Matrixd::rotate(osg::DegreesToRadians(35.0), osg::Y_AXIS) *
                             translatedInWorld(path, t->getMatrix(), {0, 0, 0.15 * app.scene->boundRadius}));
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_TRUE(app.transformError.empty()) << app.transformError;
    const glview::GlReference glAfter = glview::renderGlReference(app.doc->root.get(), *app.scene, app.live, 0);
    const std::vector<uint8_t> torusAfter = test::traceMask(s, t);
    EXPECT_LT(differ(glAfter.coverage, test::traceMask(s)), 0.005) << "GL and the trace disagree after the edit";

    // The GL view's pixels changed where the trace's torus was or is now, and
    // where the trace's torus left or arrived, the GL view changed too (GL
    // draws no shadows or mirror images, so nothing else changes there).
    size_t glChanged = 0, glChangedOffTorus = 0, torusMoved = 0, torusMovedGlSame = 0;
    for (size_t i = 0; i < torusBefore.size(); ++i) {
        const bool changed = glBefore.rgb[3 * i] != glAfter.rgb[3 * i] ||
                             glBefore.rgb[3 * i + 1] != glAfter.rgb[3 * i + 1] ||
                             glBefore.rgb[3 * i + 2] != glAfter.rgb[3 * i + 2];
        glChanged += changed;
        glChangedOffTorus += changed && !torusBefore[i] && !torusAfter[i];
        if (torusBefore[i] != torusAfter[i]) {
            ++torusMoved;
            torusMovedGlSame += !changed;
        }
    }
    std::printf(
        "[   info   ] GL changed on %zu pixels, %zu of them off the traced torus; the traced torus moved "
        "over %zu pixels, %zu of them unchanged in GL\n",
        glChanged, glChangedOffTorus, torusMoved, torusMovedGlSame);
    ASSERT_GT(torusMoved, 200u) << "the edit hardly moved the torus";
    EXPECT_LE(double(glChangedOffTorus), 0.03 * double(glChanged));
    EXPECT_LE(double(torusMovedGlSame), 0.03 * double(torusMoved));
}

TEST(GuiTransformGl, CtrlDragInTheGlViewMovesTheSelectedTransformAtTheGrabbedDepth) {
    REQUIRE_DISPLAY();
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = 160;
    o.settings.height = 90;
    o.waitWhenIdle = false;
    Workbench wb(o);
    ASSERT_TRUE(test::runUntilDone(wb)) << wb.session().state().log.lastError();
    Session& s = wb.session();
    AppState& app = s.state();
    osg::NodePath path;
    osg::MatrixTransform* t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform", &path);
    ASSERT_NE(t, nullptr);
    // A drawable under it is selected (as a click in the result view selects): the drag moves the transform above.
    const DrawableRecord* d = test::drawableNamed(app, "ColorTorus.xform");
    ASSERT_NE(d, nullptr);
    app.selection.set(test::linkOf(app, d).nodePath);
    for (int i = 0; i < 3; ++i) wb.frame();

    // Grab the torus at the pixel nearest its mask's centre.
    const std::vector<uint8_t> torus = test::traceMask(s, t);
    ASSERT_GT(count(torus), 20u);
    const int w = app.live.width;
    double sx = 0, sy = 0;
    for (size_t i = 0; i < torus.size(); ++i)
        if (torus[i]) sx += double(i % size_t(w)), sy += double(i / size_t(w));
    int px = int(sx / double(count(torus))), py = int(sy / double(count(torus)));
    for (int r = 0; r < 20 && !torus[size_t(py * w + px)]; ++r) ++px;  // the centre of a ring may be a hole
    ASSERT_TRUE(torus[size_t(py * w + px)]);
    // Its depth along the view direction, from the trace's primary ray.
    const CameraDef cam = app.scene->camera;
    float depth = 0;
    {
        AccelSnapshot snap = s.controller().snapshot();
        Tracer tracer(*app.scene, *snap.accel, app.live);
        const Ray ray = tracer.primaryRay(px, py);
        Hit hit;
        ASSERT_TRUE(snap.accel->intersect(ray, hit));
        const Vec3 f = normalize(cam.center - cam.eye);
        depth = dot(ray.origin + ray.dir * hit.t - cam.eye, f);
    }
    const osg::Vec3d before = t->getMatrix().getTrans();
    const size_t steps = app.edits.entries().size();
    const CameraOverride camera = app.live.camera;

    GlViewport& gl = wb.glView();
    const float scale = gl.imageScale;
    ASSERT_GT(scale, 0.f);
    const double cx = gl.imageX + (px + 0.5) * scale, cy = gl.imageY + (py + 0.5) * scale;
    const double dragX = 12;  // image pixels, to the right
    glfwFocusWindow(wb.window());
    glfwSetCursorPos(wb.window(), cx, cy);
    wb.frame();
    ImGui_ImplGlfw_KeyCallback(wb.window(), GLFW_KEY_LEFT_CONTROL, 0, GLFW_PRESS, GLFW_MOD_CONTROL);
    wb.frame();
    // (ImGui 1.86's back end takes a button as down while the callback reported
    // a press this frame; no X button is held, so the press is reported every frame.)
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, GLFW_MOD_CONTROL);
    wb.frame();
    EXPECT_TRUE(gl.movingTransform()) << "Ctrl + left press over the selection did not grab its transform";
    for (int step = 1; step <= 4; ++step) {
        ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, GLFW_MOD_CONTROL);
        glfwSetCursorPos(wb.window(), cx + dragX * scale * step / 4, cy);
        wb.frame();
    }
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, GLFW_MOD_CONTROL);
    ImGui_ImplGlfw_KeyCallback(wb.window(), GLFW_KEY_LEFT_CONTROL, 0, GLFW_RELEASE, 0);
    wb.frame();
    EXPECT_FALSE(gl.movingTransform());
    ASSERT_TRUE(test::runUntilDone(wb));

    EXPECT_FALSE(app.userCamera) << "the drag turned the camera";
    EXPECT_EQ(app.live.camera.eye.has_value(), camera.eye.has_value());
    // The move is in the view plane, to the right, as far as 12 pixels span at the grabbed depth.
    const osg::Vec3d moved = t->getMatrix().getTrans() - before;  // the torus's parent is the root: world terms
    const Vec3 f = normalize(cam.center - cam.eye), right = normalize(cross(f, cam.up));
    const double expected =
        dragX * 2 * depth * std::tan(osg::DegreesToRadians(double(cam.fovyDeg)) / 2) / app.live.height;
    const osg::Vec3d r(right.x, right.y, right.z), fw(f.x, f.y, f.z);
    std::printf("[   info   ] moved (%.4f, %.4f, %.4f), expected %.4f along the camera's right\n", moved.x(), moved.y(),
                moved.z(), expected);
    EXPECT_NEAR(moved * r, expected, 0.02 * expected);
    EXPECT_NEAR(moved * fw, 0, 0.02 * expected) << "the move left the view plane";
    EXPECT_NEAR((moved - r * (moved * r)).length(), 0, 0.02 * expected) << "the move went up or down";
    // One undo step, labelled as a drag; undo puts the torus back.
    ASSERT_EQ(app.edits.entries().size(), steps + 1);
    EXPECT_EQ(app.edits.entries().back().label, "move transform");
    // The GL view and the trace agree on the moved torus.
    std::vector<float> glDepth;
    ASSERT_TRUE(gl.readDepth(glDepth));
    gl.dirtyOsgState();
    std::vector<uint8_t> glCover(glDepth.size());
    for (size_t i = 0; i < glDepth.size(); ++i) glCover[i] = glDepth[i] < 1.f;
    EXPECT_LT(differ(glCover, test::traceMask(s)), 0.005);
    Commands& cmd = wb.commands();
    cmd.undo();
    ASSERT_TRUE(test::runUntilDone(wb));
    t = test::transformNamed(app.doc->root.get(), "ColorTorus.xform");
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->getMatrix().getTrans(), before);
}

}  // namespace
}  // namespace specula::gui
