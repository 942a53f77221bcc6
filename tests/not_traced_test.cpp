// What the tracer does not draw as GL does is named, never dropped silently
// (core/scene/not_traced.h): the `not_traced` list with node paths, the
// once-per-kind warning, `specula info` and its JSON.
#include "core/scene/not_traced.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <osg/Camera>
#include <osg/Geode>
#include <osg/Program>
#include <osgDB/WriteFile>
#include <osgFX/Scribe>
#include <osgParticle/ParticleSystem>
#include <osgShadow/ShadowedScene>
#include <osgText/Text3D>
#include <osgText/Text>

#include "core/scene/extract.h"
#include "tests/test_util.h"

namespace specula {
namespace {

/// A custom drawable that is not an osg::Geometry.
struct OwnDrawable : osg::Drawable {
    OwnDrawable() = default;
    OwnDrawable(const OwnDrawable& o, const osg::CopyOp& op) : osg::Drawable(o, op) {}
    META_Object(specula_test, OwnDrawable)
};

osg::ref_ptr<osg::Group> named(osg::Group* g, const std::string& name) {
    g->setName(name);
    return g;
}

/// root { "shaded" (GLSL program) { quad }, "plain" { quad } }
osg::ref_ptr<osg::Group> programScene() {
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    osg::ref_ptr<osg::Group> shaded = named(new osg::Group, "shaded");
    shaded->getOrCreateStateSet()->setAttributeAndModes(new osg::Program);
    shaded->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "quad"));
    osg::ref_ptr<osg::Group> plain = named(new osg::Group, "plain");
    plain->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -1).get(), "quad2"));
    osg::ref_ptr<osg::Group> shaded2 = named(new osg::Group, "shaded2");
    shaded2->getOrCreateStateSet()->setAttributeAndModes(new osg::Program);
    plain->addChild(shaded2);
    root->addChild(shaded);
    root->addChild(plain);
    return root;
}

std::vector<std::string> kindsAt(const RenderScene& s, const std::string& path) {
    std::vector<std::string> k;
    for (const auto& n : s.notTraced)
        if (n.path == path) k.push_back(n.kind);
    return k;
}

TEST(NotTraced, GlslProgramIsListedWithItsPath) {
    std::vector<std::string> w;
    RenderScene s = extractScene(programScene().get(), "t", ExtractOptions{}, w);
    ASSERT_EQ(s.notTraced.size(), 2u);
    EXPECT_EQ(kindsAt(s, "root/shaded"), std::vector<std::string>{"glsl-program"});
    EXPECT_EQ(kindsAt(s, "root/plain/shaded2"), std::vector<std::string>{"glsl-program"});
    // One warning for the kind, naming both paths.
    int lines = 0;
    for (const auto& x : w)
        if (x.find("not traced (glsl-program)") != std::string::npos) {
            ++lines;
            EXPECT_NE(x.find("root/shaded"), std::string::npos) << x;
            EXPECT_NE(x.find("root/plain/shaded2"), std::string::npos) << x;
        }
    EXPECT_EQ(lines, 1);
    // The geometry beneath the program is still traced (with the fixed-function state).
    EXPECT_EQ(s.triangleCount(), 4u);
}

