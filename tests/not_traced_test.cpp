// What the tracer does not draw as GL does is named, never dropped silently
// (core/scene/not_traced.h): the `not_traced` list with node paths, the
// once-per-kind warning, `specula info` and its JSON.
#include "core/scene/not_traced.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <nlohmann/json.hpp>
#include <osg/AutoTransform>
#include <osg/BlendFunc>
#include <osg/Camera>
#include <osg/ClipNode>
#include <osg/ClipPlane>
#include <osg/ColorMask>
#include <osg/CullFace>
#include <osg/Depth>
#include <osg/Fog>
#include <osg/FragmentProgram>
#include <osg/Geode>
#include <osg/Hint>
#include <osg/LOD>
#include <osg/Light>
#include <osg/LineStipple>
#include <osg/LineWidth>
#include <osg/LogicOp>
#include <osg/Point>
#include <osg/PointSprite>
#include <osg/PolygonMode>
#include <osg/PolygonOffset>
#include <osg/PolygonStipple>
#include <osg/PrimitiveRestartIndex>
#include <osg/Program>
#include <osg/Projection>
#include <osg/Sampler>
#include <osg/Scissor>
#include <osg/Stencil>
#include <osg/TexEnvFilter>
#include <osg/TexGenNode>
#include <osg/Texture1D>
#include <osg/Texture2D>
#include <osg/Texture3D>
#include <osg/TextureRectangle>
#include <osg/Viewport>
#include <osgDB/WriteFile>
#include <osgFX/Scribe>
#include <osgParticle/ParticleSystem>
#include <osgShadow/ShadowedScene>
#include <osgText/Text3D>
#include <osgText/Text>
#include <set>

#include "core/scene/extract.h"
#include "tests/not_traced_cases.h"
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

/// root { "shaded" (GLSL program) { quad }, "plain" { quad2, "shaded2" (GLSL program) { quad3 } } }
osg::ref_ptr<osg::Group> programScene() {
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    osg::ref_ptr<osg::Group> shaded = named(new osg::Group, "shaded");
    shaded->getOrCreateStateSet()->setAttributeAndModes(test::makeShadedProgram().get());
    shaded->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "quad"));
    osg::ref_ptr<osg::Group> plain = named(new osg::Group, "plain");
    plain->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -1).get(), "quad2"));
    osg::ref_ptr<osg::Group> shaded2 = named(new osg::Group, "shaded2");
    shaded2->getOrCreateStateSet()->setAttributeAndModes(test::makeShadedProgram().get());
    shaded2->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -2).get(), "quad3"));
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
    // Named at the drawables it is drawn with, not at the groups that hold it.
    ASSERT_EQ(s.notTraced.size(), 2u);
    EXPECT_EQ(kindsAt(s, "root/shaded/quad/[Geometry]"), std::vector<std::string>{"glsl-program"});
    EXPECT_EQ(kindsAt(s, "root/plain/shaded2/quad3/[Geometry]"), std::vector<std::string>{"glsl-program"});
    // One warning for the kind, naming both paths.
    int lines = 0;
    for (const auto& x : w)
        if (x.find("not traced (glsl-program)") != std::string::npos) {
            ++lines;
            EXPECT_NE(x.find("root/shaded/quad/[Geometry]"), std::string::npos) << x;
            EXPECT_NE(x.find("root/plain/shaded2/quad3/[Geometry]"), std::string::npos) << x;
        }
    EXPECT_EQ(lines, 1);
    // The geometry beneath the program is still traced (with the fixed-function state).
    EXPECT_EQ(s.triangleCount(), 6u);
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
        if (e["kind"] == "glsl-program" && e["path"] == "root/shaded/quad/[Geometry]") found = true;
    EXPECT_TRUE(found) << j["not_traced"].dump();
    std::string text;
    ASSERT_EQ(test::runSpecula("info " + test::shellQuote(file), &text), 0);
    EXPECT_NE(text.find("not_traced\n  glsl-program  root/shaded/quad/[Geometry]\n"), std::string::npos) << text;
}

/// One state (or node) per kind of fixed-function GL the tracer does not
/// reproduce, each on its own group "root/<kind>" over a quad.
struct StateCase {
    const char* kind;
    std::function<osg::ref_ptr<osg::Group>()> make;  // the group, its state set filled
};

