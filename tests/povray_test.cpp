// POV-Ray export (eval/povray_export.h): the attenuation fit, the bundled scenes parse and
// render in Debian's povray, and on a diffuse-only scene POV-Ray's image matches Specula's.
// The POV-Ray tests skip when `povray` is not installed (scripts/setup.sh installs it).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>

#include "core/base/image.h"
#include "eval/povray_export.h"
#include "test_util.h"

using namespace specula;
using namespace specula::test;

namespace {

// Renders `pov` (in its own folder: Debian's povray.conf only permits I/O below the working
// directory, /tmp and $HOME) without antialiasing and with linear output, like Specula's.
int runPovray(const TempDir& dir, const std::string& pov, const std::string& png, int w, int h, std::string* log) {
    const std::string logFile = dir.file("povray.log");
    const std::string cmd = "cd " + shellQuote(dir.path()) + " && povray +I" + shellQuote(pov) + " +O" +
                            shellQuote(png) + " +W" + std::to_string(w) + " +H" + std::to_string(h) +
                            " +FN -D -V -A +WT1 File_Gamma=1.0 > " + shellQuote(logFile) + " 2>&1";
    const int status = std::system(cmd.c_str());
    if (log) *log = fileExists(logFile) ? readFileBytes(logFile) : std::string();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double meanAbsDiff(const Image& a, const Image& b) {
    double sum = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        const Vec3 d = clamp01(a.pixels[i]) - clamp01(b.pixels[i]);
        sum += std::fabs(d.x) + std::fabs(d.y) + std::fabs(d.z);
    }
    return sum / (3.0 * double(a.pixels.size()));
}

}  // namespace

TEST(PovFade, ExactForPureLinearAndPureQuadratic) {
    const float R = 3;
    auto check = [&](float kc, float kl, float kq) {
        const PovFade f = fitPovFade(kc, kl, kq, R);
        ASSERT_TRUE(f.fade);
        EXPECT_LT(f.maxRelativeError, 1e-3f) << kc << "/" << kl << "/" << kq;
        for (float d : {0.2f, 1.f, 2.5f, 6.f}) {
            const double gl = 1.0 / (kc + kl * d + kq * d * d);
            const double pov = f.colorScale * 2.0 / (1.0 + std::pow(d / f.fadeDistance, f.fadePower));
            EXPECT_NEAR(pov, gl, 1e-3 * gl) << "d = " << d;
        }
    };
    check(1, 0.5f, 0);  // power 1, fade distance kc/kl
    check(0.5f, 0, 2);  // power 2, fade distance sqrt(kc/kq)
    const PovFade none = fitPovFade(2, 0, 0, R);
    EXPECT_FALSE(none.fade);
    EXPECT_FLOAT_EQ(none.colorScale, 0.5f);
}

TEST(PovFade, MixedAttenuationReportsItsError) {
    const float kc = 0.3f, kl = 0.4f, kq = 0.5f, R = 4;
    const PovFade f = fitPovFade(kc, kl, kq, R);
    ASSERT_TRUE(f.fade);
    double worst = 0;
    for (int k = 0; k < 64; ++k) {
        const double d = R * 0.05 * std::pow(40.0, k / 63.0);
        const double gl = 1.0 / (kc + kl * d + kq * d * d);
        const double pov = f.colorScale * 2.0 / (1.0 + std::pow(d / f.fadeDistance, f.fadePower));
        worst = std::max(worst, std::fabs(pov - gl) / gl);
    }
    std::cout << "attenuation 0.3/0.4/0.5 at R = 4: fade_power " << f.fadePower << ", max relative error "
              << f.maxRelativeError << "\n";
    EXPECT_NEAR(worst, f.maxRelativeError, 1e-4);
    EXPECT_LT(f.maxRelativeError, 0.25f);  // the fit is usable, not exact
}

class PovrayBundled : public ::testing::TestWithParam<const char*> {};

