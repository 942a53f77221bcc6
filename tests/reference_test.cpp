// Reference images: every bundled scene rendered at a small size and held
// against a stored render (tests/reference/*.png) with a per-pixel
// tolerance. A change that moves pixels fails here, writes the difference
// image beside the test binary and says how to regenerate the references
// after an intended change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/renderer.h"
#include "tests/test_util.h"

namespace specula {
namespace {

namespace fs = std::filesystem;

// 8-bit channels may differ by this much anywhere (float rounding that a
// different compiler or SIMD width moves by one step)...
constexpr int kChannelTolerance = 2;
// ...and by more at this share of the pixels at most: triangle edges where a
// ray that grazes the shared edge of two triangles picks the other one. A
// lost feature (a mirror, the glass, a texture, a light) moves far more.
constexpr double kOutlierShare = 0.002;

const char* const kScenes[] = {"mirror-lights", "two-mirrors", "spot-attenuation",
                               "wrap-texenv",   "glass",       "cornell-box"};

RenderSettings referenceSettings() {
    RenderSettings s;
    s.width = 160;
    s.height = 96;
    s.depth = 4;  // deep enough for the glass scene's prism
    s.mip = MipMode::Trilinear;
    s.threads = 2;
    return s;
}

std::string referencePath(const std::string& scene) {
    return test::sourcePath("tests/reference/" + scene + ".png");
}

class ReferenceImage : public ::testing::TestWithParam<const char*> {};

TEST_P(ReferenceImage, MatchesTheStoredRender) {
    const std::string scene = GetParam();
    const RenderSettings s = referenceSettings();
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/" + scene + ".osgt"), s);
    ThreadPool pool(s.threads);
    RenderOutcome o = renderPrepared(ps, s, pool);
    ASSERT_TRUE(o.completed);

    const std::string ref = referencePath(scene);
    if (const char* update = std::getenv("SPECULA_UPDATE_REFERENCES"); update && std::string(update) == "1") {
        fs::create_directories(fs::path(ref).parent_path());
        writeImage(o.image, ref);
        GTEST_SKIP() << "reference regenerated: " << ref;
    }
    ASSERT_TRUE(fs::exists(ref)) << ref << " is missing; regenerate with SPECULA_UPDATE_REFERENCES=1";
    Image expected = readImage(ref);
    ASSERT_EQ(expected.width, s.width);
    ASSERT_EQ(expected.height, s.height);

    const std::vector<uint8_t> got = toRGB8(o.image), want = toRGB8(expected);
    ASSERT_EQ(got.size(), want.size());
    Image diff(s.width, s.height);
    int outliers = 0, worst = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            int d = 0;
            for (int c = 0; c < 3; ++c) {
                size_t i = (size_t(y) * s.width + x) * 3 + c;
                d = std::max(d, std::abs(int(got[i]) - int(want[i])));
            }
            worst = std::max(worst, d);
            if (d > kChannelTolerance) ++outliers;
            // The difference image: grey where within tolerance, red scaled by the difference beyond it.
            float v = d > kChannelTolerance ? std::min(1.f, 0.25f + d / 64.f) : d / 16.f;
            diff.at(x, y) = d > kChannelTolerance ? Vec3(v, 0, 0) : Vec3(v, v, v);
        }
    const double share = double(outliers) / (double(s.width) * s.height);
    if (share > kOutlierShare) {
        fs::create_directories("reference-diff");
        const std::string base = fs::absolute("reference-diff").string() + "/" + scene;
        writeImage(o.image, base + "-actual.png");
        writeImage(diff, base + "-diff.png");
        ADD_FAILURE() << scene << ": " << outliers << " pixels (" << share * 100 << "%) differ by more than "
                      << kChannelTolerance << "/255 (largest " << worst << "/255; allowed " << kOutlierShare * 100
                      << "%).\n  This render: " << base << "-actual.png\n  Difference: " << base
                      << "-diff.png\n  After an intended change, regenerate the references with\n"
                      << "    SPECULA_UPDATE_REFERENCES=1 build/tests/specula_tests --gtest_filter='*ReferenceImage*'\n"
                      << "  and commit tests/reference/*.png.";
    }
}

INSTANTIATE_TEST_SUITE_P(BundledScenes, ReferenceImage, ::testing::ValuesIn(kScenes),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             std::string n = info.param;
                             std::replace(n.begin(), n.end(), '-', '_');
                             return n;
                         });

}  // namespace
}  // namespace specula
