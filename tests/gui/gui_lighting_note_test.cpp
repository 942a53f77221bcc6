// The workbench names coarse lit geometry whose lighting the GL view blends
// from the vertices, and shiny faces whose highlights it sees from an infinite
// viewer (core/render/gl_lighting_difference.h): the log has each warning on
// load, and the render settings panel notes it beside "lighting at" while that
// is pixel, beside "viewer" while that is local; none under vertex or gl, or
// for fine geometry.
#include <gtest/gtest.h>

#include <osg/Group>
#include <osgDB/WriteFile>

#include "panels/render_settings_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

std::string writeBall(const t::TempDir& dir, int slices, int stacks) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("room");
    osg::ref_ptr<osg::Geode> ball = t::geodeOf(t::makeSphere({0, 0, 0}, 1.2f, slices, stacks).get(), "ball");
    ball->getOrCreateStateSet()->setAttribute(
        t::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.4f, 0.8f, 1}, {0.7f, 0.7f, 0.7f, 1}, 12).get());
    root->addChild(ball.get());
    root->addChild(t::makeLight(0, {-2.f, 1.5f, 3.f, 1}, {0.9f, 0.9f, 0.9f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                root->getOrCreateStateSet())
                       .get());
    const std::string file = dir.file("ball-" + std::to_string(slices) + ".osgt");
    EXPECT_TRUE(osgDB::writeNodeFile(*root, file));
    return file;
}

int lightingWarnings(const AppState& app) {
    return test::loggedWarnings(app, "differs from GL (per-pixel-lighting)", "room/ball");
}

TEST(GuiLightingNote, LoadWarnsAndThePanelNotesItUnderPixelLightingOnly) {
    t::TempDir dir;
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Session s(rs);
    test::loadAndRender(s, writeBall(dir, 8, 4));
    AppState& app = s.state();
    EXPECT_EQ(lightingWarnings(app), 1);
    EXPECT_NE(app.perPixelLightingNote.find("room/ball"), std::string::npos) << app.perPixelLightingNote;
    EXPECT_NE(render_settings_panel::lightingNote(app).find("vertex"), std::string::npos);
    app.edit.lighting = LightingAt::Vertex;
    EXPECT_EQ(render_settings_panel::lightingNote(app), "");
    test::HeadlessImGui ui;
    Commands cmd;
    for (LightingAt at : {LightingAt::Pixel, LightingAt::Vertex}) {
        app.edit.lighting = at;
        for (int f = 0; f < 3; ++f) ui.frame([&] { render_settings_panel::draw(app, cmd); });
        EXPECT_TRUE(ui.windowDrawn("Render Settings"));
    }

    // Fine geometry: no warning, no note.
    Session fine(rs);
    test::loadAndRender(fine, writeBall(dir, 96, 48));
    EXPECT_EQ(lightingWarnings(fine.state()), 0);
    EXPECT_EQ(fine.state().perPixelLightingNote, "");
    EXPECT_EQ(render_settings_panel::lightingNote(fine.state()), "");
}

TEST(GuiLightingNote, ShinyPanelSeenHeadOnIsNotedBesideTheViewerWhileLocal) {
    t::TempDir dir;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("room");
    // Faces the home view (which looks along +y) and is lit along its axis.
    osg::ref_ptr<osg::Geode> panel =
        t::geodeOf(t::makeQuad4({-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2}, {0, -1, 0}).get(), "panel");
    panel->getOrCreateStateSet()->setAttribute(
        t::makeMaterial({0, 0, 0, 1}, {0.2f, 0.2f, 0.2f, 1}, {0.6f, 0.6f, 0.6f, 1}, 64).get());
    root->addChild(panel.get());
    root->addChild(
        t::makeLight(0, {0, -1, 0, 0}, {0.5f, 0.5f, 0.5f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet())
            .get());
    const std::string file = dir.file("panel.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*root, file));
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Session s(rs);
    test::loadAndRender(s, file);
    AppState& app = s.state();
    EXPECT_EQ(test::loggedWarnings(app, "differs from GL (local-viewer)", "room/panel"), 1);
    EXPECT_EQ(lightingWarnings(app), 0);
    EXPECT_EQ(app.perPixelLightingNote, "");
    EXPECT_NE(app.localViewerNote.find("--viewer gl"), std::string::npos) << app.localViewerNote;
    EXPECT_NE(render_settings_panel::viewerNote(app).find("gl"), std::string::npos);
    app.edit.viewer = ViewerModel::Gl;
    EXPECT_EQ(render_settings_panel::viewerNote(app), "");
    test::HeadlessImGui ui;
    Commands cmd;
    for (ViewerModel v : {ViewerModel::Local, ViewerModel::Gl}) {
        app.edit.viewer = v;
        for (int f = 0; f < 3; ++f) ui.frame([&] { render_settings_panel::draw(app, cmd); });
        EXPECT_TRUE(ui.windowDrawn("Render Settings"));
    }

    // The coarse ball is not shiny enough at its distance to be named for its viewer.
    Session ball(rs);
    test::loadAndRender(ball, writeBall(dir, 8, 4));
    EXPECT_EQ(ball.state().localViewerNote, "");
    EXPECT_EQ(render_settings_panel::viewerNote(ball.state()), "");
}

}  // namespace
}  // namespace specula::gui
