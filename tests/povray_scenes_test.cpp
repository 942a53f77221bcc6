// POV-Ray against Specula on every bundled scene, at the depth each scene needs, with the
// glass shadows POV-Ray draws (`--shadow-through-glass tinted`). Each scene's tolerance sits
// between two measured figures: the faithful export's difference (what the mapping in
// eval/povray_export.h leaves by design) and the difference of an export with one feature
// removed (mirror reflectivity zeroed, glass made opaque, textures dropped, spots turned to
// point lights, attenuation set to constant). The degraded export must exceed the tolerance:
// a lost feature in the exporter would fail here. The test skips without povray.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <functional>

#include "core/base/image.h"
#include "eval/povray_export.h"
#include "test_util.h"

using namespace specula;
using namespace specula::test;

namespace {

int povray(const TempDir& dir, const std::string& pov, const std::string& png, int w, int h, std::string* log) {
    const std::string logFile = dir.file("povray.log");
    const std::string cmd = "cd " + shellQuote(dir.path()) + " && povray +I" + shellQuote(pov) + " +O" +
                            shellQuote(png) + " +W" + std::to_string(w) + " +H" + std::to_string(h) +
                            " +FN -D -V -A +WT1 File_Gamma=1.0 > " + shellQuote(logFile) + " 2>&1";
    const int status = std::system(cmd.c_str());
    if (log) *log = fileExists(logFile) ? readFileBytes(logFile) : std::string();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Diff {
    double rmse = 0, mad = 0;
};
Diff difference(const Image& a, const Image& b) {
    double sq = 0, ab = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        const Vec3 d = clamp01(a.pixels[i]) - clamp01(b.pixels[i]);
        for (float c : {d.x, d.y, d.z}) {
            sq += double(c) * c;
            ab += std::fabs(c);
        }
    }
    const double n = 3.0 * double(a.pixels.size());
    return {std::sqrt(sq / n), ab / n};
}

using Edit = std::function<int(RenderScene&)>;  // returns how many things it changed

int zeroMirrors(RenderScene& s) {
    int n = 0;
    for (Material& m : s.materials)
        if (m.isMirror() && m.refractiveIndex <= 0) {
            m.reflective = Vec3{0, 0, 0};
            ++n;
        }
    return n;
}
int opaqueGlass(RenderScene& s) {
    int n = 0;
    for (Material& m : s.materials)
        if (m.refractiveIndex > 0) {
            m.refractiveIndex = 0;
            ++n;
        }
    return n;
}
int dropTextures(RenderScene& s) {
    int n = 0;
    for (Material& m : s.materials)
        if (m.texture >= 0) {
            m.texture = -1;
            ++n;
        }
    return n;
}
int spotsToPoints(RenderScene& s) {
    int n = 0;
    for (Light& l : s.lights)
        if (l.isSpot()) {
            l.spotCutoff = 180;
            l.cosSpotCutoff = -1;
            l.spotExponent = 0;
            ++n;
        }
    return n;
}
int constantAttenuation(RenderScene& s) {
    int n = 0;
    for (Light& l : s.lights)
        if (l.isAttenuated()) {
            l.constantAttenuation = 1;
            l.linearAttenuation = l.quadraticAttenuation = 0;
            ++n;
        }
    return n;
}

struct Case {
    const char* scene;
    int depth;
    double tolerance;  // RMSE of the clamped channels, POV-Ray against Specula
    std::vector<std::pair<const char*, Edit>> losses;
};

class PovrayScenes : public ::testing::TestWithParam<Case> {};

TEST_P(PovrayScenes, FaithfulWithinToleranceLostFeatureBeyond) {
    SPECULA_REQUIRE_OR_SKIP(havePovray(), "povray is not installed (scripts/setup.sh installs it)");
    const Case& c = GetParam();
    RenderSettings s;
    s.width = 96;
    s.height = 64;
    s.depth = c.depth;
    s.threads = 2;
    s.glassShadows = GlassShadows::Tinted;
    PreparedScene ps = prepareSceneFile(sourcePath(std::string("scenes/") + c.scene + ".osgt"), s);
    ThreadPool pool(2);
    const Image specula = renderPrepared(ps, s, pool).image;

    TempDir dir;
    auto povImage = [&](const RenderScene& scene, const std::string& stem) {
        std::vector<std::string> warnings;
        exportPov(scene, s, dir.file(stem + ".pov"), warnings);
        std::string log;
        EXPECT_EQ(povray(dir, dir.file(stem + ".pov"), dir.file(stem + ".png"), s.width, s.height, &log), 0) << log;
        Image img = readImage(dir.file(stem + ".png"));
        EXPECT_EQ(img.width, s.width);
        EXPECT_EQ(img.height, s.height);
        return img;
    };
    const Diff faithful = difference(specula, povImage(ps.scene, "faithful"));
    std::cout << c.scene << " faithful export: rmse " << faithful.rmse << " (mean abs " << faithful.mad
              << "), tolerance " << c.tolerance << "\n";
    EXPECT_LT(faithful.rmse, c.tolerance) << c.scene;
    for (const auto& [what, edit] : c.losses) {
        RenderScene degraded = ps.scene;
        ASSERT_GT(edit(degraded), 0) << c.scene << " has nothing to remove for " << what;
        const Diff d = difference(specula, povImage(degraded, what));
        std::cout << c.scene << " " << what << ": rmse " << d.rmse << " (mean abs " << d.mad << ")\n";
        EXPECT_GT(d.rmse, c.tolerance) << c.scene << ": the export " << what << " would pass";
    }
}

// Measured at 96x64 (RMSE; Debian's POV-Ray 3.7.0.10, one thread, no antialiasing). What the
// faithful figure is made of, per scene: mirror-lights 0.0017 (the spot's hard GL edge against
// POV's 0.5 deg band, silhouette pixels); two-mirrors 0.0005; spot-attenuation 0.012 (spot
// edges); wrap-texenv 0.010 (texel edges of the 2-texel frame; the clamp and mirror wraps POV
// lacks are baked over each card's uv range, without which it measured 0.092); glass 0.024
// (GL clamps the lit colour to 1 before modulating the brick texture, POV does not: the wall
// is up to 20 % brighter where two lights add past 1); cornell-box 0.015 (GL attenuates the
// ceiling light's ambient term, x0.87 at the back wall, POV's ambient does not: up to 6/255
// brighter). The losses, same order:
//   mirror-lights     no-mirror 0.027, no-texture 0.056, no-spot 0.088, no-attenuation 0.031
//   two-mirrors       no-mirror 0.054
//   spot-attenuation  no-spot 0.33, no-attenuation 0.066
//   wrap-texenv       no-texture 0.21
//   glass             opaque-glass 0.067
//   cornell-box       no-mirror 0.054, opaque-glass 0.061, no-attenuation 0.062
// Each tolerance is at least 1.5 times the faithful figure and at most 1/1.5 of the smallest loss.
INSTANTIATE_TEST_SUITE_P(
    Bundled, PovrayScenes,
    ::testing::Values(
        Case{"mirror-lights",
             2,
             0.008,
             {{"no-mirror", zeroMirrors},
              {"no-texture", dropTextures},
              {"no-spot", spotsToPoints},
              {"no-attenuation", constantAttenuation}}},
        Case{"two-mirrors", 6, 0.01, {{"no-mirror", zeroMirrors}}},
        Case{"spot-attenuation", 2, 0.03, {{"no-spot", spotsToPoints}, {"no-attenuation", constantAttenuation}}},
        Case{"wrap-texenv", 2, 0.04, {{"no-texture", dropTextures}}},
        Case{"glass", 4, 0.04, {{"opaque-glass", opaqueGlass}}},
        Case{"cornell-box",
             4,
             0.03,
             {{"no-mirror", zeroMirrors}, {"opaque-glass", opaqueGlass}, {"no-attenuation", constantAttenuation}}}),
    [](const ::testing::TestParamInfo<Case>& i) {
        std::string n = i.param.scene;
        for (char& ch : n)
            if (ch == '-') ch = '_';
        return n;
    });

}  // namespace
