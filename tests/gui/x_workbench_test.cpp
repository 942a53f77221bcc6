// The workbench in a real window (Xvfb + Mesa llvmpipe in CI): it opens the
// default scene, renders, the result view's texture holds exactly the bytes
// `specula render` writes, only dirty tiles are uploaded, ImGui and OSG do
// not corrupt each other's GL state, the GL view's camera drives the trace;
// and the real binary's screenshot shows the GL view and the traced image.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <osgGA/EventQueue>
#include <sstream>

#include "app/gui/workbench.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

WorkbenchOptions options(int w, int h) {
    WorkbenchOptions o;
    o.scene = test::defaultScene();
    o.settings.width = w;
    o.settings.height = h;
    o.waitWhenIdle = false;
    return o;
}

bool haveDisplay() {
    return std::getenv("DISPLAY") != nullptr;
}
#define REQUIRE_DISPLAY() \
    ASSERT_TRUE(haveDisplay()) << "no X display: run the GUI tests under xvfb-run (they carry the CTest label gui)"

/// Frames until the last job is done and its tiles are on screen.
using test::runUntilDone;

/// Fraction of pixels that differ from the clear colour by more than a step.
double coveredFraction(const Image& img, Vec3 bg) {
    size_t n = 0;
    for (const Vec3& p : img.pixels)
        if (std::fabs(p.x - bg.x) > 0.02f || std::fabs(p.y - bg.y) > 0.02f || std::fabs(p.z - bg.z) > 0.02f) ++n;
    return double(n) / double(img.pixels.size());
}

TEST(GuiWindow, ResultTextureHoldsTheRenderedBytesUploadedByTile) {
    REQUIRE_DISPLAY();
    Workbench wb(options(200, 120));
    ASSERT_TRUE(runUntilDone(wb)) << wb.session().state().log.lastError();
    for (int i = 0; i < 3; ++i) wb.frame();
    std::vector<uint8_t> tex;
    int w = 0, h = 0;
    ASSERT_TRUE(wb.resultView().readTexture(tex, w, h));
    wb.glView().dirtyOsgState();
    RenderSettings rs;
    rs.width = 200;
    rs.height = 120;
    Image ref = test::engineRender(loadSceneFile(test::defaultScene()).get(), test::defaultScene(), rs);
    EXPECT_EQ(w, 200);
    EXPECT_EQ(h, 120);
    EXPECT_TRUE(tex == toRGB8(ref)) << "the result view's texture differs from the engine's 8-bit image";
    // An edit streams the new image in tile by tile: each tile uploaded
    // once, with its own glTexSubImage2D, and nothing else.
    const uint64_t rects = wb.resultView().uploadedRects(), pixels = wb.resultView().uploadedPixels();
    wb.session().state().doc->root->getOrCreateStateSet()->setMode(
        GL_LIGHT2, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
    wb.commands().sceneEdited(EditScope::Shading);
    ASSERT_TRUE(runUntilDone(wb));
    const int tiles = ((w + 15) / 16) * ((h + 15) / 16);
    EXPECT_EQ(wb.resultView().uploadedRects() - rects, uint64_t(tiles));
    EXPECT_EQ(wb.resultView().uploadedPixels() - pixels, uint64_t(w) * uint64_t(h));
    ASSERT_TRUE(wb.resultView().readTexture(tex, w, h));
    wb.glView().dirtyOsgState();
    Image edited = test::engineRender(wb.session().state().doc->root.get(), test::defaultScene(), rs);
    EXPECT_TRUE(tex == toRGB8(edited));
    EXPECT_FALSE(tex == toRGB8(ref)) << "the edit changed nothing";
}

TEST(GuiWindow, ImGuiDoesNotCorruptOsgState) {
    REQUIRE_DISPLAY();
    Workbench wb(options(160, 90));
    ASSERT_TRUE(runUntilDone(wb));
    Image first;
    ASSERT_TRUE(wb.glView().readColor(first));
    wb.glView().dirtyOsgState();
    Vec3 bg = wb.session().state().scene->background;
    EXPECT_GT(coveredFraction(first, bg), 0.1) << "the GL view shows no geometry";
    // Lit, textured geometry has many distinct colours; a lost lighting state gives few.
    std::set<uint32_t> colours;
    for (const Vec3& p : first.pixels)
        colours.insert(uint32_t(toByte(p.x)) << 16 | uint32_t(toByte(p.y)) << 8 | uint32_t(toByte(p.z)));
    EXPECT_GT(colours.size(), 200u);
    // Many frames of ImGui (the demo window draws every widget type), then OSG again.
    wb.session().state().panels.demo = true;
    for (int i = 0; i < 30; ++i) {
        if (i % 3 == 0) wb.glView().requestRedraw();
        wb.frame();
    }
    wb.glView().requestRedraw();
    wb.frame();
    Image again;
    ASSERT_TRUE(wb.glView().readColor(again));
    wb.glView().dirtyOsgState();
    std::string why;
    EXPECT_TRUE(test::sameImage(first, again, &why)) << "the GL view changed after ImGui frames: " << why;
}

TEST(GuiWindow, GlViewCameraDrivesTheTrace) {
    REQUIRE_DISPLAY();
    Workbench wb(options(160, 90));
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    ASSERT_FALSE(app.userCamera);
    // A drag with the left button over the view: OSG's trackball turns.
    osgGA::EventQueue* q = wb.glView().eventQueue();
    q->mouseButtonPress(80, 45, 1);
    for (int i = 1; i <= 5; ++i) q->mouseMotion(80.f + 6.f * float(i), 45.f + 2.f * float(i));
    q->mouseButtonRelease(110, 55, 1);
    wb.glView().requestRedraw();
    ASSERT_TRUE(runUntilDone(wb));
    ASSERT_TRUE(app.userCamera);
    CameraDef c = wb.glView().camera();
    bool lowRes = false;
    for (const TimingRecord& r : app.history.records()) lowRes |= r.job == wb.session().lastJob() && r.passScale > 1;
    EXPECT_TRUE(lowRes) << "a camera move did not start with a low-resolution pass";
    RenderSettings rs;
    rs.width = 160;
    rs.height = 90;
    rs.camera.eye = c.eye;
    rs.camera.center = c.center;
    rs.camera.up = c.up;
    rs.camera.fovyDeg = c.fovyDeg;
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, rs), &why)) << why;
}