osg::ref_ptr<osg::Group> withState(const std::function<void(osg::StateSet&)>& fill) {
    osg::ref_ptr<osg::Group> g = new osg::Group;
    fill(*g->getOrCreateStateSet());
    return g;
}

osg::ref_ptr<osg::Image> image1x1() {
    osg::ref_ptr<osg::Image> im = new osg::Image;
    im->allocateImage(1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    std::fill_n(im->data(), 4, 255);
    return im;
}

const std::vector<StateCase>& stateCases() {
    using SA = osg::StateAttribute;
    static const std::vector<StateCase> cases = {
        {"polygon-mode",
         [] {
             return withState([](osg::StateSet& ss) {
                 ss.setAttribute(new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, osg::PolygonMode::LINE));
             });
         }},
        {"polygon-mode",
         [] {
             return withState([](osg::StateSet& ss) {
                 ss.setAttribute(new osg::PolygonMode(osg::PolygonMode::BACK, osg::PolygonMode::POINT));
             });
         }},
        {"clip-plane",
         [] {
             return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::ClipPlane(0, 1, 0, 0, 0)); });
         }},
        {"clip-plane",
         [] {
             osg::ref_ptr<osg::ClipNode> c = new osg::ClipNode;
             c->addClipPlane(new osg::ClipPlane(0, 1, 0, 0, 0));
             return osg::ref_ptr<osg::Group>(c.get());
         }},
        {"texgen-node", [] { return osg::ref_ptr<osg::Group>(new osg::TexGenNode); }},
        {"texture-target",
         [] {
             return withState([](osg::StateSet& ss) {
                 osg::ref_ptr<osg::Texture1D> t = new osg::Texture1D;
                 t->setImage(image1x1());
                 ss.setTextureAttributeAndModes(0, t.get());
             });
         }},
        {"texture-target",
         [] { return withState([](osg::StateSet& ss) { ss.setTextureAttributeAndModes(1, new osg::Texture3D); }); }},
        {"texture-target",
         [] {
             return withState([](osg::StateSet& ss) { ss.setTextureAttributeAndModes(0, new osg::TextureRectangle); });
         }},
        {"texture-sampler",
         [] { return withState([](osg::StateSet& ss) { ss.setTextureAttribute(0, new osg::TexEnvFilter(0.5f)); }); }},
        {"texture-sampler",
         [] { return withState([](osg::StateSet& ss) { ss.setTextureAttribute(0, new osg::Sampler); }); }},
        {"depth-state",
         [] {
             return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Depth(osg::Depth::ALWAYS)); });
         }},
        {"depth-state",
         [] {
             return withState(
                 [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Depth(osg::Depth::LESS, 0.0, 1.0, false)); });
         }},
        {"depth-state", [] { return withState([](osg::StateSet& ss) { ss.setMode(GL_DEPTH_TEST, SA::OFF); }); }},
        {"color-mask",
         [] {
             return withState([](osg::StateSet& ss) { ss.setAttribute(new osg::ColorMask(true, false, true, true)); });
         }},
        {"stencil",
         [] {
             return withState([](osg::StateSet& ss) {
                 osg::ref_ptr<osg::Stencil> st = new osg::Stencil;
                 st->setFunction(osg::Stencil::EQUAL, 1, ~0u);
                 ss.setAttributeAndModes(st.get());
             });
         }},
        {"stipple",
         [] { return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::LineStipple(1, 0x0f0f)); }); }},
        {"stipple",
         [] { return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::PolygonStipple); }); }},
        {"logic-op",
         [] {
             return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::LogicOp(osg::LogicOp::XOR)); });
         }},
        {"point-state",
         [] { return withState([](osg::StateSet& ss) { ss.setTextureAttributeAndModes(0, new osg::PointSprite); }); }},
        {"view-state",
         [] { return withState([](osg::StateSet& ss) { ss.setAttribute(new osg::Viewport(0, 0, 8, 8)); }); }},
        {"view-state",
         [] { return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Scissor(0, 0, 8, 8)); }); }},
        {"light-state",
         [] { return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Light(1)); }); }},
        {"arb-program",
         [] { return withState([](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::FragmentProgram); }); }},
        {"fog-coordinate",
         [] {
             return withState([](osg::StateSet& ss) {
                 osg::ref_ptr<osg::Fog> f = new osg::Fog;
                 f->setFogCoordinateSource(osg::Fog::FOG_COORDINATE);
                 ss.setAttributeAndModes(f.get());
             });
         }},
        {"auto-transform",
         [] {
             osg::ref_ptr<osg::AutoTransform> a = new osg::AutoTransform;
             a->setAutoRotateMode(osg::AutoTransform::ROTATE_TO_SCREEN);
             return osg::ref_ptr<osg::Group>(a.get());
         }},
        {"projection-node", [] { return osg::ref_ptr<osg::Group>(new osg::Projection); }},
        {"primitive-restart",
         [] {
             return withState([](osg::StateSet& ss) {
                 ss.setAttribute(new osg::PrimitiveRestartIndex(7));
                 ss.setMode(GL_PRIMITIVE_RESTART, SA::ON);  // the attribute sets the index only
             });
         }},
    };
    return cases;
}

