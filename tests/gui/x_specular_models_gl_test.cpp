// What the phong-specular warning (core/render/specular_models.h) says,
// against OSG's own GL rendering: a sphere with a broad, strong highlight
// (shininess 0.34, specular 0.8) lit from the side is drawn as the GL view
// draws it under --specular blinn and far from it under --specular phong,
// and a narrow highlight (shininess 96), which gets no warning, is close
// under both.
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/Group>
#include <osg/LightSource>

#include "core/render/specular_models.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

osg::ref_ptr<osg::Node> litSphere(float shininess) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball =
        ::specula::test::geodeOf(::specula::test::makeSphere({0, 0, 0}, 1.f, 96, 48).get(), "ball");
    ball->getOrCreateStateSet()->setAttribute(
        ::specula::test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.2f, 0.2f, 0.5f, 1}, {0.8f, 0.8f, 0.8f, 1}, shininess)
            .get());
    root->addChild(ball.get());
    // A light to the upper left of the camera, so L and V differ across the ball.
    root->addChild(::specula::test::makeLight(0, {-3, 2, 3, 1}, {0.8f, 0.8f, 0.8f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                              root->getOrCreateStateSet())
                       .get());
    return root;
}

struct Agreement {
    double meanDiff = 0;  // over the pixels both cover, in 8-bit steps
    int pixels = 0;
    size_t warnings = 0;  // phong-specular lines
};

Agreement against(osg::Node* root, SpecularModel model) {
    RenderSettings s = ::specula::test::viewDownZ(96, 96);
    s.specular = model;
    s.headlight = false;
    const test::TracedAgainstGl t = test::traceAgainstGl(root, s);
    Agreement a;
    a.meanDiff = t.meanDiff;
    a.pixels = t.pixels;
    a.warnings = specularModelWarnings(t.scene, model).size();
    return a;
}

TEST(GuiSpecularModelsGl, TheWarningSaysWhichModelDrawsWhatTheGlViewDraws) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    osg::ref_ptr<osg::Node> broad = litSphere(0.34f), narrow = litSphere(96.f);
    const Agreement broadPhong = against(broad.get(), SpecularModel::Phong);
    const Agreement broadBlinn = against(broad.get(), SpecularModel::Blinn);
    const Agreement narrowPhong = against(narrow.get(), SpecularModel::Phong);
    const Agreement narrowBlinn = against(narrow.get(), SpecularModel::Blinn);
    for (const auto& [name, a] :
         {std::pair{"shininess 0.34, phong", broadPhong}, std::pair{"shininess 0.34, blinn", broadBlinn},
          std::pair{"shininess 96, phong", narrowPhong}, std::pair{"shininess 96, blinn", narrowBlinn}})
        std::printf("[   info   ] %s: mean |traced - GL| %.2f/255 over %d pixels, %zu warning\n", name, a.meanDiff,
                    a.pixels, a.warnings);
    ASSERT_GT(broadPhong.pixels, 3000);
    EXPECT_EQ(broadPhong.warnings, 1u);
    EXPECT_EQ(broadBlinn.warnings, 0u);
    EXPECT_EQ(narrowPhong.warnings, 0u);
    // GL lights per vertex with its infinite viewer, the tracer per pixel with the true view
    // direction: measured 5.4/255 on the broad ball under blinn, 2.0 and 3.1 on the narrow one.
    // Under phong the broad ball measured 68.5/255, what the warning predicts (0.8 x 0.338 x 255 = 69).
    EXPECT_LT(broadBlinn.meanDiff, 8.0);
    EXPECT_GT(broadPhong.meanDiff, 40.0);
    EXPECT_LT(narrowPhong.meanDiff, 5.0);
    EXPECT_LT(narrowBlinn.meanDiff, 5.0);
}

}  // namespace
}  // namespace specula::gui
