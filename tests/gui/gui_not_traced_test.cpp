// The workbench names what the tracer does not trace: the scene tree marks
// the drawable GL draws with it ("[not traced: glsl-program]") and the log
// has the warning.
#include <gtest/gtest.h>

#include <osg/Program>
#include <osgDB/WriteFile>

#include "panels/scene_tree_panel.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

TEST(GuiNotTraced, SceneTreeMarksTheNodeAndTheLogSaysSo) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    osg::ref_ptr<osg::Group> shaded = new osg::Group;
    shaded->setName("shaded");
    shaded->getOrCreateStateSet()->setAttributeAndModes(::specula::test::makeShadedProgram().get());
    shaded->addChild(::specula::test::geodeOf(::specula::test::makeQuad(-1, -1, 1, 1, 0).get(), "quad"));
    root->addChild(shaded);
    ::specula::test::TempDir dir;
    const std::string file = dir.file("program.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*root, file));

    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Session s(rs);
    test::loadAndRender(s, file);
    const AppState& app = s.state();
    osg::Group* loaded = app.doc->root->asGroup();
    ASSERT_NE(loaded, nullptr);
    osg::Node* shadedNode = loaded->getChild(0);
    // The drawable GL draws with the program is marked, not the groups above it.
    osg::Node* quadGeode = shadedNode->asGroup()->getChild(0);
    osg::NodePath drawablePath{loaded, shadedNode, quadGeode, quadGeode->asGroup()->getChild(0)};
    EXPECT_EQ(scene_tree_panel::notTracedMark(app, drawablePath), "  [not traced: glsl-program]");
    osg::NodePath path{loaded, shadedNode};
    EXPECT_EQ(scene_tree_panel::notTracedMark(app, path), "");
    osg::NodePath quadPath{loaded, shadedNode, quadGeode};
    EXPECT_EQ(scene_tree_panel::notTracedMark(app, quadPath), "");
    osg::NodePath rootPath{loaded};
    EXPECT_EQ(scene_tree_panel::notTracedMark(app, rootPath), "");
    bool logged = false;
    for (const LogEntry& e : app.log.entries())
        logged |= e.level == LogLevel::Warning && e.text.find("not traced (glsl-program)") != std::string::npos &&
                  e.text.find("root/shaded/quad/[Geometry]") != std::string::npos;
    EXPECT_TRUE(logged);
}

}  // namespace
}  // namespace specula::gui