/// root { "<kind>-<i>" (case i) { quad } } for every case; the secondary
/// colour case is a drawable of its own, and an LOD by pixel size (traced,
/// so not listed) one more node.
osg::ref_ptr<osg::Group> everyStateScene() {
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "plain"));
    const auto& cases = stateCases();
    for (size_t i = 0; i < cases.size(); ++i) {
        osg::ref_ptr<osg::Group> g = cases[i].make();
        g->setName(std::string(cases[i].kind) + "-" + std::to_string(i));
        g->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, float(i + 1)).get(), "quad"));
        root->addChild(g);
    }
    osg::ref_ptr<osg::Geometry> sc = test::makeQuad(-1, -1, 1, 1, -1);
    auto* colours = new osg::Vec3Array(4);
    sc->setSecondaryColorArray(colours, osg::Array::BIND_PER_VERTEX);
    sc->setName("shiny");
    root->addChild(test::geodeOf(sc.get(), "secondary-color"));
    osg::ref_ptr<osg::LOD> lod = new osg::LOD;
    lod->setName("lod-pixel-size");
    lod->setRangeMode(osg::LOD::PIXEL_SIZE_ON_SCREEN);
    lod->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -2).get(), "fine"), 0, 1e6);
    root->addChild(lod);
    return root;
}

TEST(NotTraced, EveryFixedFunctionKindIsListedWithItsPath) {
    std::vector<std::string> w;
    RenderScene s = extractScene(everyStateScene().get(), "t", ExtractOptions{}, w);
    const auto& cases = stateCases();
    for (size_t i = 0; i < cases.size(); ++i) {
        // A node's kind at the node; a state's at the drawable GL draws with it.
        const std::string group = "root/" + std::string(cases[i].kind) + "-" + std::to_string(i);
        const bool node =
            std::set<std::string>{"texgen-node", "auto-transform", "projection-node"}.count(cases[i].kind);
        const std::string path = node ? group : group + "/quad/[Geometry]";
        EXPECT_EQ(kindsAt(s, path), std::vector<std::string>{cases[i].kind}) << path;
        if (!node) {
            EXPECT_TRUE(kindsAt(s, group).empty()) << group;
        }
    }
    EXPECT_EQ(kindsAt(s, "root/secondary-color/shiny"), std::vector<std::string>{"secondary-color"});
    EXPECT_TRUE(kindsAt(s, "root/lod-pixel-size").empty());
    EXPECT_TRUE(kindsAt(s, "root/plain").empty());
    // Each kind once among the warnings, naming its first path.
    for (const auto& k : notTracedKinds()) {
        int n = 0;
        for (const auto& x : w) n += x.find("not traced (" + std::string(k.kind) + ")") != std::string::npos;
        const bool present =
            std::any_of(s.notTraced.begin(), s.notTraced.end(), [&](const NotTraced& t) { return t.kind == k.kind; });
        EXPECT_EQ(n, present ? 1 : 0) << k.kind;
    }
    // Named, still traced: every quad is drawn.
    EXPECT_GE(s.drawables.size(), cases.size());
}

