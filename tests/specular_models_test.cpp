// Phong against GL's Blinn (core/render/specular_models.h): the mean
// difference of the two specular factors against an independent Monte Carlo
// estimate, and the warning a scene gets under --specular phong where its
// highlights cannot look as the GL view's do.
#include "core/render/specular_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <osg/Group>
#include <osg/Material>
#include <random>

#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

namespace specula {
namespace {

// The same mean, written out apart from the engine's quadrature: uniform
// directions on the hemisphere by rejection from normal deviates.
double monteCarloDifference(double n, int samples) {
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> g;
    auto hemisphere = [&](double v[3]) {
        double len = 0;
        do {
            for (int k = 0; k < 3; ++k) v[k] = g(rng);
            len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        } while (len < 1e-9);
        for (int k = 0; k < 3; ++k) v[k] /= len;
        v[2] = std::fabs(v[2]);
    };
    auto power = [&](double b) { return b > 0 ? std::pow(b, n) : 0.0; };
    double sum = 0;
    for (int s = 0; s < samples; ++s) {
        double l[3], v[3];
        hemisphere(l);
        hemisphere(v);
        const double r[3] = {-l[0], -l[1], l[2]};  // 2 (N.L) N - L with N = z
        const double h[3] = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
        const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        sum += std::fabs(power(r[0] * v[0] + r[1] * v[1] + r[2] * v[2]) - power(h[2] / hl));
    }
    return sum / samples;
}

TEST(SpecularModels, MeanDifferenceMatchesAnIndependentEstimate) {
    EXPECT_EQ(phongBlinnMeanDifference(0.f), 0.0);  // x^0 = 1 in both forms
    for (float n : {0.34f, 1.f, 4.f, 8.f, 32.f, 128.f}) {
        const double q = phongBlinnMeanDifference(n), mc = monteCarloDifference(n, 400000);
        std::printf("[   info   ] shininess %g: quadrature %.4f, Monte Carlo %.4f\n", double(n), q, mc);
        EXPECT_NEAR(q, mc, 0.004 + 0.02 * mc) << n;
    }
}

TEST(SpecularModels, MeanDifferenceShrinksAsHighlightsNarrow) {
    double previous = phongBlinnMeanDifference(1.f);
    EXPECT_GT(previous, 0.25);
    for (float n : {2.f, 4.f, 8.f, 16.f, 32.f, 64.f, 128.f}) {
        const double d = phongBlinnMeanDifference(n);
        EXPECT_LT(d, previous) << n;
        previous = d;
    }
    EXPECT_LT(previous, 0.02);
}

// A quad with the given specular material, lit by the headlight (specular 1).
osg::ref_ptr<osg::Node> specularQuad(float specular, float shininess) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("room");
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "satin");
    geode->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.3f, 0.6f, 1}, {specular, specular, specular, 1}, shininess)
            .get());
    root->addChild(geode.get());
    return root;
}

std::vector<std::string> warningsFor(osg::Node* root, SpecularModel model) {
    RenderSettings s;
    s.specular = model;
    std::vector<std::string> extractWarnings;
    const RenderScene scene = extractScene(root, "t", extractOptionsFor(s), extractWarnings);
    return specularModelWarnings(scene, model);
}

TEST(SpecularModels, BroadStrongHighlightsAreNamedUnderPhongOnly) {
    osg::ref_ptr<osg::Node> satin = specularQuad(0.8f, 0.34f);
    const auto w = warningsFor(satin.get(), SpecularModel::Phong);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("differs from GL (phong-specular): 1 drawable's"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("room/satin"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("shininess 0.34, specular 0.80"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("--specular blinn"), std::string::npos) << w[0];
    // 0.8 x 0.338 of 255: the figure is the expected difference, in 8-bit steps.
    EXPECT_NE(w[0].find("by up to 69/255"), std::string::npos) << w[0];
    EXPECT_TRUE(warningsFor(satin.get(), SpecularModel::Blinn).empty());

    // Narrow or weak highlights, no specular, or no lighting: nothing to name.
    for (auto [spec, shin] : {std::pair{0.8f, 96.f}, std::pair{0.1f, 8.f}, std::pair{0.f, 0.34f}, std::pair{0.9f, 0.f}})
        EXPECT_TRUE(warningsFor(specularQuad(spec, shin).get(), SpecularModel::Phong).empty()) << spec << " " << shin;
    osg::ref_ptr<osg::Node> unlit = specularQuad(0.8f, 0.34f);
    test::setUnlit(unlit.get());
    EXPECT_TRUE(warningsFor(unlit.get(), SpecularModel::Phong).empty());
}

TEST(SpecularModels, PrepareGivesTheWarningWithTheModel) {
    osg::ref_ptr<osg::Node> satin = specularQuad(0.8f, 0.34f);
    RenderSettings s;
    s.width = 32;
    s.height = 24;
    auto count = [&](const PreparedScene& ps) {
        int n = 0;
        for (const auto& w : ps.warnings) n += w.find("(phong-specular)") != std::string::npos;
        return n;
    };
    EXPECT_EQ(count(prepareSceneGraph(satin.get(), "t", s)), 1);
    s.specular = SpecularModel::Blinn;
    EXPECT_EQ(count(prepareSceneGraph(satin.get(), "t", s)), 0);
}

TEST(SpecularModels, TheBundledScenesAreNotNamed) {
    // Their highlights are narrow or weak: the GL comparison's direct figures stay within 3/255 under phong.
    int scenes = 0;
    for (const auto& e : std::filesystem::directory_iterator(test::sourcePath("scenes"))) {
        if (e.path().extension() != ".osgt") continue;
        osg::ref_ptr<osg::Node> root = loadSceneFile(e.path().string(), defaultLoadOptions());
        ASSERT_TRUE(root) << e.path();
        EXPECT_TRUE(warningsFor(root.get(), SpecularModel::Phong).empty()) << e.path();
        ++scenes;
    }
    EXPECT_GE(scenes, 8);
}

TEST(SpecularModels, TheFountainModelIsNamed) {
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(), "the shared models folder (SPECULA_MODELS_DIR) is not there");
    const std::string path = std::string(SPECULA_MODELS_DIR) + "/fountain.osgt";
    osg::ref_ptr<osg::Node> root = loadSceneFile(path, defaultLoadOptions());
    ASSERT_TRUE(root) << path;
    const auto w = warningsFor(root.get(), SpecularModel::Phong);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("shininess 0.34"), std::string::npos) << w[0];
}

}  // namespace
}  // namespace specula