Image crop(const Image& shot, float x0, float y0, float scale, int w, int h) {
    Image out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int sx = int(x0 + (float(x) + 0.5f) * scale), sy = int(y0 + (float(y) + 0.5f) * scale);
            out.at(x, y) = (sx >= 0 && sy >= 0 && sx < shot.width && sy < shot.height) ? shot.at(sx, sy) : Vec3(-1.f);
        }
    return out;
}

double matchingFraction(const Image& a, const Image& b) {
    size_t same = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (std::fabs(a.pixels[i].x - b.pixels[i].x) <= 1.5f / 255 &&
            std::fabs(a.pixels[i].y - b.pixels[i].y) <= 1.5f / 255 &&
            std::fabs(a.pixels[i].z - b.pixels[i].z) <= 1.5f / 255)
            ++same;
    return double(same) / double(a.pixels.size());
}

TEST(GuiWindow, RealBinaryScreenshotShowsGlViewAndTrace) {
    REQUIRE_DISPLAY();
    std::string dir = test::tempDir("shot");
    const std::string scene = test::defaultScene();
    std::string out;
    int rc = specula::test::runSpecula("gui " + scene + " --width 320 --height 180 --frames 3 --screenshot " + dir +
                                           "/shot.png --save-result " + dir + "/result.png --save-gl " + dir +
                                           "/gl.png --layout-json " + dir + "/layout.json --timeout 120",
                                       &out);
    ASSERT_EQ(rc, 0) << out;
    rc = specula::test::runSpecula("render " + scene + " --width 320 --height 180 --out " + dir + "/render.png", &out);
    ASSERT_EQ(rc, 0) << out;
    // The result view's image is `specula render`'s, byte for byte.
    Image result = readImage(dir + "/result.png"), render = readImage(dir + "/render.png");
    EXPECT_TRUE(toRGB8(result) == toRGB8(render)) << "workbench and `specula render` differ";

    std::ifstream in(dir + "/layout.json");
    std::stringstream ss;
    ss << in.rdbuf();
    nlohmann::json layout = nlohmann::json::parse(ss.str(), nullptr, false);
    ASSERT_FALSE(layout.is_discarded()) << ss.str();
    Image shot = readImage(dir + "/shot.png"), gl = readImage(dir + "/gl.png");
    auto region = [&](const char* key) {
        const auto& r = layout[key];
        return crop(shot, r["x"].get<float>(), r["y"].get<float>(), r["scale"].get<float>(), r["width"].get<int>(),
                    r["height"].get<int>());
    };
    // Where the layout says, the screenshot shows the traced image and the GL view.
    EXPECT_GT(matchingFraction(region("result"), render), 0.99);
    EXPECT_GT(matchingFraction(region("gl"), gl), 0.99);
    EXPECT_GT(coveredFraction(gl, Vec3(0.2f, 0.2f, 0.4f)), 0.1) << "the GL view is empty";
}

TEST(GuiWindow, UnsavedEditsAreNotLostOnQuitOrOpen) {
    REQUIRE_DISPLAY();
    // Clean: closing the window closes the workbench.
    {
        Workbench clean(options(64, 36));
        ASSERT_TRUE(runUntilDone(clean));
        glfwSetWindowShouldClose(clean.window(), GLFW_TRUE);
        clean.frame();
        EXPECT_TRUE(clean.closing());
    }
    Workbench wb(options(64, 36));
    ASSERT_TRUE(runUntilDone(wb));
    AppState& app = wb.session().state();
    // Edited: closing asks first, and the workbench stays.
    app.doc->root->getOrCreateStateSet()->setMode(GL_LIGHT1, osg::StateAttribute::OFF | osg::StateAttribute::OVERRIDE);
    wb.commands().sceneEdited(EditScope::Shading);
    wb.frame();
    ASSERT_TRUE(app.doc->dirty);
    glfwSetWindowShouldClose(wb.window(), GLFW_TRUE);
    for (int i = 0; i < 3; ++i) wb.frame();
    EXPECT_FALSE(wb.closing());
    EXPECT_TRUE(wb.askingAboutUnsavedEdits());
    EXPECT_FALSE(glfwWindowShouldClose(wb.window()));
    // Opening another scene asks too, and keeps the edited one meanwhile.
    const osg::Node* root = app.doc->root.get();
    wb.commands().load(test::defaultScene());
    for (int i = 0; i < 3; ++i) wb.frame();
    EXPECT_EQ(app.doc->root.get(), root);
    EXPECT_TRUE(app.doc->dirty);
}

TEST(GuiWindow, GuiVerbRejectsBadFlagsClearly) {
    std::string out;
    int rc = specula::test::runSpecula("gui --frames nope", &out);
    EXPECT_EQ(rc, 1);
    EXPECT_NE(out.find("--frames"), std::string::npos) << out;
    rc = specula::test::runSpecula("gui --bench-edit --bench-edit-mode rotate", &out);
    EXPECT_EQ(rc, 1);
    EXPECT_NE(out.find("--bench-edit-mode: 'rotate' is not light or transform"), std::string::npos) << out;
}

}  // namespace
}  // namespace specula::gui