// What changes nothing GL draws (or what the tracer reproduces) is not listed:
// default-valued attributes, PolygonOffset, Hint, LineWidth on triangles,
// LEQUAL depth, depth writes off under sorted blending, attributes whose
// mode is off (switched off, or left at GL's default).
TEST(NotTraced, HarmlessAndDefaultStateIsNotListed) {
    using SA = osg::StateAttribute;
    const std::vector<std::function<void(osg::StateSet&)>> harmless = {
        [](osg::StateSet& ss) { ss.setAttribute(new osg::PolygonMode); },
        [](osg::StateSet& ss) {
            ss.setAttribute(new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, osg::PolygonMode::FILL));
        },
        [](osg::StateSet& ss) {
            ss.setAttribute(new osg::PolygonMode(osg::PolygonMode::BACK, osg::PolygonMode::LINE));
            ss.setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
        },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::PolygonOffset(1, 1)); },
        [](osg::StateSet& ss) { ss.setAttribute(new osg::Hint(GL_LINE_SMOOTH_HINT, GL_NICEST)); },
        [](osg::StateSet& ss) { ss.setAttribute(new osg::LineWidth(4)); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Depth); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Depth(osg::Depth::LEQUAL)); },
        [](osg::StateSet& ss) {
            ss.setAttributeAndModes(new osg::Depth(osg::Depth::LESS, 0.0, 1.0, false));
            ss.setAttributeAndModes(new osg::BlendFunc);
            ss.setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
        },
        [](osg::StateSet& ss) { ss.setMode(GL_DEPTH_TEST, SA::ON); },
        [](osg::StateSet& ss) { ss.setAttribute(new osg::ColorMask(true, true, true, true)); },
        [](osg::StateSet& ss) {
            osg::ref_ptr<osg::Stencil> st = new osg::Stencil;
            st->setFunction(osg::Stencil::EQUAL, 1, ~0u);
            ss.setAttributeAndModes(st.get(), SA::OFF);
        },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Stencil); },
        [](osg::StateSet& ss) { ss.setMode(GL_CLIP_PLANE0, SA::ON); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::LogicOp(osg::LogicOp::COPY)); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::LineStipple(1, 0xffff)); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::ClipPlane(0, 1, 0, 0, 0), SA::OFF); },
        [](osg::StateSet& ss) { ss.setAttribute(new osg::Point(3)); },
        [](osg::StateSet& ss) { ss.setTextureAttribute(0, new osg::TexEnvFilter(0.f)); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::Fog); },
        [](osg::StateSet& ss) {
            osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(image1x1().get());
            ss.setTextureAttributeAndModes(0, t.get());
        },
        [](osg::StateSet& ss) { ss.setTextureAttributeAndModes(0, new osg::Texture1D, SA::OFF); },
        // Attributes alone, their modes at GL's default (off): GL does not apply them.
        [](osg::StateSet& ss) { ss.setAttribute(new osg::ClipPlane(0, 1, 0, 0, 0)); },
        [](osg::StateSet& ss) { ss.setAttribute(new osg::LogicOp(osg::LogicOp::XOR)); },
        [](osg::StateSet& ss) { ss.setTextureAttribute(0, new osg::Texture3D); },
        [](osg::StateSet& ss) { ss.setAttributeAndModes(new osg::PrimitiveRestartIndex(7)); },
    };
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    for (size_t i = 0; i < harmless.size(); ++i) {
        osg::ref_ptr<osg::Group> g = withState(harmless[i]);
        g->setName("harmless-" + std::to_string(i));
        g->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, float(i)).get(), "quad"));
        root->addChild(g);
    }
    osg::ref_ptr<osg::AutoTransform> still = new osg::AutoTransform;  // no rotation, no screen scale: a transform
    still->setName("still");
    still->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, -1).get(), "quad"));
    root->addChild(still);
    std::vector<std::string> w;
    RenderScene s = extractScene(root.get(), "t", ExtractOptions{}, w);
    for (const auto& n : s.notTraced) ADD_FAILURE() << n.kind << " at " << n.path;
    for (const auto& x : w) EXPECT_EQ(x.find("not traced"), std::string::npos) << x;
}

