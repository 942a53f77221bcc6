// The per-pixel-lighting warning (core/render/gouraud_difference.h): coarse
// lit geometry, whose lighting GL blends from the vertices, is named with the
// flag that draws it as the GL view does; fine geometry, uniform lighting and
// the bundled scenes are not.
#include "core/render/gouraud_difference.h"

#include <gtest/gtest.h>

#include <osg/Group>

#include "core/scene/extract.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

osg::ref_ptr<osg::Node> ball(int slices, int stacks) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeSphere({0, 0, 0}, 1.2f, slices, stacks).get(), "ball");
    g->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.4f, 0.8f, 1}, {0.7f, 0.7f, 0.7f, 1}, 12).get());
    root->addChild(g.get());
    root->addChild(test::makeLight(0, {-2.f, 1.5f, 3.f, 1}, {0.9f, 0.9f, 0.9f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet())
                       .get());
    return root;
}

RenderScene extract(osg::Node* root) {
    RenderSettings s = test::viewDownZ(64, 48);
    s.headlight = false;
    std::vector<std::string> warnings;
    return extractScene(root, "ball", extractOptionsFor(s), warnings);
}

}  // namespace

TEST(PerPixelLightingWarning, NamesCoarseLitGeometryAndTheFlag) {
    osg::ref_ptr<osg::Node> coarse = ball(8, 4), fine = ball(96, 48);
    const RenderScene c = extract(coarse.get()), f = extract(fine.get());
    const double dc = perVertexLightingDifference(c, c.drawables.at(0));
    const double df = perVertexLightingDifference(f, f.drawables.at(0));
    std::printf("[   info   ] ball of 8 x 4 cells %.1f/255, of 96 x 48 cells %.2f/255\n", dc * 255, df * 255);
    EXPECT_GT(dc, kPerVertexWarnAbove);
    EXPECT_LT(df, 0.25 * kPerVertexWarnAbove);
    const std::vector<std::string> w = lightingAtWarnings(c, LightingAt::Pixel);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("per-pixel-lighting"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("ball"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("--lighting vertex"), std::string::npos) << w[0];
    EXPECT_TRUE(lightingAtWarnings(c, LightingAt::Vertex).empty());
    EXPECT_TRUE(lightingAtWarnings(f, LightingAt::Pixel).empty());
}

TEST(PerPixelLightingWarning, UniformLightingDiffersNowhere) {
    // A flat quad under a directional light, seen by GL's infinite viewer: the same colour everywhere.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> q = test::geodeOf(test::makeQuad(-2, -2, 2, 2, 0).get(), "floor");
    q->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.8f, 0.8f, 0.8f, 1}, {0.5f, 0.5f, 0.5f, 1}, 20).get());
    root->addChild(q.get());
    root->addChild(
        test::makeLight(0, {0.3f, 0.2f, 1.f, 0}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet())
            .get());
    const RenderScene s = extract(root.get());
    EXPECT_LT(perVertexLightingDifference(s, s.drawables.at(0)), 1e-6);
}

TEST(PerPixelLightingWarning, NoBundledSceneIsNamed) {
    const char* scenes[] = {"cornell-box",      "fragment-state", "glass",       "mirror-lights",
                            "spot-attenuation", "texture-units",  "two-mirrors", "wrap-texenv"};
    for (const char* name : scenes) {
        std::string out;
        const std::string path = test::shellQuote(test::sourcePath(std::string("scenes/") + name + ".osgt"));
        ASSERT_EQ(test::runSpecula("info " + path, &out), 0) << out;
        EXPECT_EQ(out.find("per-pixel-lighting"), std::string::npos) << name << ": " << out;
    }
}
