// `specula compare-gl`: the tracer agrees with OSG's own GL pipeline
// (docs/testing.md, "The GL comparison"). Every scene of kGlScenes — every
// bundled scene, and the feature scenes — drawn by GL and traced from the
// same camera: coverage mismatch under 0.1%, and on the pixels no shadow,
// mirror or glass ray reached, along the whole blend stack, a mean absolute
// difference under 3/255 with under 1% of them beyond 48/255 (two scenes,
// named with their reasons, get more). The binary starts its own Xvfb where
// there is no display, so these run in the headless suite too.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <osg/CullFace>
#include <osg/Geode>
#include <osg/LightModel>
#include <osg/LineWidth>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/Point>
#include <osgDB/WriteFile>
#include <set>
#include <utility>

#include "core/base/image.h"
#include "tests/animated_scene.h"
#include "tests/test_util.h"

using namespace specula;

// The sanitizer suite (scripts/ci_hardening.sh) sets SPECULA_NO_GL: Mesa's
// driver keeps allocations that LeakSanitizer reports from an unloaded
// module, so the GL runs are checked in the Release suite only.
#define SPECULA_SKIP_UNDER_NO_GL()                                                                       \
    do {                                                                                                 \
        if (std::getenv("SPECULA_NO_GL")) GTEST_SKIP() << "SPECULA_NO_GL: no GL under the leak checker"; \
    } while (0)
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The tolerances, tightened from 0.5%, 6/255 and 4% to about the largest
// measured figure plus margin (docs/testing.md states them per scene). The
// coverage is GL's depth test on both sides (alpha-tested cut-outs cover
// nothing), so the largest mismatch is a few edge pixels (0.008%).
constexpr double kMaxCoverageMismatch = 0.001;
constexpr double kMaxDirectMeanAbsDiff = 3.0;  // 8-bit steps
constexpr double kMaxDirectShareOver48 = 0.01;

struct GlScene {
    GlScene(std::string p, double mean = kMaxDirectMeanAbsDiff, double share = kMaxDirectShareOver48,
            std::string reason = "", std::string extraFlags = "")
        : path(std::move(p)),
          maxDirectMean(mean),
          maxDirectShare(share),
          why(std::move(reason)),
          flags(std::move(extraFlags)) {}
    std::string path;  // relative to the repository
    double maxDirectMean, maxDirectShare;
    std::string why;    // why a scene is allowed more than the tolerances
    std::string flags;  // extra render flags (a camera where the home view is too far)
};

/// The scenes compared with GL. Adding a scene is one line here
/// (GlCompareList checks that every bundled scene is listed).
const std::vector<GlScene> kGlScenes = {
    {"scenes/cornell-box.osgt"},
    {"scenes/fragment-state.osgt"},
    {"scenes/glass.osgt"},
    {"scenes/mirror-lights.osgt"},
    {"scenes/spot-attenuation.osgt", 5.0, 0.02,
     "GL lights per vertex: the spot pools (radius 0.6 m) span about five cells of the 0.125 m floor grid "
     "(measured 4.0/255, 0.96% beyond 48/255)"},
    {"scenes/texture-units.osgt", 4.0, kMaxDirectShareOver48,
     "GL interpolates sphere- and cube-map coordinates per vertex, the tracer computes them per pixel (measured "
     "3.2/255)",
     " --eye 0.3,-4.2,2.0 --center 0.3,0.6,0.8"},
    {"scenes/two-mirrors.osgt"},
    {"scenes/wrap-texenv.osgt"},
};

struct Figures {
    json j;
    std::string out;
};

/// compare-gl on `path` at 320x240 with --json (and `extra` flags).
Figures compareGl(const std::string& path, const std::string& extra = "") {
    Figures f;
    const int rc = test::runSpecula(
        "compare-gl " + test::shellQuote(path) + " --width 320 --height 240 --threads 2 --json" + extra, &f.out);
    EXPECT_EQ(rc, 0) << f.out;
    const size_t brace = f.out.find("\n{") != std::string::npos ? f.out.find("\n{") + 1 : f.out.find('{');
    if (rc != 0 || brace == std::string::npos) return f;
    try {
        f.j = json::parse(f.out.substr(brace));
    } catch (const std::exception& e) {
        ADD_FAILURE() << "compare-gl --json printed no JSON: " << e.what() << "\n" << f.out;
    }
    return f;
}