TEST(NotTraced, CliListsFixedFunctionKindsAndWarnsOncePerKind) {
    test::TempDir dir;
    const std::string file = dir.file("state.osgt");
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "plain"));
    const char* names[] = {"wire", "wire2", "clipped"};
    for (int i = 0; i < 3; ++i) {
        osg::ref_ptr<osg::Group> g = named(new osg::Group, names[i]);
        if (i < 2)
            g->getOrCreateStateSet()->setAttribute(
                new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, osg::PolygonMode::LINE));
        else
            g->getOrCreateStateSet()->setAttributeAndModes(new osg::ClipPlane(0, 1, 0, 0, 0));
        g->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, float(i + 1)).get(), "quad"));
        root->addChild(g);
    }
    ASSERT_TRUE(osgDB::writeNodeFile(*root, file));
    std::string out;
    ASSERT_EQ(test::runSpecula("render " + test::shellQuote(file) + " --width 16 --height 12 --out " +
                                   test::shellQuote(dir.file("o.png")),
                               &out),
              0)
        << out;
    for (const char* kind : {"polygon-mode", "clip-plane"}) {
        const std::string tag = "not traced (" + std::string(kind) + ")";
        size_t n = 0;
        for (size_t at = out.find(tag); at != std::string::npos; at = out.find(tag, at + 1)) ++n;
        EXPECT_EQ(n, 1u) << kind << ": " << out;
    }
    std::string json;
    ASSERT_EQ(test::runSpecula("info " + test::shellQuote(file) + " --json", &json), 0) << json;
    nlohmann::json j = nlohmann::json::parse(json.substr(json.find('{')));
    std::set<std::string> listed;
    for (const auto& e : j["not_traced"])
        listed.insert(e["kind"].get<std::string>() + " " + e["path"].get<std::string>());
    EXPECT_EQ(listed, (std::set<std::string>{"polygon-mode root/wire/quad/[Geometry]",
                                             "polygon-mode root/wire2/quad/[Geometry]",
                                             "clip-plane root/clipped/quad/[Geometry]"}))
        << j["not_traced"].dump();
}

// Named as osg::State applies the state to each drawable: inherited along the
// path, a parent's OVERRIDE over its children, a PROTECTED child over that,
// the Geode's state set under the Drawable's; and only at the drawable GL
// draws with it, never at the group that holds the state set.
TEST(NotTraced, StateIsNamedWhereInheritanceAppliesIt) {
    for (const auto& c : test::inheritanceCases()) {
        std::vector<std::string> w;
        osg::ref_ptr<osg::Node> root = c.make();
        RenderScene s = extractScene(root.get(), "t", ExtractOptions{}, w);
        std::vector<std::string> listed;
        for (const auto& n : s.notTraced) listed.push_back(n.kind + " " + n.path);
        std::vector<std::string> expected;
        if (c.named) expected.push_back(std::string(c.kind) + " " + test::kInheritanceQuadPath);
        EXPECT_EQ(listed, expected) << c.name;
        EXPECT_GE(s.triangleCount(), 2u) << c.name;  // named or not, traced
    }
}

// One state set over many drawables: each is named once, however many
// drawables share a path's name (a Geode of unnamed Geometries).
TEST(NotTraced, InheritedStateIsNamedOncePerDrawablePath) {
    osg::ref_ptr<osg::Group> root = named(new osg::Group, "root");
    root->getOrCreateStateSet()->setAttribute(
        new osg::PolygonMode(osg::PolygonMode::FRONT_AND_BACK, osg::PolygonMode::LINE));
    osg::ref_ptr<osg::Geode> a = test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "a");
    a->addDrawable(test::makeQuad(-1, -1, 1, 1, 1).get());
    root->addChild(a);
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 2).get(), "b"));
    std::vector<std::string> w;
    RenderScene s = extractScene(root.get(), "t", ExtractOptions{}, w);
    std::vector<std::string> listed;
    for (const auto& n : s.notTraced) listed.push_back(n.kind + " " + n.path);
    EXPECT_EQ(listed, (std::vector<std::string>{"polygon-mode root/a/[Geometry]", "polygon-mode root/b/[Geometry]"}));
}

// LOD levels are chosen by the eye's distance, as the GL view's cull
// visitor chooses them: a camera 20 units away draws the far level only.
TEST(NotTraced, LodLevelFollowsTheEyeDistance) {
    osg::ref_ptr<osg::LOD> lod = new osg::LOD;
    lod->setName("lod");
    lod->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "near"), 0, 10);
    lod->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "far"), 10, 1e6);
    auto levels = [&](double distance) {
        ExtractOptions o;
        o.camera.eye = Vec3d{0, 0, distance};
        o.camera.center = Vec3d{0, 0, 0};
        o.camera.up = Vec3{0, 1, 0};
        std::vector<std::string> w;
        RenderScene s = extractScene(lod.get(), "t", o, w);
        std::set<std::string> drawn;
        for (const auto& d : s.drawables) drawn.insert(d.pathString());
        EXPECT_TRUE(s.notTraced.empty());
        return drawn;
    };
    EXPECT_EQ(levels(20), std::set<std::string>{"lod/far/[Geometry]"});
    EXPECT_EQ(levels(3), std::set<std::string>{"lod/near/[Geometry]"});
}

}  // namespace
}  // namespace specula
