// The GL-difference warnings of the lighting (core/render/gl_lighting_difference.h):
// per-pixel-lighting names coarse lit geometry, whose lighting GL blends from
// the vertices; local-viewer names shiny faces whose highlights GL sees from
// an infinite viewer; each with the flag that draws them as the GL view does.
// Fine geometry, uniform lighting, a LightModel's local viewer and the
// bundled scenes are not named.
#include "core/render/gl_lighting_difference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <osg/Group>
#include <osg/LightModel>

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

RenderScene extract(osg::Node* root, double distance = 4) {
    RenderSettings s = test::viewDownZ(64, 48, distance);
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
        EXPECT_EQ(out.find("local-viewer"), std::string::npos) << name << ": " << out;
    }
}

namespace {

/// The shiny panel (test::shinyPanel) of exponent 16.
osg::ref_ptr<osg::Group> shinyQuad(bool localViewerModel) {
    return test::shinyPanel(16, localViewerModel);
}

}  // namespace

TEST(LocalViewerWarning, FigureIsTheDocumentedMeanWorkedOutByHand) {
    // GL's viewer (0, 0, 1) and the light's direction make H = N everywhere:
    // lit = 0.2 * 0.5 + 0.6 = 0.7 at every point. From the eye (0, 0, 5) at a
    // point p, V = normalize(eye - p), H = normalize(L + V), lit = 0.1 + 0.6 H.z^16.
    // The figure: over the two triangles (equal areas), the mean of
    // |difference| at the three vertices and the centroid.
    osg::ref_ptr<osg::Group> root = shinyQuad(false);
    const RenderScene s = extract(root.get(), 5);
    const DrawableRecord& d = s.drawables.at(0);
    ASSERT_EQ(d.triangleCount, 2u);
    double expected = 0.0;
    for (uint32_t t = 0; t < 2; ++t) {
        const auto& tri = s.triangles[d.firstTriangle + t];
        double c[3] = {0, 0, 0};
        double sum = 0.0;
        auto diffAt = [](const double p[3]) {
            double v[3] = {-p[0], -p[1], 5.0 - p[2]};
            const double vl = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            double h[3] = {v[0] / vl, v[1] / vl, 1.0 + v[2] / vl};
            const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
            return 0.6 * (1.0 - std::pow(h[2] / hl, 16.0));
        };
        for (int j = 0; j < 3; ++j) {
            const Vec3 p = s.positions[tri[j]];
            const double pd[3] = {p.x, p.y, p.z};
            sum += diffAt(pd);
            for (int k = 0; k < 3; ++k) c[k] += pd[k] / 3.0;
        }
        sum += diffAt(c);
        expected += 0.5 * (sum / 4.0);
    }
    const GlLightingDifference got = glLightingDifference(s, d);
    std::printf("[   info   ] 4 x 4 panel seen from 5: %.2f/255 (by hand %.2f/255)\n", got.viewer * 255,
                expected * 255);
    EXPECT_NEAR(got.viewer, expected, 1e-5 + 1e-4 * expected);
    EXPECT_GT(got.viewer, kLocalViewerWarnAbove);
    EXPECT_LT(got.perVertex, 1e-6);  // lit alike at every point seen by GL's viewer
    EXPECT_EQ(localViewerDifference(s, d), got.viewer);

    const std::vector<std::string> w = viewerWarnings(s, ViewerModel::Local);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("differs from GL (local-viewer)"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("panel"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("--viewer gl"), std::string::npos) << w[0];
    EXPECT_TRUE(viewerWarnings(s, ViewerModel::Gl).empty());
    // Both at once, from one pass: only the viewer's applies here.
    EXPECT_EQ(glLightingWarnings(s, LightingAt::Pixel, ViewerModel::Local), w);
    EXPECT_TRUE(glLightingWarnings(s, LightingAt::Vertex, ViewerModel::Gl).empty());
}

TEST(LocalViewerWarning, FarAwayLocalModelOrDullFacesAreNotNamed) {
    // From ten times as far the highlight spans the panel for both viewers.
    osg::ref_ptr<osg::Group> near = shinyQuad(false);
    const RenderScene farScene = extract(near.get(), 50);
    const double far = localViewerDifference(farScene, farScene.drawables.at(0));
    EXPECT_LT(far, 0.25 * kLocalViewerWarnAbove) << far * 255;
    EXPECT_TRUE(viewerWarnings(farScene, ViewerModel::Local).empty());
    // GL_LIGHT_MODEL_LOCAL_VIEWER: GL sees from the eye too, nothing differs.
    osg::ref_ptr<osg::Group> local = shinyQuad(true);
    const RenderScene l = extract(local.get(), 5);
    ASSERT_TRUE(l.materials.at(l.drawables.at(0).material).localViewer);
    EXPECT_EQ(localViewerDifference(l, l.drawables.at(0)), 0.0);
    EXPECT_TRUE(viewerWarnings(l, ViewerModel::Local).empty());
    // No specular term: the viewer does not enter the equation.
    osg::ref_ptr<osg::Group> dull = shinyQuad(false);
    dull->getChild(0)->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0, 0, 0, 1}, {0.2f, 0.2f, 0.2f, 1}, {0, 0, 0, 1}, 16).get());
    const RenderScene ds = extract(dull.get(), 5);
    EXPECT_EQ(localViewerDifference(ds, ds.drawables.at(0)), 0.0);
}