void expectWithinTolerance(const std::string& name, const json& j, double maxMean = kMaxDirectMeanAbsDiff,
                           double maxShare = kMaxDirectShareOver48) {
    ASSERT_TRUE(j.is_object()) << name;
    std::printf(
        "[   info   ] %s: coverage mismatch %.3f%%, both cover %s px (mean %.2f/255, %.2f%% > 48), "
        "direct %s px (mean %.2f/255, %.2f%% > 48)\n",
        name.c_str(), 100 * j["coverage_mismatch"].get<double>(), j["both_covered_pixels"].dump().c_str(),
        j["mean_abs_diff"].get<double>(), 100 * j["share_over_48"].get<double>(), j["direct_pixels"].dump().c_str(),
        j["direct_mean_abs_diff"].get<double>(), 100 * j["direct_share_over_48"].get<double>());
    EXPECT_LT(j["coverage_mismatch"].get<double>(), kMaxCoverageMismatch) << name;
    EXPECT_GT(j["direct_pixels"].get<double>(), 1000) << name << ": too few direct pixels to judge";
    EXPECT_LT(j["direct_mean_abs_diff"].get<double>(), maxMean) << name;
    EXPECT_LT(j["direct_share_over_48"].get<double>(), maxShare) << name;
}

class GlCompareScenes : public ::testing::TestWithParam<GlScene> {};

std::string caseName(const std::string& rel) {
    std::string s = fs::path(rel).stem().string();
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
}

}  // namespace

TEST(GlCompareList, EveryBundledSceneIsCompared) {
    std::set<std::string> listed;
    for (const GlScene& g : kGlScenes) listed.insert(g.path);
    for (const auto& e : fs::directory_iterator(test::sourcePath("scenes"))) {
        if (e.path().extension() != ".osgt") continue;
        EXPECT_TRUE(listed.count("scenes/" + e.path().filename().string()))
            << e.path() << " is not in kGlScenes (tests/gl_compare_test.cpp)";
    }
}

TEST_P(GlCompareScenes, AgreesWithGl) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    const GlScene& g = GetParam();
    if (!g.why.empty()) std::printf("[   info   ] %s: wider tolerances, %s\n", g.path.c_str(), g.why.c_str());
    Figures f = compareGl(test::sourcePath(g.path), g.flags);
    expectWithinTolerance(g.path, f.j, g.maxDirectMean, g.maxDirectShare);
}

INSTANTIATE_TEST_SUITE_P(Scenes, GlCompareScenes, ::testing::ValuesIn(kGlScenes),
                         [](const ::testing::TestParamInfo<GlScene>& i) { return caseName(i.param.path); });

namespace {

/// 8-bit bytes of an image file.
std::vector<uint8_t> bytesOf(const std::string& path) {
    return toRGB8(readImage(path));
}

}  // namespace

