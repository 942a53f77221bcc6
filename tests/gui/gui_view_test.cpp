// Reproducible views: the workbench's view copied as a `specula render`
// command line writes exactly the image the workbench shows, and a preset
// saved from it (settings and camera) restores that view.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "app/gui/command_line.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

RenderSettings small() {
    RenderSettings s;
    s.width = 112;
    s.height = 63;
    return s;
}

/// Moves the camera as the trackball does (odd digits on purpose) and changes settings.
void moveAndChange(Session& s) {
    AppState& app = s.state();
    CameraDef c = app.scene->camera;
    c.eye = c.eye + Vec3(0.3172f, -0.2291f, 0.1713f);
    c.center = c.center + Vec3(0.01f, 0.0273f, -0.0191f);
    c.up = normalize(c.up + Vec3(0.013f, 0.0f, 0.0f));
    c.fovyDeg = 33.37f;
    s.setUserCamera(c);
    app.edit.depth = 3;
    app.edit.fresnel = FresnelModel::Schlick;
    app.edit.mip = MipMode::Nearest;
    app.edit.spp = 2;
    app.edit.headlight = false;
    s.update();  // applies the settings edit
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_EQ(app.live.depth, 3);
}

TEST(GuiView, CopiedCommandLineReproducesTheImageByteForByte) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    moveAndChange(s);
    AppState& app = s.state();
    app.program = SPECULA_BINARY;
    const std::string out = test::tempDir("view-cli") + "/view's image.png";  // a quote and a space to quote
    const std::string line = viewCommandLine(app, out);
    ASSERT_NE(line.find(" --eye "), std::string::npos) << line;
    ASSERT_NE(line.find(" --fovy 33.3699989"), std::string::npos) << line;
    ASSERT_NE(line.find(" --no-headlight"), std::string::npos) << line;
    ASSERT_EQ(std::system((line + " >/dev/null").c_str()), 0) << line;
    EXPECT_TRUE(toRGB8(readImage(out)) == toRGB8(app.result)) << "the command line's image differs: " << line;
    // Stricter than bytes: as EXR the command's floats are the workbench's
    // exactly (a camera rounded to fewer digits moves them, if not the bytes).
    const std::string exr = test::tempDir("view-cli") + "/view.exr";
    const std::string exrLine = viewCommandLine(app, exr);
    ASSERT_EQ(std::system((exrLine + " >/dev/null").c_str()), 0) << exrLine;
    std::string why;
    EXPECT_TRUE(test::sameImage(readImage(exr), app.result, &why)) << why << ": " << exrLine;
}

TEST(GuiView, APresetSavedFromTheViewRestoresItsCameraAndSettings) {
    const std::string dir = test::tempDir("view-presets");
    setenv("SPECULA_PRESET_DIR", dir.c_str(), 1);
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    const Image home = s.state().result;
    moveAndChange(s);
    AppState& app = s.state();
    const Image view = app.result;
    ASSERT_TRUE(s.savePreset("my-view"));
    ASSERT_TRUE(std::filesystem::exists(dir + "/my-view.json"));
    EXPECT_FALSE(s.savePreset("../escape"));

    // Back home with the default settings, then the preset.
    s.resetCamera();
    app.edit = small();
    s.update();
    ASSERT_TRUE(s.waitForRender(60));
    std::string why;
    ASSERT_TRUE(test::sameImage(app.result, home, &why)) << why;
    const uint64_t cameraVersion = app.cameraVersion;
    ASSERT_TRUE(s.applyPreset("my-view"));
    s.update();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(app.userCamera);
    EXPECT_GT(app.cameraVersion, cameraVersion) << "the GL view is not told to follow";
    EXPECT_TRUE(test::sameImage(app.result, view, &why)) << "the preset did not restore the view: " << why;
    EXPECT_EQ(app.edits.entries().back().label, "preset camera");

    // The same preset on the command line gives the same image too.
    const std::string out = dir + "/preset.png";
    const std::string line = std::string(SPECULA_BINARY) + " render " + shellQuote(app.doc->path) + " --preset " +
                             shellQuote(dir + "/my-view.json") + " --out " + shellQuote(out) + " >/dev/null";
    ASSERT_EQ(std::system(line.c_str()), 0) << line;
    EXPECT_TRUE(toRGB8(readImage(out)) == toRGB8(view)) << line;
    unsetenv("SPECULA_PRESET_DIR");
}

}  // namespace
}  // namespace specula::gui

namespace specula::gui {
namespace {

// A pick explains a pixel without changing what the material panel edits,
// unless nothing was selected or the user asks for picks to select.
TEST(GuiView, APickKeepsTheSelectionUnlessAsked) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableLink* mirror = nullptr;
    for (size_t i = 0; i < app.scene->drawables.size(); ++i)
        if (app.scene->drawables[i].pathString().find("Mirror") != std::string::npos) mirror = &app.graph->drawables[i];
    ASSERT_NE(mirror, nullptr);
    // The pixel at the image centre hits something that is not the mirror.
    int x = -1, y = -1;
    for (int py = 0; py < small().height && x < 0; ++py)
        for (int px = 0; px < small().width && x < 0; ++px) {
            app.selection.clear();
            s.pickPixel(px, py);
            if (app.picked->triangle >= 0 && app.selection.node() != mirror->nodePath.back()) x = px, y = py;
        }
    ASSERT_GE(x, 0);
    EXPECT_FALSE(app.selection.empty()) << "with nothing selected a pick selects";
    app.selection.set(mirror->nodePath);
    s.pickPixel(x, y);
    EXPECT_EQ(app.selection.node(), mirror->nodePath.back()) << "the pick changed the selection";
    ASSERT_NE(app.inspected, nullptr) << "the pick still feeds the inspector";
    app.pickSelects = true;
    s.pickPixel(x, y);
    EXPECT_NE(app.selection.node(), mirror->nodePath.back()) << "picks select when asked to";
}

}  // namespace
}  // namespace specula::gui