TEST(GlLightingWarnings, ManyDrawablesAreSampledAtOneStrideWithinTheSceneBound) {
    // 160 lit balls of 2,208 triangles each (353,280, over kSceneSamples):
    // each is sampled at the scene's stride, not at its own up to 4096, so the
    // whole pass takes about kSceneSamples triangles; the figures barely move.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int i = 0; i < 160; ++i) {
        osg::ref_ptr<osg::Geode> g = test::geodeOf(
            test::makeSphere({float(i % 16) * 3.f - 22.f, float(i / 16) * 3.f - 13.f, 0}, 1.2f, 48, 24).get(),
            "ball" + std::to_string(i));
        g->getOrCreateStateSet()->setAttribute(
            test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.4f, 0.8f, 1}, {0.7f, 0.7f, 0.7f, 1}, 40).get());
        root->addChild(g.get());
    }
    root->addChild(test::makeLight(0, {-2.f, 1.5f, 3.f, 1}, {0.9f, 0.9f, 0.9f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet())
                       .get());
    const RenderScene s = extract(root.get(), 40);
    ASSERT_EQ(s.drawables.size(), 160u);
    uint64_t triangles = 0;
    for (const DrawableRecord& d : s.drawables) triangles += d.triangleCount;
    const uint32_t stride = sceneSampleStride(s);
    EXPECT_EQ(stride, uint32_t((triangles + kSceneSamples - 1) / kSceneSamples));
    uint64_t samples = 0;
    double worstMove = 0.0;
    for (const DrawableRecord& d : s.drawables) {
        const GlLightingDifference strided = glLightingDifference(s, d, true, stride);
        const GlLightingDifference whole = glLightingDifference(s, d, true, 1);
        EXPECT_EQ(whole.samples, d.triangleCount);  // under 4096: every triangle
        samples += strided.samples;
        worstMove = std::max(
            {worstMove, std::fabs(strided.perVertex - whole.perVertex), std::fabs(strided.viewer - whole.viewer)});
    }
    std::printf("[   info   ] %llu triangles, stride %u: %llu sampled; figures moved by %.2f/255 at most\n",
                (unsigned long long)triangles, stride, (unsigned long long)samples, worstMove * 255);
    EXPECT_LE(samples, kSceneSamples + s.drawables.size());
    EXPECT_GE(samples, kSceneSamples / 2);
    EXPECT_LT(worstMove, 1.0 / 255);
    // A small scene keeps every triangle.
    osg::ref_ptr<osg::Node> one = ball(8, 4);
    EXPECT_EQ(sceneSampleStride(extract(one.get())), 1u);
}
