// The workbench names a scene whose broad highlights the tracer's Phong term
// cannot draw as the GL view does (core/render/specular_models.h): the log
// has the warning on load, and the render settings panel shows a note beside
// the specular model while it is phong, none under blinn.
#include <gtest/gtest.h>

#include <osg/Group>
#include <osg/Material>
#include <osgDB/WriteFile>

#include "panels/render_settings_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

std::string writeQuad(const ::specula::test::TempDir& dir, float specular, float shininess) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("room");
    osg::ref_ptr<osg::Geode> quad = ::specula::test::geodeOf(::specula::test::makeQuad(-1, -1, 1, 1, 0).get(), "satin");
    quad->getOrCreateStateSet()->setAttribute(::specula::test::makeMaterial(
        {0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.3f, 0.6f, 1}, {specular, specular, specular, 1}, shininess));
    root->addChild(quad);
    const std::string file = dir.file("quad-" + std::to_string(int(shininess * 100)) + ".osgt");
    EXPECT_TRUE(osgDB::writeNodeFile(*root, file));
    return file;
}

int phongWarnings(const AppState& app) {
    return test::loggedWarnings(app, "differs from GL (phong-specular)", "room/satin");
}

TEST(GuiSpecularNote, LoadWarnsAndThePanelNotesItUnderPhongOnly) {
    ::specula::test::TempDir dir;
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Session s(rs);
    test::loadAndRender(s, writeQuad(dir, 0.8f, 0.34f));
    AppState& app = s.state();
    EXPECT_EQ(phongWarnings(app), 1);
    EXPECT_NE(app.phongSpecularNote.find("room/satin"), std::string::npos) << app.phongSpecularNote;
    EXPECT_NE(render_settings_panel::specularNote(app).find("blinn"), std::string::npos);
    app.edit.specular = SpecularModel::Blinn;
    EXPECT_EQ(render_settings_panel::specularNote(app), "");
    // The panel draws with the note (and without it).
    test::HeadlessImGui ui;
    Commands cmd;
    for (SpecularModel m : {SpecularModel::Phong, SpecularModel::Blinn}) {
        app.edit.specular = m;
        for (int f = 0; f < 3; ++f) ui.frame([&] { render_settings_panel::draw(app, cmd); });
        EXPECT_TRUE(ui.windowDrawn("Render Settings"));
    }

    // A narrow highlight: no warning, no note.
    Session narrow(rs);
    test::loadAndRender(narrow, writeQuad(dir, 0.8f, 96.f));
    EXPECT_EQ(phongWarnings(narrow.state()), 0);
    EXPECT_EQ(narrow.state().phongSpecularNote, "");
    EXPECT_EQ(render_settings_panel::specularNote(narrow.state()), "");
}

}  // namespace
}  // namespace specula::gui
