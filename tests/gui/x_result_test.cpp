// The result view in the real window (Xvfb + Mesa), driven as a user does:
// ImGui's GLFW back end callbacks for buttons and the wheel, glfwSetCursorPos
// for the cursor. The AOV buffers against `specula render --aov`,
// the value under the cursor after a zoom and a pan, wipe and side-by-side
// against the GL view's own pixels, and Save image.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <gtest/gtest.h>
#include <imgui.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <osg/Geometry>
#include <osg/NodeVisitor>
#include <set>

#include "app/gui/workbench.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/inspect/aov.h"
#include "eval/gl_compare.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(std::getenv("DISPLAY")) << "no X display: run the GUI tests under xvfb-run (CTest label gui)"

constexpr int kW = 160, kH = 90;

using test::runUntilDone;

/// Frames until the selected buffer is computed for the current scene and
/// settings and the texture shows it.
bool runUntilAovShown(Workbench& wb, double timeout = 60) {
    double end = nowSeconds() + timeout;
    while (nowSeconds() < end) {
        wb.frame();
        const AppState& a = wb.session().state();
        if (a.aovCurrent() && !a.aov.computing && wb.resultView().showingAov() && a.aov.shownKind == *a.view.buffer &&
            a.progress.state == RenderState::Done) {
            wb.frame();  // the upload of what the last frame's update() made
            return true;
        }
    }
    return false;
}

WorkbenchOptions options() {
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = kW;
    o.settings.height = kH;
    o.waitWhenIdle = false;
    return o;
}

std::vector<uint8_t> texture(Workbench& wb) {
    std::vector<uint8_t> tex;
    int w = 0, h = 0;
    EXPECT_TRUE(wb.resultView().readTexture(tex, w, h));
    wb.glView().dirtyOsgState();
    EXPECT_EQ(w, kW);
    EXPECT_EQ(h, kH);
    return tex;
}

/// Puts the cursor at (x, y) of the window and lets ImGui see it.
void hover(Workbench& wb, double x, double y, int frames = 2) {
    glfwFocusWindow(wb.window());
    glfwSetCursorPos(wb.window(), x, y);
    for (int i = 0; i < frames; ++i) wb.frame();
}

std::string colourReadout(const Image& img, int x, int y) {
    const Vec3 c = img.at(x, y);
    char text[160];
    std::snprintf(text, sizeof text, "(%d, %d)  %.4f %.4f %.4f  bytes %d %d %d", x, y, c.x, c.y, c.z, int(toByte(c.x)),
                  int(toByte(c.y)), int(toByte(c.z)));
    return text;
}

/// The AOV picture through the engine alone, as `specula render --aov` makes it.
std::vector<uint8_t> engineAov(osg::Node* root, const RenderSettings& s, AovKind kind, AovBuffers* keep = nullptr) {
    PreparedScene ps = prepareSceneGraph(root, "edited", s);
    ThreadPool pool(s.threads);
    AovBuffers b;
    EXPECT_TRUE(computeAovs(ps.scene, *ps.accel, s, pool, b));
    if (keep) *keep = b;
    return toRGB8(aovImage(b, kind, AovEncoding::Display));
}