TEST(NotTraced, EveryKindOfTheTableIsFound) {
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "quad"));
    osg::ref_ptr<osg::Geode> texts = new osg::Geode;
    texts->setName("labels");
    osg::ref_ptr<osgText::Text> text = new osgText::Text;
    text->setName("label");
    text->setText("hello");
    texts->addDrawable(text.get());
    osg::ref_ptr<osgText::Text> shadowed_label = new osgText::Text;
    shadowed_label->setName("shadowed-label");
    shadowed_label->setText("hello");
    shadowed_label->setBackdropType(osgText::Text::DROP_SHADOW_BOTTOM_RIGHT);
    texts->addDrawable(shadowed_label.get());
    osg::ref_ptr<osgText::Text3D> text3d = new osgText::Text3D;
    text3d->setName("label3d");
    text3d->setText("hello");
    texts->addDrawable(text3d.get());
    osg::ref_ptr<OwnDrawable> own = new OwnDrawable;
    own->setName("own");
    texts->addDrawable(own.get());
    osg::ref_ptr<osgParticle::ParticleSystem> ps = new osgParticle::ParticleSystem;
    ps->setName("fire");
    texts->addDrawable(ps.get());
    root->addChild(texts);
    osg::ref_ptr<osgFX::Scribe> fx = new osgFX::Scribe;
    fx->setName("scribe");
    fx->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 1).get(), "inner"));
    root->addChild(fx);
    osg::ref_ptr<osgShadow::ShadowedScene> shadowed = new osgShadow::ShadowedScene;
    shadowed->setName("shadowed");
    root->addChild(shadowed);
    osg::ref_ptr<osg::Camera> rtt = new osg::Camera;
    rtt->setName("rtt");
    rtt->setRenderOrder(osg::Camera::PRE_RENDER);
    root->addChild(rtt);
    osg::ref_ptr<osg::Geometry> adj = test::makeQuad(-1, -1, 1, 1, 2);
    adj->addPrimitiveSet(new osg::DrawArrays(GL_LINES_ADJACENCY, 0, 4));
    root->addChild(test::geodeOf(adj.get(), "adjacent"));

    std::vector<std::string> w;
    RenderScene s = extractScene(root.get(), "t", ExtractOptions{}, w);
    // osgText::Text is traced (text_test.cpp); its backdrop is not, nor is Text3D.
    EXPECT_TRUE(kindsAt(s, "root/labels/label").empty());
    EXPECT_EQ(kindsAt(s, "root/labels/shadowed-label"), std::vector<std::string>{"osgtext-effect"});
    EXPECT_EQ(kindsAt(s, "root/labels/label3d"), std::vector<std::string>{"osgtext"});
    EXPECT_EQ(kindsAt(s, "root/labels/own"), std::vector<std::string>{"drawable-not-geometry"});
    EXPECT_EQ(kindsAt(s, "root/labels/fire"), std::vector<std::string>{"osgparticle-system"});
    EXPECT_EQ(kindsAt(s, "root/scribe"), std::vector<std::string>{"osgfx-effect"});
    EXPECT_EQ(kindsAt(s, "root/shadowed"), std::vector<std::string>{"osgshadow-technique"});
    EXPECT_EQ(kindsAt(s, "root/rtt"), std::vector<std::string>{"camera-outside-view"});
    EXPECT_EQ(kindsAt(s, "root/adjacent/[Geometry]"), std::vector<std::string>{"primitive-mode"});
    // Every kind found is in the table and warned once.
    for (const auto& k : notTracedKinds()) {
        int n = 0;
        for (const auto& x : w) n += x.find("not traced (" + std::string(k.kind) + ")") != std::string::npos;
        const bool present =
            std::any_of(s.notTraced.begin(), s.notTraced.end(), [&](const NotTraced& t) { return t.kind == k.kind; });
        EXPECT_EQ(n, present ? 1 : 0) << k.kind;
    }
    // The scribe's child is traced.
    bool inner = false;
    for (const auto& d : s.drawables) inner |= d.pathString().find("root/scribe/inner") == 0;
    EXPECT_TRUE(inner);
}

TEST(NotTraced, SceneWithoutAnyListsNothing) {
    std::vector<std::string> w;
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get());
    RenderScene s = extractScene(g.get(), "t", ExtractOptions{}, w);
    EXPECT_TRUE(s.notTraced.empty());
    for (const auto& x : w) EXPECT_EQ(x.find("not traced"), std::string::npos) << x;
}

TEST(NotTraced, CliWarnsOncePerKindAndInfoListsThem) {
    test::TempDir dir;
    const std::string file = dir.file("program.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*programScene(), file));
    for (const std::string verb : {"render", "inspect"}) {
        std::string out;
        std::string args = verb + " " + test::shellQuote(file) + " --width 16 --height 12";
        args += verb == "render" ? " --out " + test::shellQuote(dir.file("o.png")) : " --pixel 8,6";
        ASSERT_EQ(test::runSpecula(args, &out), 0) << out;
        size_t n = 0;
        for (size_t at = out.find("not traced (glsl-program)"); at != std::string::npos;
             at = out.find("not traced (glsl-program)", at + 1))
            ++n;
        EXPECT_EQ(n, 1u) << verb << ": " << out;
    }
    std::string json;
    ASSERT_EQ(test::runSpecula("info " + test::shellQuote(file) + " --json", &json), 0) << json;
    // stderr (the warning) comes first in the combined output; the JSON starts at the first '{'.
    nlohmann::json j = nlohmann::json::parse(json.substr(json.find('{')));
    ASSERT_TRUE(j["not_traced"].is_array());
    bool found = false;
    for (const auto& e : j["not_traced"])
        if (e["kind"] == "glsl-program" && e["path"] == "root/shaded") found = true;
    EXPECT_TRUE(found) << j["not_traced"].dump();
    std::string text;
    ASSERT_EQ(test::runSpecula("info " + test::shellQuote(file), &text), 0);
    EXPECT_NE(text.find("not_traced\n  glsl-program  root/shaded\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace specula