TEST_P(PovrayBundled, SceneParsesAndRenders) {
    SPECULA_REQUIRE_OR_SKIP(havePovray(), "povray is not installed (scripts/setup.sh installs it)");
    const std::string name = GetParam();
    {
        TempDir dir;
        const std::string pov = dir.file(name + ".pov"), png = dir.file(name + ".png");
        std::string output;
        ASSERT_EQ(runSpecula("export-pov " + shellQuote(sourcePath("scenes/" + name + ".osgt")) +
                                 " --width 64 --height 48 --out " + shellQuote(pov),
                             &output),
                  0)
            << output;
        ASSERT_TRUE(fileExists(pov));
        std::string log;
        ASSERT_EQ(runPovray(dir, pov, png, 64, 48, &log), 0) << name << ":\n" << log;
        ASSERT_TRUE(fileExists(png)) << name << ":\n" << log;
        const Image img = readImage(png);
        EXPECT_EQ(img.width, 64);
        EXPECT_EQ(img.height, 48);
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, PovrayBundled,
                         ::testing::Values("mirror-lights", "two-mirrors", "spot-attenuation", "wrap-texenv", "glass",
                                           "cornell-box"));

// A lit plane and a box: diffuse and ambient only, one directional light (hard shadow), no
// textures, no headlight. What differs by design and stays inside the tolerance: pixel
// edges (both sample pixel centres, but silhouettes and the shadow edge can fall either way
// in a pixel), and POV's shadow-ray offset. Measured: 0.0006 mean absolute difference; the
// tolerance is 0.02. Gamma is out of the comparison (assumed_gamma
// 1.0 and File_Gamma=1.0 give linear output, as Specula writes), ambient is mapped exactly
// (finish ambient = ambient_m * total ambient / diffuse_m with ambient_light 1) and a
// directional light has no falloff in either.
TEST(PovrayExport, DiffuseSceneAgreesWithSpecula) {
    SPECULA_REQUIRE_OR_SKIP(havePovray(), "povray is not installed (scripts/setup.sh installs it)");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> plane = geodeOf(makeQuad(-3, -3, 3, 3, 0).get(), "Plane");
    plane->getOrCreateStateSet()->setAttribute(makeMaterial({0.6f, 0.6f, 0.6f, 1}, {0.7f, 0.65f, 0.6f, 1}).get());
    root->addChild(plane.get());
    osg::ref_ptr<osg::Geode> box = new osg::Geode;
    box->setName("Box");
    const float h = 0.5f, top = 1.0f;
    box->addDrawable(makeQuad4({-h, -h, top}, {h, -h, top}, {h, h, top}, {-h, h, top}, {0, 0, 1}).get());
    box->addDrawable(makeQuad4({-h, -h, 0}, {h, -h, 0}, {h, -h, top}, {-h, -h, top}, {0, -1, 0}).get());
    box->addDrawable(makeQuad4({h, -h, 0}, {h, h, 0}, {h, h, top}, {h, -h, top}, {1, 0, 0}).get());
    box->addDrawable(makeQuad4({h, h, 0}, {-h, h, 0}, {-h, h, top}, {h, h, top}, {0, 1, 0}).get());
    box->addDrawable(makeQuad4({-h, h, 0}, {-h, -h, 0}, {-h, -h, top}, {-h, h, top}, {-1, 0, 0}).get());
    box->getOrCreateStateSet()->setAttribute(makeMaterial({0.2f, 0.3f, 0.5f, 1}, {0.3f, 0.45f, 0.8f, 1}).get());
    root->addChild(box.get());
    osg::StateSet* rs = root->getOrCreateStateSet();
    rs->setAttribute(makeLightModel({0.1f, 0.1f, 0.1f, 1}).get());
    root->addChild(
        makeLight(0, {0.5f, -0.4f, 0.75f, 0}, {0.8f, 0.8f, 0.8f, 1}, {0, 0, 0, 1}, {0.05f, 0.05f, 0.05f, 1}, rs).get());

    RenderSettings s;
    s.width = 64;
    s.height = 48;
    s.threads = 1;
    s.headlight = false;
    s.camera.eye = Vec3{1.5f, -5.5f, 3.2f};
    s.camera.center = Vec3{0, 0, 0.4f};
    s.camera.up = Vec3{0, 0, 1};
    s.camera.fovyDeg = 40;
    PreparedScene ps = prepareSceneGraph(root.get(), "diffuse-box", s);
    ThreadPool pool(1);
    const Image specula = renderPrepared(ps, s, pool).image;

    TempDir dir;
    std::vector<std::string> warnings;
    exportPov(ps.scene, s, dir.file("box.pov"), warnings);
    EXPECT_TRUE(warnings.empty());
    std::string log;
    ASSERT_EQ(runPovray(dir, dir.file("box.pov"), dir.file("box.png"), s.width, s.height, &log), 0) << log;
    const Image pov = readImage(dir.file("box.png"));
    ASSERT_EQ(pov.width, s.width);
    ASSERT_EQ(pov.height, s.height);
    const double mad = meanAbsDiff(specula, pov);
    std::cout << "diffuse scene: mean absolute difference POV-Ray vs Specula = " << mad << "\n";
    EXPECT_LT(mad, 0.02);  // measured 0.0006 at 64x48
    // The image is not trivially dark or uniform: the comparison has something to compare.
    double lo = 1, hi = 0;
    for (const Vec3& p : specula.pixels) {
        lo = std::min(lo, double(p.y));
        hi = std::max(hi, double(p.y));
    }
    EXPECT_GT(hi - lo, 0.3);
}
