// The workbench names textures whose minification under --mip off (the
// default) differs from the GL view's own min filters
// (core/render/mip_difference.h): the log has the warning on load, and the
// render settings panel notes it beside "mip mode" while that is off.
#include <gtest/gtest.h>

#include "panels/render_settings_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

TEST(GuiMipNote, MinifiedTexturesAreNotedBesideTheMipModeWhileOff) {
    const RenderSettings rs = test::sized(64, 40);
    Session s(rs);
    test::loadAndRender(s, t::sourcePath("scenes/mirror-lights.osgt"));
    AppState& app = s.state();
    // The brick box and the floor are minified in the home view, their textures LINEAR_MIPMAP_LINEAR.
    EXPECT_EQ(test::loggedWarnings(app, "differs from GL (mip-filter)", "MirrorLights/"), 1);
    EXPECT_NE(app.mipFilterNote.find("--mip gl"), std::string::npos) << app.mipFilterNote;
    EXPECT_NE(render_settings_panel::mipNote(app).find("gl"), std::string::npos);
    test::HeadlessImGui ui;
    Commands cmd;
    for (MipMode m : {MipMode::Off, MipMode::Trilinear, MipMode::Gl}) {
        app.edit.mip = m;
        EXPECT_EQ(render_settings_panel::mipNote(app).empty(), m != MipMode::Off);
        for (int f = 0; f < 3; ++f) ui.frame([&] { render_settings_panel::draw(app, cmd); });
        EXPECT_TRUE(ui.windowDrawn("Render Settings"));
    }

    // Untextured: no warning, no note.
    Session plain(rs);
    test::loadAndRender(plain, t::sourcePath("scenes/cornell-box.osgt"));
    EXPECT_EQ(plain.state().mipFilterNote, "");
    EXPECT_EQ(render_settings_panel::mipNote(plain.state()), "");
}

TEST(GuiMipNote, TheNoteFollowsTheCameraTheUserMoves) {
    // The figure is what the camera sees: turned to the sky (straight up
    // from the home eye, nothing textured in view) the note goes; home again,
    // it is back as it was.
    const RenderSettings rs = test::sized(64, 40);
    Session s(rs);
    test::loadAndRender(s, t::sourcePath("scenes/mirror-lights.osgt"));
    AppState& app = s.state();
    const std::string home = app.mipFilterNote;
    ASSERT_FALSE(home.empty());
    CameraDef c = app.scene->camera;
    c.center = c.eye + Vec3(0, 0, 10);
    c.up = Vec3(0, 1, 0);
    s.setUserCamera(c);
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.mipFilterNote, "") << "looking at the sky";
    EXPECT_EQ(render_settings_panel::mipNote(app), "");
    s.resetCamera();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.mipFilterNote, home);
}

}  // namespace
}  // namespace specula::gui