// Selecting each buffer shows exactly the bytes `specula render --aov NAME`
// writes to a PNG of the same scene and settings; the pixel readout gives
// the buffer's value; back at Colour the texture is the traced image again.
// After an edit (a geometry edit: the BVH is rebuilt) the depth buffer is
// recomputed and shows the edited scene's depth.
TEST(GuiResultBuffers, EachBufferShowsTheBytesOfRenderAovAndFollowsAnEdit) {
    REQUIRE_DISPLAY();
    const std::string dir = test::tempDir("aov");
    const std::string scene = test::defaultScene();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb)) << wb.session().state().log.lastError();
    AppState& app = wb.session().state();
    const std::vector<uint8_t> colour = toRGB8(app.result);
    ASSERT_TRUE(texture(wb) == colour);

    std::set<std::vector<uint8_t>> distinct;
    for (AovKind k : allAovs()) {
        SCOPED_TRACE(toString(k));
        if (k == AovKind::Time) {
            // Measured, so never the bytes of another run: shown, and not the colour.
            app.view.buffer = k;
            ASSERT_TRUE(runUntilAovShown(wb)) << app.log.lastError();
            const std::vector<uint8_t> shown = texture(wb);
            EXPECT_FALSE(shown == colour);
            distinct.insert(shown);
            continue;
        }
        std::string out;
        const std::string png = dir + "/" + toString(k) + ".png";
        ASSERT_EQ(specula::test::runSpecula("render " + scene + " --width " + std::to_string(kW) + " --height " +
                                                std::to_string(kH) + " --aov " + toString(k) + " --out " + png,
                                            &out),
                  0)
            << out;
        const std::vector<uint8_t> expected = toRGB8(readImage(png));
        app.view.buffer = k;
        ASSERT_TRUE(runUntilAovShown(wb)) << app.log.lastError();
        const std::vector<uint8_t> shown = texture(wb);
        EXPECT_TRUE(shown == expected) << "the result view's " << toString(k) << " is not `render --aov`'s";
        EXPECT_FALSE(shown == colour);
        distinct.insert(shown);

        // The readout: the buffer's own value at the hovered pixel.
        const ResultView& rv = wb.resultView();
        const int px = 97, py = 41;
        hover(wb, rv.imageX + (px + 0.5f) * rv.imageScale, rv.imageY + (py + 0.5f) * rv.imageScale);
        ASSERT_EQ(rv.hoverX, px);
        ASSERT_EQ(rv.hoverY, py);
        const size_t at = (size_t(py) * kW + px) * 3;
        const std::string want = "(97, 41)  " + aovValueText(*app.aov.buffers, k, px, py, app.scene.get()) +
                                 "  bytes " + std::to_string(expected[at]) + " " + std::to_string(expected[at + 1]) +
                                 " " + std::to_string(expected[at + 2]);
        EXPECT_EQ(rv.readout, want);
        hover(wb, 2, 2, 1);
    }
    EXPECT_EQ(distinct.size(), allAovs().size()) << "two buffers showed the same picture";
    // The values the readout names, checked against the engine's buffers.
    {
        AovBuffers b;
        engineAov(app.doc->root.get(), app.live, AovKind::Depth, &b);
        const size_t i = b.index(97, 41);
        ASSERT_FALSE(std::isinf(b.depth[i])) << "pick a pixel that hits something";
        char d[64];
        std::snprintf(d, sizeof d, "depth %.6g", b.depth[i]);
        EXPECT_EQ(aovValueText(*app.aov.buffers, AovKind::Depth, 97, 41, nullptr), d);
        EXPECT_EQ(aovValueText(*app.aov.buffers, AovKind::Rays, 97, 41, nullptr), "rays " + std::to_string(b.rays[i]));
    }

    // Back to colour: the traced image, in one full upload.
    app.view.buffer.reset();
    for (int i = 0; i < 2; ++i) wb.frame();
    EXPECT_TRUE(texture(wb) == colour);

    // An edit while depth is shown: every vertex of the scene's geometry
    // pulled 20 % towards the origin (a geometry edit: new BVH).
    app.view.buffer = AovKind::Depth;
    ASSERT_TRUE(runUntilAovShown(wb));
    const std::vector<uint8_t> depthBefore = texture(wb);
    struct Shrink : osg::NodeVisitor {
        Shrink() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
        int n = 0;
        void apply(osg::Geometry& g) override {
            if (auto* v = dynamic_cast<osg::Vec3Array*>(g.getVertexArray())) {
                for (auto& p : *v) p *= 0.8f;
                v->dirty();
                g.dirtyBound();
                ++n;
            }
        }
    } shrink;
    app.doc->root->accept(shrink);
    ASSERT_GT(shrink.n, 0);
    const uint64_t builds = wb.session().controller().buildCount();
    wb.commands().sceneEdited(EditScope::Geometry);
    ASSERT_TRUE(runUntilDone(wb));
    ASSERT_TRUE(runUntilAovShown(wb));
    EXPECT_GT(wb.session().controller().buildCount(), builds) << "the geometry edit did not rebuild the BVH";
    const std::vector<uint8_t> depthAfter = texture(wb);
    EXPECT_FALSE(depthAfter == depthBefore) << "the depth buffer did not change after the edit";
    EXPECT_TRUE(depthAfter == engineAov(app.doc->root.get(), app.live, AovKind::Depth))
        << "the depth shown after the edit is not the edited scene's";
}