// The JSON fields, the three images, and figures that follow from the images
// alone: the heat map's cyan pixels are the coverage mismatch, and the GL
// and traced files give the mean absolute difference over the pixels the
// heat map shows as covered by both.
TEST(GlCompareJson, FieldsImagesAndFiguresAgree) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    const std::string prefix = dir.file("cornell");
    Figures f = compareGl(test::sourcePath("scenes/cornell-box.osgt"), " --out " + test::shellQuote(prefix));
    const json& j = f.j;
    ASSERT_TRUE(j.is_object()) << f.out;
    for (const char* k :
         {"width", "height", "coverage_mismatch", "both_covered_pixels", "mean_abs_diff", "share_over_48",
          "direct_pixels", "direct_mean_abs_diff", "direct_share_over_48", "depth", "spp", "simulation_time"})
        EXPECT_TRUE(j.contains(k) && j[k].is_number()) << k << " in " << j.dump(1);
    EXPECT_EQ(j["scene"], test::sourcePath("scenes/cornell-box.osgt"));
    EXPECT_EQ(j["mip"], "trilinear") << "compare-gl filters textures as GL does unless told otherwise";
    EXPECT_EQ(j["width"], 320);
    EXPECT_EQ(j["height"], 240);
    EXPECT_EQ(j["images"]["gl"], prefix + "-gl.png");
    EXPECT_EQ(j["images"]["traced"], prefix + "-traced.png");
    EXPECT_EQ(j["images"]["diff"], prefix + "-diff.png");

    const std::vector<uint8_t> gl = bytesOf(prefix + "-gl.png"), tr = bytesOf(prefix + "-traced.png"),
                               diff = bytesOf(prefix + "-diff.png");
    ASSERT_EQ(gl.size(), size_t(320 * 240 * 3));
    ASSERT_EQ(tr.size(), gl.size());
    ASSERT_EQ(diff.size(), gl.size());
    size_t cyan = 0, both = 0;
    double sum = 0;
    for (size_t i = 0; i < gl.size() / 3; ++i) {
        const uint8_t* d = &diff[3 * i];
        if (d[0] == 0 && d[1] == 255 && d[2] == 255) {
            ++cyan;
        } else if (!(d[0] == 64 && d[1] == 64 && d[2] == 64)) {
            ++both;
            for (int c = 0; c < 3; ++c) sum += std::abs(int(gl[3 * i + c]) - int(tr[3 * i + c])) / 3.0;
        }
    }
    EXPECT_NEAR(double(cyan) / (320 * 240), j["coverage_mismatch"].get<double>(), 1e-9);
    EXPECT_EQ(double(both), j["both_covered_pixels"].get<double>());
    ASSERT_GT(both, 0u);
    EXPECT_NEAR(sum / double(both), j["mean_abs_diff"].get<double>(), 1e-6);
    EXPECT_LE(j["direct_pixels"].get<double>(), double(both));
    // The plain text form carries the same figures.
    std::string text;
    ASSERT_EQ(test::runSpecula("compare-gl " + test::shellQuote(test::sourcePath("scenes/cornell-box.osgt")) +
                                   " --width 320 --height 240",
                               &text),
              0)
        << text;
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.3f%% of all pixels", 100 * j["coverage_mismatch"].get<double>());
    EXPECT_NE(text.find(expected), std::string::npos) << text;
}

// Bad input: a missing scene and an output folder that does not exist are
// refused with exit 1 and a message naming them, before any image is written.
TEST(GlCompareJson, BadInputIsRefused) {
    test::TempDir dir;
    std::string out;
    EXPECT_EQ(test::runSpecula("compare-gl " + test::shellQuote(dir.file("missing.osgt")), &out), 1) << out;
    EXPECT_NE(out.find("missing.osgt"), std::string::npos) << out;
    const std::string prefix = dir.file("no-such-folder/p");
    EXPECT_EQ(test::runSpecula("compare-gl " + test::shellQuote(test::sourcePath("scenes/cornell-box.osgt")) +
                                   " --out " + test::shellQuote(prefix),
                               &out),
              1)
        << out;
    EXPECT_NE(out.find("no-such-folder"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir.file("no-such-folder")));
    EXPECT_EQ(test::runSpecula("compare-gl", &out), 1) << out;
    EXPECT_NE(out.find("expected exactly one SCENE file"), std::string::npos) << out;
}

