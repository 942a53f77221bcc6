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

#include "core/accel/accelerator.h"
#include "core/render/specular_models.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "glview/gl_reference.h"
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
    RenderSettings s;
    s.width = 96;
    s.height = 96;
    s.camera.eye = Vec3d{0, 0, 4};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    s.threads = 1;
    s.specular = model;
    s.headlight = false;
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root, "t", extractOptionsFor(s), warnings);
    std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, scene);
    Tracer tracer(scene, *accel, s);
    const glview::GlReference ref = glview::renderGlReference(root, scene, s, 0.0);
    Agreement a;
    a.warnings = specularModelWarnings(scene, model).size();
    double sum = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const size_t i = size_t(y * s.width + x);
            RayCounts rc;
            if (!ref.coverage[i]) continue;
            const Vec3 traced = tracer.tracePixel(x, y, rc);
            const float c[3] = {traced.x, traced.y, traced.z};
            for (int k = 0; k < 3; ++k) sum += std::abs(::specula::test::byteOf(c[k]) - int(ref.rgb[3 * i + k]));
            ++a.pixels;
        }
    a.meanDiff = a.pixels ? sum / (3.0 * a.pixels) : 0;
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