// After a wheel zoom about the cursor and a right-drag pan, the readout
// names the pixel under the cursor and the traced value there.
TEST(GuiResultView, ReadoutAfterZoomAndPanIsTheHoveredPixel) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    for (int i = 0; i < 2; ++i) wb.frame();
    ResultView& rv = wb.resultView();
    const float s0 = rv.imageScale;
    ASSERT_GT(s0, 0.f);
    const int px = 61, py = 37;
    const double cx = rv.imageX + (px + 0.5) * s0, cy = rv.imageY + (py + 0.5) * s0;
    hover(wb, cx, cy);
    ASSERT_EQ(rv.hoverX, px);
    ASSERT_EQ(rv.hoverY, py);
    EXPECT_EQ(rv.readout, colourReadout(app.result, px, py));

    // Wheel up: twice the scale, the pixel under the cursor stays put.
    ImGui_ImplGlfw_ScrollCallback(wb.window(), 0, 1);
    for (int i = 0; i < 2; ++i) wb.frame();
    const float s1 = rv.imageScale;
    EXPECT_FLOAT_EQ(s1, 2 * s0);
    EXPECT_EQ(rv.hoverX, px);
    EXPECT_EQ(rv.hoverY, py);
    EXPECT_EQ(rv.readout, colourReadout(app.result, px, py));
    // Five image pixels right and three down, at the new scale.
    hover(wb, cx + 5 * s1, cy + 3 * s1);
    EXPECT_EQ(rv.hoverX, px + 5);
    EXPECT_EQ(rv.hoverY, py + 3);
    EXPECT_EQ(rv.readout, colourReadout(app.result, px + 5, py + 3));

    // Right-drag by (-37, -23) screen pixels in a few steps: the image moves
    // with the cursor. (ImGui 1.86's GLFW back end takes a button as down
    // while the callback reported a press this frame or GLFW says it is
    // held; no X button is held here, so the press is reported every frame.)
    hover(wb, cx, cy);
    const float x0 = rv.imageX, y0 = rv.imageY;
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_RIGHT, GLFW_PRESS, 0);
    wb.frame();
    for (int step = 1; step <= 4; ++step) {
        ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_RIGHT, GLFW_PRESS, 0);
        hover(wb, cx - 37.0 * step / 4, cy - 23.0 * step / 4, 1);
    }
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_RIGHT, GLFW_RELEASE, 0);
    for (int i = 0; i < 2; ++i) wb.frame();
    EXPECT_FLOAT_EQ(rv.imageX, x0 - 37);
    EXPECT_FLOAT_EQ(rv.imageY, y0 - 23);
    EXPECT_FLOAT_EQ(rv.imageScale, s1);
    // The cursor is over the same image pixel it grabbed.
    EXPECT_EQ(rv.hoverX, px);
    EXPECT_EQ(rv.hoverY, py);
    EXPECT_EQ(rv.readout, colourReadout(app.result, px, py));
    // A right-drag is not a pick.
    EXPECT_FALSE(app.picked);

    // Wheel down about another point: half the scale, and the pixel under
    // the cursor is still the one that was there.
    hover(wb, cx - 30 - 37 + 0.5 * s1, cy - 20 - 23);
    const int qx = rv.hoverX, qy = rv.hoverY;
    ASSERT_GE(qx, 0);
    ASSERT_NE(qx, px);
    ImGui_ImplGlfw_ScrollCallback(wb.window(), 0, -1);
    for (int i = 0; i < 2; ++i) wb.frame();
    EXPECT_FLOAT_EQ(rv.imageScale, s1 / 2);
    EXPECT_EQ(rv.hoverX, qx);
    EXPECT_EQ(rv.hoverY, qy);
    EXPECT_EQ(rv.readout, colourReadout(app.result, qx, qy));
}

// Side by side, the wheel zooms about the cursor over either image: the
// pixel under it stays, also over the GL view on the right.
TEST(GuiResultView, SideBySideZoomKeepsThePixelUnderTheCursorOnBothSides) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    app.view.compare = CompareMode::SideBySide;
    for (int i = 0; i < 2; ++i) wb.frame();
    ResultView& rv = wb.resultView();
    const float s0 = rv.imageScale;
    ASSERT_GT(s0, 0.f);
    for (bool right : {true, false}) {
        SCOPED_TRACE(right ? "over the GL view" : "over the trace");
        const int px = right ? 30 : 120, py = 40;
        const float s = rv.imageScale;
        const double left = rv.imageX + (right ? kW * s + 4 : 0);
        hover(wb, left + (px + 0.5) * s, rv.imageY + (py + 0.5) * s);
        ASSERT_EQ(rv.hoverX, px);
        ASSERT_EQ(rv.hoverY, py);
        ImGui_ImplGlfw_ScrollCallback(wb.window(), 0, 1);
        for (int i = 0; i < 2; ++i) wb.frame();
        EXPECT_FLOAT_EQ(rv.imageScale, 2 * s);
        EXPECT_EQ(rv.hoverX, px);
        EXPECT_EQ(rv.hoverY, py);
        EXPECT_EQ(rv.readout, colourReadout(app.result, px, py));
    }
    EXPECT_FLOAT_EQ(rv.imageScale, 4 * s0);
}