// Geometry with neither a Material nor colours starts from the viewer's real
// default state. Measured in the GL view: the global Material's colour
// tracking (AMBIENT_AND_DIFFUSE) shows only through a colour array; without
// one GL lights the mesh with its initial material, ambient 0.2 and diffuse
// 0.8. Facing the headlight (diffuse 0.8, N.L = 1) under the global ambient
// 0.1: 0.1 * 0.2 + 0.8 * 0.8 = 0.66, byte 168 (white tracked as ambient and
// diffuse, the tracer's old assumption, gives 0.9, byte 230).
TEST(GlCompareDefaultState, GeneratedMeshWithoutMaterial) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    const std::string scene = dir.file("plain-sphere.osgt"), prefix = dir.file("plain");
    osg::ref_ptr<osg::Geometry> sphere = test::makeSphere(osg::Vec3(0, 0, 0), 1.f, 48, 24);
    ASSERT_EQ(sphere->getColorArray(), nullptr);
    ASSERT_EQ(sphere->getStateSet(), nullptr);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(sphere.get(), "plain");
    ASSERT_TRUE(osgDB::writeNodeFile(*geode, scene));
    Figures f = compareGl(scene, " --out " + test::shellQuote(prefix));
    expectWithinTolerance("generated sphere without Material", f.j);
    // The pixel at the sphere's centre faces the headlight.
    const std::vector<uint8_t> tr = bytesOf(prefix + "-traced.png"), gl = bytesOf(prefix + "-gl.png");
    ASSERT_EQ(tr.size(), size_t(320 * 240 * 3));
    const size_t centre = (size_t(120) * 320 + 160) * 3;
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(int(tr[centre + c]), 168, 1) << "traced channel " << c;
        EXPECT_NEAR(int(gl[centre + c]), 168, 2) << "GL channel " << c;
    }
}

// An everyday OBJ without a material file (no normals either), as people
// download them, against GL within the same tolerances.
TEST(GlCompareDefaultState, ObjWithoutMaterialFile) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    const std::string models = SPECULA_MODELS_DIR;
    SPECULA_REQUIRE_OR_SKIP(!models.empty() && fs::exists(models + "/ogre.obj"),
                            "no ogre.obj in SPECULA_MODELS_DIR ('" << models << "')");
    Figures f = compareGl(models + "/ogre.obj");
    expectWithinTolerance("ogre.obj", f.j);
}

// A terrain with textured tree billboards (alpha-tested and blended) from
// the shared models, seen from above its lake: the cut-outs of every tree
// quad must neither cover nor shade.
TEST(GlCompareDefaultState, TerrainWithTreeBillboards) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    const std::string models = SPECULA_MODELS_DIR;
    SPECULA_REQUIRE_OR_SKIP(!models.empty() && fs::exists(models + "/lz.osgt"),
                            "no lz.osgt in SPECULA_MODELS_DIR ('" << models << "')");
    Figures f = compareGl(models + "/lz.osgt", " --eye 22,-600,450 --center 22,40,40");
    // Tighter than the defaults (measured 0.14/255, 0.00 %): the trees are
    // small here, and billboards left unturned measure 0.51/255, 0.29 %.
    expectWithinTolerance("lz.osgt", f.j, 0.4, 0.001);
}

namespace {

/// One primitive set over `pts` with one colour, GL_LIGHTING off, and the
/// given point size or line width (set without modes: osg::Point's mode
/// usage would turn GL_POINT_SMOOTH on).
osg::ref_ptr<osg::Geode> unlitPrimitive(GLenum mode, const std::vector<osg::Vec3>& pts, osg::Vec4 color, float size) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (const auto& p : pts) v->push_back(p);
    g->setVertexArray(v);
    auto* c = new osg::Vec4Array;
    c->push_back(color);
    g->setColorArray(c, osg::Array::BIND_OVERALL);
    g->addPrimitiveSet(new osg::DrawArrays(mode, 0, GLsizei(pts.size())));
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    if (mode == GL_POINTS)
        ss->setAttribute(new osg::Point(size));
    else
        ss->setAttribute(new osg::LineWidth(size));
    return geode;
}

}  // namespace

