// The workbench names coarse sphere- or reflection-mapped geometry whose
// texgen the GL view evaluates at the vertices
// (core/render/texgen_difference.h): the log has the warning on load, and the
// render settings panel notes it beside "texgen at" while that is hit; none
// under vertex, or for fine geometry.
#include <gtest/gtest.h>

#include <osgDB/WriteFile>

#include "panels/render_settings_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

std::string writeBall(const t::TempDir& dir, int slices, int stacks) {
    const std::string file = dir.file("ball-" + std::to_string(slices) + ".osgt");
    EXPECT_TRUE(osgDB::writeNodeFile(*t::texgenBall(osg::TexGen::SPHERE_MAP, slices, stacks), file));
    return file;
}

TEST(GuiTexgenNote, LoadWarnsAndThePanelNotesItUnderHitOnly) {
    t::TempDir dir;
    const RenderSettings rs = test::sized(64, 40);
    Session s(rs);
    test::loadAndRender(s, writeBall(dir, 8, 4));
    AppState& app = s.state();
    EXPECT_EQ(test::loggedWarnings(app, "differs from GL (texgen-per-hit)", "ball"), 1);
    EXPECT_NE(app.texgenNote.find("--texgen vertex"), std::string::npos) << app.texgenNote;
    EXPECT_NE(render_settings_panel::texgenNote(app).find("vertex"), std::string::npos);
    test::HeadlessImGui ui;
    Commands cmd;
    for (TexgenAt at : {TexgenAt::Hit, TexgenAt::Vertex}) {
        app.edit.texgen = at;
        EXPECT_EQ(render_settings_panel::texgenNote(app).empty(), at == TexgenAt::Vertex);
        for (int f = 0; f < 3; ++f) ui.frame([&] { render_settings_panel::draw(app, cmd); });
        EXPECT_TRUE(ui.windowDrawn("Render Settings"));
    }
    // Applied, the setting reaches the render, and its command line says so.
    app.edit.texgen = TexgenAt::Vertex;
    s.update();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.live.texgen, TexgenAt::Vertex);
    EXPECT_NE(s.commandLine("out.png").find("--texgen vertex"), std::string::npos) << s.commandLine("out.png");

    // Fine geometry: no warning, no note.
    Session fine(rs);
    test::loadAndRender(fine, writeBall(dir, 64, 32));
    EXPECT_EQ(test::loggedWarnings(fine.state(), "texgen-per-hit", "ball"), 0);
    EXPECT_EQ(fine.state().texgenNote, "");
    EXPECT_EQ(render_settings_panel::texgenNote(fine.state()), "");
}

}  // namespace
}  // namespace specula::gui