/// The screen's bytes at (x, y) of a capture.
const uint8_t* screenAt(const std::vector<uint8_t>& shot, int fbw, int x, int y) {
    return &shot[(size_t(y) * size_t(fbw) + size_t(x)) * 3];
}

/// Screen pixels of an image drawn 1:1 at (ox, oy), columns [x0, x1), where
/// `want` and `other` differ: how many show `want`, `other`, or neither.
struct Split {
    size_t want = 0, other = 0, neither = 0;
};

Split classify(const std::vector<uint8_t>& shot, int fbw, int ox, int oy, int x0, int x1,
               const std::vector<uint8_t>& want, const std::vector<uint8_t>& other) {
    Split s;
    for (int y = 0; y < kH; ++y)
        for (int x = x0; x < x1; ++x) {
            const uint8_t* p = screenAt(shot, fbw, ox + x, oy + y);
            const size_t i = (size_t(y) * kW + x) * 3;
            const bool isW = p[0] == want[i] && p[1] == want[i + 1] && p[2] == want[i + 2];
            const bool isO = p[0] == other[i] && p[1] == other[i + 1] && p[2] == other[i + 2];
            if (isW && isO) continue;  // the two images agree here: says nothing
            if (isW)
                ++s.want;
            else if (isO)
                ++s.other;
            else
                ++s.neither;
        }
    return s;
}

// Wipe: the traced image left of the line, the GL view right of it, pixel
// for pixel (1:1); moving the line moves the boundary. Side by side: the
// traced image, then the GL view 4 pixels to its right. Heat map: the
// difference heat map of the two.
TEST(GuiResultView, WipeAndSideBySideShowTheGlViewOnOneSideAndTheTraceOnTheOther) {
    REQUIRE_DISPLAY();
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    for (int i = 0; i < 3; ++i) wb.frame();
    Image glImg;
    ASSERT_TRUE(wb.glView().readColor(glImg));
    wb.glView().dirtyOsgState();
    ASSERT_EQ(glImg.width, kW);
    const std::vector<uint8_t> traced = toRGB8(app.result), gl = toRGB8(glImg);
    size_t differ = 0;
    for (size_t i = 0; i < traced.size(); i += 3)
        differ += traced[i] != gl[i] || traced[i + 1] != gl[i + 1] || traced[i + 2] != gl[i + 2];
    ASSERT_GT(differ, size_t(500)) << "GL view and trace too alike to tell apart";

    hover(wb, 2, 2, 1);  // no readout over the image
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(wb.window(), &fbw, &fbh);
    app.view.zoom = 1;
    app.view.panX = app.view.panY = 0;
    ResultView& rv = wb.resultView();
    for (float wipe : {0.5f, 0.7f}) {
        SCOPED_TRACE(wipe);
        app.view.compare = CompareMode::Wipe;
        app.view.wipe = wipe;
        wb.frame();
        wb.captureNextFrame();
        wb.frame();
        ASSERT_EQ(wb.capture().size(), size_t(fbw) * size_t(fbh) * 3);
        ASSERT_FLOAT_EQ(rv.imageScale, 1.f);
        const int ox = int(rv.imageX), oy = int(rv.imageY);
        ASSERT_EQ(float(ox), rv.imageX);
        const int xw = int(std::lround(kW * wipe));
        Split left = classify(wb.capture(), fbw, ox, oy, 0, xw - 2, traced, gl);
        Split right = classify(wb.capture(), fbw, ox, oy, xw + 2, kW, gl, traced);
        std::printf("wipe %.2f: left %zu traced, right %zu GL pixels (of %zu where they differ)\n", wipe, left.want,
                    right.want, differ);
        EXPECT_GT(left.want, 0u) << "left of the line: traced pixels";
        EXPECT_EQ(left.other + left.neither, 0u);
        EXPECT_GT(right.want, 0u) << "right of the line: GL pixels";
        EXPECT_EQ(right.other + right.neither, 0u);
        // The band between the two positions: GL at 0.5, traced at 0.7.
        Split band = classify(wb.capture(), fbw, ox, oy, kW / 2 + 2, int(kW * 0.7f) - 2, wipe > 0.6f ? traced : gl,
                              wipe > 0.6f ? gl : traced);
        EXPECT_GT(band.want, 5u);
        EXPECT_EQ(band.other + band.neither, 0u);
    }

    app.view.compare = CompareMode::SideBySide;
    wb.frame();
    wb.captureNextFrame();
    wb.frame();
    const int ox = int(rv.imageX), oy = int(rv.imageY);
    Split a = classify(wb.capture(), fbw, ox, oy, 0, kW, traced, gl);
    Split b = classify(wb.capture(), fbw, ox + kW + 4, oy, 0, kW, gl, traced);
    EXPECT_GT(a.want, 500u);
    EXPECT_EQ(a.other + a.neither, 0u) << "the left image is not the trace";
    EXPECT_GT(b.want, 500u);
    EXPECT_EQ(b.other + b.neither, 0u) << "the right image is not the GL view";

    // Heat map: compare-gl's heat map of the GL view against the trace
    // (eval/gl_compare.h, every pixel compared), byte for byte at 1:1.
    app.view.compare = CompareMode::HeatMap;
    wb.frame();
    wb.captureNextFrame();
    wb.frame();
    const size_t n = size_t(kW) * size_t(kH);
    TracedPixelClasses all;
    all.width = kW;
    all.height = kH;
    all.coverage.assign(n, 1);
    all.direct.assign(n, 1);
    const std::vector<uint8_t> heat = toRGB8(compareWithGl(gl, all.coverage, app.result, all).heatMap);
    const int hx = int(rv.imageX), hy = int(rv.imageY);
    Split h = classify(wb.capture(), fbw, hx, hy, 0, kW, heat, traced);
    EXPECT_GT(h.want, 500u);
    EXPECT_EQ(h.other + h.neither, 0u) << "the heat map mode does not show the heat map";
}