// Points and lines (traced as ray-facing discs and ribbons of GL's pixel
// width at their distance) against GL's rasterisation, in front of a lit
// backdrop so every pixel is covered in both: lines of width 1, 3 and 6, a
// strip and a loop, aliased square points of size 4 and 9.
TEST(GlComparePrimitives, PointsAndLinesAgainstGl) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    const std::string scene = dir.file("points-lines.osgt");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(
        test::makeQuad4({-2, 0, -1.5f}, {2, 0, -1.5f}, {2, 0, 1.5f}, {-2, 0, 1.5f}, {0, -1, 0}).get(), "backdrop"));
    const float y = -0.2f;
    root->addChild(unlitPrimitive(GL_LINES, {{-1.8f, y, 1.2f}, {1.8f, y, 1.0f}}, {1, 0.2f, 0.2f, 1}, 1));
    root->addChild(unlitPrimitive(GL_LINES, {{-1.8f, y, 0.8f}, {1.8f, y, 0.5f}}, {0.2f, 1, 0.2f, 1}, 3));
    root->addChild(unlitPrimitive(GL_LINES, {{-1.8f, y, 0.2f}, {1.8f, y, 0.3f}}, {0.2f, 0.4f, 1, 1}, 6));
    root->addChild(unlitPrimitive(
        GL_LINE_STRIP, {{-1.8f, y, -0.2f}, {-0.9f, y, -0.6f}, {0, y, -0.2f}, {0.9f, y, -0.6f}}, {1, 1, 0.2f, 1}, 2));
    root->addChild(unlitPrimitive(
        GL_LINE_LOOP, {{1.1f, y, -0.3f}, {1.7f, y, -0.3f}, {1.7f, y, -0.9f}, {1.1f, y, -0.9f}}, {1, 0.5f, 0, 1}, 2));
    root->addChild(
        unlitPrimitive(GL_POINTS, {{-1.5f, y, -1.1f}, {-1.0f, y, -1.1f}, {-0.5f, y, -1.1f}}, {1, 0, 1, 1}, 4));
    root->addChild(unlitPrimitive(GL_POINTS, {{0.2f, y, -1.1f}, {0.8f, y, -1.1f}}, {0, 1, 1, 1}, 9));
    ASSERT_TRUE(osgDB::writeNodeFile(*root, scene));
    const std::string prefix = dir.file("pl");
    Figures f = compareGl(scene, " --out " + test::shellQuote(prefix));
    expectWithinTolerance("points and lines", f.j);
    // Both images draw them (an image without them would agree just as well
    // on the backdrop): the pixels of each primitive's colour, counted.
    const std::vector<uint8_t> tr = bytesOf(prefix + "-traced.png"), gl = bytesOf(prefix + "-gl.png");
    ASSERT_EQ(tr.size(), gl.size());
    auto count = [](const std::vector<uint8_t>& b, int r, int g, int bl) {
        int n = 0;
        for (size_t i = 0; i + 2 < b.size(); i += 3)
            n += std::abs(b[i] - r) < 8 && std::abs(b[i + 1] - g) < 8 && std::abs(b[i + 2] - bl) < 8;
        return n;
    };
    const int colours[][3] = {{255, 51, 51}, {51, 255, 51}, {51, 102, 255}, {255, 255, 51},
                              {255, 128, 0}, {255, 0, 255}, {0, 255, 255}};
    for (const auto& c : colours) {
        const int nt = count(tr, c[0], c[1], c[2]), ng = count(gl, c[0], c[1], c[2]);
        EXPECT_GT(ng, 8) << "GL pixels of colour " << c[0] << "," << c[1] << "," << c[2];
        EXPECT_NEAR(nt, ng, 0.25 * ng + 4)
            << "traced against GL pixels of colour " << c[0] << "," << c[1] << "," << c[2];
    }
}

namespace {

osg::ref_ptr<osg::MatrixTransform> placed(osg::Node* child, const osg::Matrix& m, const std::string& name) {
    osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(m);
    t->setName(name);
    t->addChild(child);
    return t;
}

osg::ref_ptr<osg::Material> material(osg::Vec4 frontDiffuse, osg::Vec4 backEmission) {
    osg::ref_ptr<osg::Material> m = new osg::Material;
    m->setColorMode(osg::Material::OFF);
    m->setDiffuse(osg::Material::FRONT, frontDiffuse);
    m->setAmbient(osg::Material::FRONT_AND_BACK, {0.1f, 0.1f, 0.1f, 1});
    m->setDiffuse(osg::Material::BACK, {0.1f, 0.1f, 0.1f, 1});
    m->setEmission(osg::Material::BACK, backEmission);
    return m;
}

}  // namespace

