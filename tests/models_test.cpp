// The real models in SPECULA_MODELS_DIR (OpenSceneGraph-Data, made by others,
// not for this project, kept outside the repository; skipped without them)
// load, render and report without error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <osg/NodeVisitor>
#include <osg/TriangleFunctor>
#include <osgDB/Registry>

#include "core/base/image.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

const std::string kModels = SPECULA_MODELS_DIR;

/// Counts triangles the way OSG itself sees them (an independent count: OSG's
/// TriangleFunctor over every drawable reached by an active-children traversal).
class TriangleCounter : public osg::NodeVisitor {
public:
    TriangleCounter() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
    struct Count {
        size_t* n = nullptr;
        void operator()(const osg::Vec3&, const osg::Vec3&, const osg::Vec3&) { ++*n; }
    };
    void apply(osg::Drawable& d) override {
        osg::TriangleFunctor<Count> f;
        f.n = &triangles;
        d.accept(f);
    }
    size_t triangles = 0;
};

struct ModelCase {
    const char* file;
    size_t textures;
};

class Models : public ::testing::TestWithParam<ModelCase> {
protected:
    void SetUp() override {
        SPECULA_REQUIRE_OR_SKIP(std::filesystem::is_directory(kModels), "no models folder at " << kModels);
        // Images resolve through OSG_FILE_PATH, for this process and the CLI children.
        setenv("OSG_FILE_PATH", kModels.c_str(), 1);
        osgDB::Registry::instance()->initDataFilePathList();
    }
    std::string path() const { return kModels + "/" + GetParam().file; }
};

}  // namespace

TEST_P(Models, LoadAndRender) {
    RenderSettings s;
    s.width = 48;
    s.height = 40;
    s.threads = 2;
    PreparedScene ps = prepareSceneFile(path(), s);
    for (const auto& w : ps.warnings) std::cout << "  warning: " << w << "\n";
    const RenderScene& scene = ps.scene;
    TriangleCounter counter;
    loadSceneFile(path())->accept(counter);
    EXPECT_GT(scene.triangleCount(), 100u);
    EXPECT_EQ(scene.triangleCount(), counter.triangles) << "every triangle OSG sees is extracted";
    EXPECT_EQ(scene.textures.size(), GetParam().textures) << "the textures' images resolved";
    for (const Texture& t : scene.textures) {
        EXPECT_GT(t.width(), 0) << t.name;
        EXPECT_GT(t.height(), 0) << t.name;
    }
    EXPECT_TRUE(std::isfinite(scene.boundRadius));
    EXPECT_GT(scene.boundRadius, 0.f);
    for (const Vec3& n : scene.normals) ASSERT_TRUE(isFinite(n));

    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    EXPECT_EQ(r.rays.primary, uint64_t(s.width) * uint64_t(s.height));
    auto showing = [&](const Image& img) {
        size_t n = 0;
        for (const Vec3& p : img.pixels) {
            EXPECT_TRUE(isFinite(p));
            n += p != scene.background ? 1 : 0;
        }
        return n;
    };
    // OSG's home view looks along +Y, edge-on for the glider and the terrain,
    // so only some pixels show them there.
    EXPECT_GT(showing(r.image), 0u) << "the home view shows the model";
    // From above at an angle, the model fills a good share of the image.
    Vec3 c = scene.boundCenter;
    float rad = scene.boundRadius;
    s.camera.eye = c + Vec3(1.5f, -2.5f, 2.f) * rad;
    s.camera.center = c;
    PreparedScene oblique = prepareSceneFile(path(), s);
    RenderOutcome r2 = renderPrepared(oblique, s, pool);
    EXPECT_GT(showing(r2.image), r2.image.pixels.size() / 30) << "pixels showing the model from above";
}

TEST_P(Models, InfoReports) {
    std::string out;
    int rc = test::runSpecula("info " + test::shellQuote(path()) + " --json", &out);
    ASSERT_EQ(rc, 0) << out;
    // Warnings go to stderr (merged here) before the JSON document.
    size_t start = out.find("{\n");
    ASSERT_NE(start, std::string::npos) << out;
    nlohmann::json j = nlohmann::json::parse(out.substr(start), nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << out;
    EXPECT_GT(j["counts"]["triangles"].get<size_t>(), 100u);
    EXPECT_GT(j["counts"]["drawables"].get<size_t>(), 0u);
    EXPECT_EQ(j["counts"]["textures"].get<size_t>(), GetParam().textures);
    EXPECT_GT(j["bounding_sphere"]["radius"].get<double>(), 0.0);
    EXPECT_TRUE(j["features"].is_array());
}

INSTANTIATE_TEST_SUITE_P(Shared, Models,
                         ::testing::Values(ModelCase{"glider.osgt", 0}, ModelCase{"lz.osgt", 3},
                                           ModelCase{"torus.osgt", 0}),
                         [](const ::testing::TestParamInfo<ModelCase>& info) {
                             std::string n = info.param.file;
                             return n.substr(0, n.find('.'));
                         });

// A file from elsewhere that holds nothing the tracer can trace: a particle
// effect (its particles are drawn by osgParticle at cull time, no
// osg::Geometry). The tracer must refuse it with one line naming the file
// and why, exit 1, and write no image.
TEST(SharedModels, NothingToTraceIsNamed) {
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::is_directory(kModels), "no models folder at " << kModels);
    test::TempDir dir;
    const std::string model = kModels + "/osgcool.osgt";
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::exists(model), "no " << model);
    const std::string out = dir.file("osgcool.png");
    std::string text;
    int rc =
        test::runSpecula("render " + test::shellQuote(model) + " --width 32 --height 24 --out " + test::shellQuote(out),
                         &text, "OSG_FILE_PATH=" + test::shellQuote(kModels));
    EXPECT_EQ(rc, 1) << text;
    EXPECT_NE(text.find(model + ": the scene has no triangles to trace"), std::string::npos) << text;
    EXPECT_NE(text.find("particle system"), std::string::npos) << text;
    EXPECT_FALSE(std::filesystem::exists(out)) << out;
}

// A PLY scan that OSG's reader loads as points only: traced as GL's points.
TEST(SharedModels, PointCloudIsTracedAsPoints) {
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::is_directory(kModels), "no models folder at " << kModels);
    test::TempDir dir;
    const std::string model = kModels + "/igea.ply";
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::exists(model), "no " << model);
    std::string text;
    const std::string out = dir.file("igea.png");
    int rc = test::runSpecula("render " + test::shellQuote(model) + " --width 64 --height 48 --out " +
                                  test::shellQuote(out) + " --timings " + test::shellQuote(dir.file("t.json")),
                              &text);
    ASSERT_EQ(rc, 0) << text;
    ASSERT_TRUE(std::filesystem::exists(out)) << out;
    std::ifstream in(dir.file("t.json"));
    nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_GT(j["rays"]["primary"].get<double>(), 0) << j.dump();
    Image img = readImage(out);
    int lit = 0;
    const Vec3 bg = img.pixels.front();  // a corner: the background
    for (const Vec3& p : img.pixels)
        lit += std::fabs(p.x - bg.x) + std::fabs(p.y - bg.y) + std::fabs(p.z - bg.z) > 0.05f;
    EXPECT_GT(lit, 64 * 48 / 50) << "the scan's points should cover some of the frame";
}