std::set<std::string> listing(const std::string& dir) {
    std::set<std::string> out;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) out.insert(e.path().string());
    return out;
}

std::string fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Save image (the result view's button): a PNG of the shown bytes, an EXR
// of the float colour, the selected buffer when one is shown; a failed save
// leaves nothing behind and the old file as it was.
TEST(GuiResultView, SaveImageWritesTheResultAtomically) {
    REQUIRE_DISPLAY();
    const std::string dir = test::tempDir("saveimg");
    Workbench wb(options());
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    wb.commands().saveImage(dir + "/r.png");
    wb.commands().saveImage(dir + "/r.exr");
    wb.frame();
    EXPECT_EQ(app.log.errorCount(), 0u) << app.log.lastError();
    EXPECT_TRUE(toRGB8(readImage(dir + "/r.png")) == toRGB8(app.result));
    std::string why;
    EXPECT_TRUE(test::sameImage(readImage(dir + "/r.exr"), app.result, &why)) << why;

    // The shown buffer is what is saved, in `render --aov`'s encoding.
    app.view.buffer = AovKind::Normal;
    ASSERT_TRUE(runUntilAovShown(wb));
    wb.commands().saveImage(dir + "/n.png");
    wb.commands().saveImage(dir + "/n.exr");
    wb.frame();
    EXPECT_EQ(app.log.errorCount(), 0u) << app.log.lastError();
    EXPECT_TRUE(toRGB8(readImage(dir + "/n.png")) == texture(wb));
    EXPECT_TRUE(test::sameImage(readImage(dir + "/n.exr"),
                                aovImage(*app.aov.buffers, AovKind::Normal, AovEncoding::Data), &why))
        << why;
    app.view.buffer.reset();
    wb.frame();

    // Failures: a folder that does not exist, a target that is a folder,
    // an unknown format over an existing file: an error in the log, no new
    // file (no temporary left over), the existing file untouched.
    std::filesystem::create_directory(dir + "/adir.png");
    const std::string old = fileBytes(dir + "/r.png");
    const std::set<std::string> before = listing(dir);
    size_t errors = app.log.errorCount();
    for (const std::string& bad :
         {dir + "/missing/x.png", dir + "/adir.png", dir + "/r.png/x.png", dir + "/r.nosuchformat"}) {
        SCOPED_TRACE(bad);
        wb.commands().saveImage(bad);
        wb.frame();
        EXPECT_EQ(app.log.errorCount(), ++errors) << "no error for a save that cannot work";
        EXPECT_EQ(listing(dir), before);
    }
    EXPECT_EQ(fileBytes(dir + "/r.png"), old);
}

}  // namespace
}  // namespace specula::gui