// Transforms that mirror (negative determinant) or stretch (non-uniform
// scale) the geometry under them, against GL. A mirror turns a quad that
// winds counter-clockwise towards the camera clockwise on the screen, so GL
// takes it as a back face: two-sided lighting gives it the back material
// (green emission here, not the front's red) and CullFace BACK removes it.
// Normals go through the inverse transpose: the mirrored and the stretched
// spheres are lit as GL lights them. Each colour's pixels are counted in
// both images, so a wrong winding (a red mirrored quad, a drawn culled one)
// fails even where the image-wide figures would pass.
TEST(GlCompareTransforms, MirroredAndStretchedAgainstGl) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    const std::string scene = dir.file("transforms.osgt");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> backdrop = test::geodeOf(
        test::makeQuad4({-3.5f, 1, -2.5f}, {3.5f, 1, -2.5f}, {3.5f, 1, 2.5f}, {-3.5f, 1, 2.5f}, {0, -1, 0}).get(),
        "backdrop");
    backdrop->getOrCreateStateSet()->setAttribute(material({0.45f, 0.45f, 0.5f, 1}, {0, 0, 0, 1}));
    root->addChild(backdrop);
    // A quad centred on the origin, facing -y (the camera), counter-clockwise seen from there.
    osg::ref_ptr<osg::Geode> quad = test::geodeOf(
        test::makeQuad4({-0.6f, 0, -0.6f}, {0.6f, 0, -0.6f}, {0.6f, 0, 0.6f}, {-0.6f, 0, 0.6f}, {0, -1, 0}).get(),
        "quad");
    osg::StateSet* qs = quad->getOrCreateStateSet();
    qs->setAttribute(material({0.9f, 0.1f, 0.1f, 1}, {0, 0.75f, 0, 1}));
    osg::ref_ptr<osg::LightModel> twoSided = new osg::LightModel;
    twoSided->setTwoSided(true);
    qs->setAttribute(twoSided.get());
    const osg::Matrix mirror = osg::Matrix::scale(-1, 1, 1);
    root->addChild(placed(quad.get(), osg::Matrix::translate(-1.9f, 0, 0.8f), "front"));
    root->addChild(placed(quad.get(), mirror * osg::Matrix::translate(0, 0, 0.8f), "mirrored"));
    osg::ref_ptr<osg::MatrixTransform> culled =
        placed(quad.get(), mirror * osg::Matrix::translate(1.9f, 0, 0.8f), "culled");
    culled->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
    root->addChild(culled);
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 0.55f, 48, 24).get(), "ball");
    ball->getOrCreateStateSet()->setAttribute(material({0.85f, 0.8f, 0.1f, 1}, {0, 0, 0, 1}));
    root->addChild(placed(ball.get(), mirror * osg::Matrix::translate(-1.4f, 0, -0.9f), "mirrored-ball"));
    root->addChild(placed(ball.get(), osg::Matrix::scale(1.7f, 1.0f, 0.6f) * osg::Matrix::translate(1.3f, 0, -0.9f),
                          "stretched-ball"));
    ASSERT_TRUE(osgDB::writeNodeFile(*root, scene));
    const std::string prefix = dir.file("tf");
    Figures f = compareGl(scene, " --eye 0,-8,0 --center 0,0,0 --up 0,0,1 --out " + test::shellQuote(prefix));
    expectWithinTolerance("mirrored and stretched transforms", f.j);
    const std::vector<uint8_t> tr = bytesOf(prefix + "-traced.png"), gl = bytesOf(prefix + "-gl.png");
    ASSERT_EQ(tr.size(), gl.size());
    auto count = [](const std::vector<uint8_t>& b, auto is) {
        int n = 0;
        for (size_t i = 0; i + 2 < b.size(); i += 3) n += is(b[i], b[i + 1], b[i + 2]) ? 1 : 0;
        return n;
    };
    auto red = [](int r, int g, int b) { return r > 110 && g < 60 && b < 60; };
    auto green = [](int r, int g, int b) { return g > 120 && r < 80 && b < 80; };
    auto yellow = [](int r, int g, int b) { return r > 90 && g > 80 && b < 50; };
    const struct {
        const char* what;
        int traced, gl;
    } counts[] = {{"red (the front quad only: the culled one is gone)", count(tr, red), count(gl, red)},
                  {"green (the mirrored quad's back material)", count(tr, green), count(gl, green)},
                  {"yellow (the mirrored and stretched balls)", count(tr, yellow), count(gl, yellow)}};
    for (const auto& c : counts) {
        std::printf("[   info   ] %s: traced %d, GL %d pixels\n", c.what, c.traced, c.gl);
        EXPECT_GT(c.gl, 800) << c.what;
        EXPECT_NEAR(c.traced, c.gl, 0.08 * c.gl + 10) << c.what;
    }
}

// compare-gl --time: the committed animated scene (tests/animated.osgt, the
// AnimationPath and Sequence of tests/animated_scene.h) compared at two
// times. Each run agrees with GL within the limits and reports the time it
// was given; the two times give different images, in GL and traced alike,
// each the pose worked out by hand: the red mover centred at x = -2 + 2t on
// y = 1.5, and the Sequence's green frame 0 (at x = -2) at t = 0, its blue
// frame 1 (at x = 2) at t = 0.75.
TEST(GlCompareTime, AnimatedSceneAtTwoTimes) {
    SPECULA_SKIP_UNDER_NO_GL();
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    RenderSettings s = test::animatedSceneSettings(0);
    s.width = 320;  // compareGl's size
    s.height = 240;
    const std::string camera = " --eye 0,0,10 --center 0,0,0 --up 0,1,0 --fovy 40 --depth 1";
    auto at = [&](const std::vector<uint8_t>& b, double x, double y) {
        const size_t i = (size_t(test::pixelRow(s, y)) * size_t(s.width) + size_t(test::pixelColumn(s, x))) * 3;
        return std::vector<int>{b[i], b[i + 1], b[i + 2]};
    };
    auto expectByte = [](const std::vector<int>& got, std::vector<int> want, const std::string& what) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[size_t(c)], want[size_t(c)], 2) << what << ", channel " << c;
    };
    const std::vector<int> red{255, 0, 0}, green{0, 255, 0}, blue{0, 0, 255}, grey(3, test::byteOf(0.3f));
    std::vector<uint8_t> gl[2], traced[2];
    const double times[2] = {0.0, 0.75};
    for (int k = 0; k < 2; ++k) {
        const double t = times[k];
        const std::string name = "animated scene at --time " + std::string(k ? "0.75" : "0");
        const std::string prefix = dir.file("t" + std::to_string(k));
        Figures f = compareGl(test::sourcePath("tests/animated.osgt"),
                              camera + " --time " + (k ? "0.75" : "0") + " --out " + test::shellQuote(prefix));
        expectWithinTolerance(name, f.j);
        ASSERT_TRUE(f.j.contains("simulation_time")) << f.out;
        EXPECT_EQ(f.j["simulation_time"].get<double>(), t) << name;
        gl[k] = bytesOf(prefix + "-gl.png");
        traced[k] = bytesOf(prefix + "-traced.png");
        ASSERT_EQ(gl[k].size(), size_t(s.width * s.height * 3)) << name;
        ASSERT_EQ(traced[k].size(), gl[k].size()) << name;
        for (const auto* img : {&gl[k], &traced[k]}) {
            const std::string what = name + (img == &gl[k] ? ", GL" : ", traced");
            expectByte(at(*img, test::moverX(t), 1.5), red, what + ": the mover");
            expectByte(at(*img, -2.0, 0.0), k ? grey : green, what + ": Sequence frame 0's place");
            expectByte(at(*img, 2.0, 0.0), k ? blue : grey, what + ": Sequence frame 1's place");
        }
    }
    auto differing = [](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
        size_t n = 0;
        for (size_t i = 0; i + 2 < a.size(); i += 3)
            n += std::abs(a[i] - b[i]) > 48 || std::abs(a[i + 1] - b[i + 1]) > 48 || std::abs(a[i + 2] - b[i + 2]) > 48;
        return double(n) / double(a.size() / 3);
    };
    EXPECT_GT(differing(gl[0], gl[1]), 0.02) << "GL drew the same picture at both times";
    EXPECT_GT(differing(traced[0], traced[1]), 0.02) << "the tracer drew the same picture at both times";
}
