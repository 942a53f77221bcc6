// The AOV buffers: each has the range and encoding core/inspect/aov.h
// documents, and agrees with the inspector's record of the same pixel.
#include "core/inspect/aov.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "core/base/error.h"
#include "core/inspect/inspect.h"
#include "core/render/renderer.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

struct Fixture {
    RenderSettings settings;
    PreparedScene ps;
    AovBuffers aov;
};

Fixture computeFor(const std::string& rel, int w, int h, int depth = 2) {
    Fixture f;
    f.settings.width = w;
    f.settings.height = h;
    f.settings.depth = depth;
    f.settings.threads = 2;
    f.settings.tileSize = 8;
    f.ps = prepareSceneFile(test::sourcePath(rel), f.settings);
    ThreadPool pool(f.settings.threads);
    EXPECT_TRUE(computeAovs(f.ps.scene, *f.ps.accel, f.settings, pool, f.aov));
    return f;
}

bool inUnit(Vec3 v) {
    return v.x >= 0 && v.x <= 1 && v.y >= 0 && v.y <= 1 && v.z >= 0 && v.z <= 1;
}

/// A per-test scratch folder under the build tree's temp area.
fs::path scratchDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("specula-aov-" + name + "-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

}  // namespace

TEST(Aov, NamesParseAndEncodingFollowsExtension) {
    for (AovKind k : allAovs()) EXPECT_EQ(parseAov(toString(k), "--aov"), k);
    EXPECT_THROW(parseAov("colour", "--aov"), Error);
    EXPECT_EQ(aovEncodingForPath("a/b.EXR"), AovEncoding::Data);
    EXPECT_EQ(aovEncodingForPath("b.hdr"), AovEncoding::Data);
    EXPECT_EQ(aovEncodingForPath("b.png"), AovEncoding::Display);
    EXPECT_EQ(aovEncodingForPath("b.tif"), AovEncoding::Display);
}

// Every buffer value equals what the inspector records for the same pixel
// (same code path), and every encoding keeps its documented range.
TEST(Aov, BuffersMatchInspectorAndDocumentedRanges) {
    Fixture f = computeFor("scenes/mirror-lights.osgt", 48, 30);
    const AovBuffers& b = f.aov;
    ASSERT_EQ(b.width, 48);
    ASSERT_EQ(b.depth.size(), size_t(48 * 30));
    float lo = INFINITY, hi = 0;
    int hits = 0, textured = 0, albedoChecked = 0;
    RayCounts total;
    for (int y = 0; y < b.height; ++y)
        for (int x = 0; x < b.width; ++x) {
            const size_t k = b.index(x, y);
            RayTree tree = inspectPixel(f.ps.scene, *f.ps.accel, f.settings, x, y);
            const RayNode& root = tree.root();
            SCOPED_TRACE("pixel " + std::to_string(x) + "," + std::to_string(y));
            total += tree.counts;
            ASSERT_EQ(b.rays[k], tree.counts.total());
            ASSERT_EQ(b.recursion[k], tree.generations());
            // mip: the first textured hit in trace order (nodes are in trace order).
            float mip = -1.f;
            for (const RayNode& n : tree.nodes)
                if (n.local && n.local->textured) {
                    mip = n.local->lod;
                    break;
                }
            ASSERT_EQ(b.mip[k], mip);
            if (!root.hit) {
                EXPECT_TRUE(std::isinf(b.depth[k]) && b.depth[k] > 0) << "a miss is infinitely far";
                EXPECT_EQ(b.objectId[k], -1);
                EXPECT_EQ(b.normal[k], Vec3(0.f));
                EXPECT_EQ(b.albedo[k], Vec3(0.f));
                continue;
            }
            ++hits;
            const HitRecord& h = *root.hit;
            ASSERT_EQ(b.depth[k], h.t * length(root.ray.dir));
            EXPECT_GT(b.depth[k], 0.f);
            lo = std::min(lo, b.depth[k]);
            hi = std::max(hi, b.depth[k]);
            ASSERT_EQ(b.objectId[k], int32_t(h.object.drawable));
            ASSERT_EQ(b.normal[k], h.shadingNormal);
            EXPECT_NEAR(length(b.normal[k]), 1.f, 1e-5f);
            // Albedo: the diffuse colour (geometry colour where ColorMode says so) times the texel.
            const Material& m = h.material;
            if (m.lighting && !m.twoSided && (m.texture < 0 || m.texEnv == TexEnvMode::Modulate)) {
                Vec4 d = m.front.diffuse;
                if (m.colorMode == ColorMode::Diffuse || m.colorMode == ColorMode::AmbientAndDiffuse) d = h.vertexColor;
                Vec3 want = d.xyz();
                if (m.texture >= 0) {
                    // MODULATE: colour times the texel's colour (an ALPHA texture has none).
                    if (h.textureBase != BaseFormat::Alpha) want = want * root.local->texel.xyz();
                    ++textured;
                }
                EXPECT_NEAR(b.albedo[k].x, want.x, 1e-6f);
                EXPECT_NEAR(b.albedo[k].y, want.y, 1e-6f);
                EXPECT_NEAR(b.albedo[k].z, want.z, 1e-6f);
                ++albedoChecked;
            }
            if (::testing::Test::HasFailure()) return;
        }
    EXPECT_GT(hits, 0);
    EXPECT_GT(textured, 0) << "mirror-lights has textured surfaces in view";
    EXPECT_GT(albedoChecked, hits / 2);
    EXPECT_EQ(b.counts.total(), total.total());

    // Data encodings: the raw values in all three channels.
    Image depthData = aovImage(b, AovKind::Depth, AovEncoding::Data);
    Image idData = aovImage(b, AovKind::ObjectId, AovEncoding::Data);
    Image raysData = aovImage(b, AovKind::Rays, AovEncoding::Data);
    Image recData = aovImage(b, AovKind::Recursion, AovEncoding::Data);
    Image mipData = aovImage(b, AovKind::Mip, AovEncoding::Data);
    Image nData = aovImage(b, AovKind::Normal, AovEncoding::Data);
    // Display encodings.
    Image depthShow = aovImage(b, AovKind::Depth, AovEncoding::Display);
    Image nShow = aovImage(b, AovKind::Normal, AovEncoding::Display);
    Image albedoShow = aovImage(b, AovKind::Albedo, AovEncoding::Display);
    Image idShow = aovImage(b, AovKind::ObjectId, AovEncoding::Display);
    Image raysShow = aovImage(b, AovKind::Rays, AovEncoding::Display);
    Image recShow = aovImage(b, AovKind::Recursion, AovEncoding::Display);
    Image mipShow = aovImage(b, AovKind::Mip, AovEncoding::Display);
    uint32_t maxRays = *std::max_element(b.rays.begin(), b.rays.end());
    std::set<int32_t> ids;
    for (size_t i = 0; i < depthData.pixels.size(); ++i) {
        const bool hit = b.objectId[i] >= 0;
        EXPECT_EQ(depthData.pixels[i], Vec3(b.depth[i]));
        EXPECT_EQ(idData.pixels[i], Vec3(float(b.objectId[i] + 1)));
        EXPECT_EQ(raysData.pixels[i], Vec3(float(b.rays[i])));
        EXPECT_GE(b.rays[i], 1u);
        EXPECT_EQ(recData.pixels[i], Vec3(float(b.recursion[i])));
        EXPECT_TRUE(b.recursion[i] >= 0 && b.recursion[i] <= f.settings.depth);
        EXPECT_EQ(mipData.pixels[i], Vec3(b.mip[i]));
        EXPECT_TRUE(b.mip[i] == -1.f || b.mip[i] >= 0.f);
        EXPECT_EQ(nData.pixels[i], b.normal[i]);

        for (const Image* img : {&depthShow, &nShow, &albedoShow, &idShow, &raysShow, &recShow, &mipShow})
            EXPECT_TRUE(inUnit(img->pixels[i]));
        if (hit) {
            float want = hi > lo ? 1.f - 0.9f * (b.depth[i] - lo) / (hi - lo) : 1.f;
            EXPECT_NEAR(depthShow.pixels[i].x, want, 1e-6f);
            EXPECT_GE(depthShow.pixels[i].x, 0.1f - 1e-6f);
            Vec3 n = b.normal[i] * 0.5f + Vec3(0.5f);
            EXPECT_NEAR(nShow.pixels[i].x, n.x, 1e-6f);
            EXPECT_NEAR(nShow.pixels[i].z, n.z, 1e-6f);
            Vec3 c = idShow.pixels[i];
            EXPECT_EQ(c, b.objectColors[size_t(b.objectId[i])]);
            EXPECT_TRUE(c.x >= 0.25f && c.y >= 0.25f && c.z >= 0.25f) << "object colours stay off black";
            ids.insert(b.objectId[i]);
        } else {
            EXPECT_EQ(depthShow.pixels[i], Vec3(0.f));
            EXPECT_EQ(nShow.pixels[i], Vec3(0.f));
            EXPECT_EQ(idShow.pixels[i], Vec3(0.f));
        }
        EXPECT_EQ(raysShow.pixels[i], heatColor(float(b.rays[i]) / float(maxRays)));
        EXPECT_NEAR(recShow.pixels[i].x, float(b.recursion[i]) / float(f.settings.depth), 1e-6f);
        EXPECT_EQ(mipShow.pixels[i], b.mip[i] < 0 ? Vec3(0.f) : mipColor(b.mip[i]));
        if (::testing::Test::HasFailure()) return;
    }
    // The nearest hit shows white, the farthest 0.1 grey.
    auto nearest = std::min_element(b.depth.begin(), b.depth.end()) - b.depth.begin();
    EXPECT_FLOAT_EQ(depthShow.pixels[size_t(nearest)].x, 1.f);
    EXPECT_EQ(heatColor(1.f), Vec3(1, 1, 0.75f));
    EXPECT_EQ(heatColor(0.f), Vec3(0, 0, 0));
    EXPECT_GT(ids.size(), 3u);
    // Distinct objects get distinct colours.
    std::set<std::tuple<float, float, float>> colours;
    for (int32_t id : ids) {
        Vec3 c = b.objectColors[size_t(id)];
        colours.insert({c.x, c.y, c.z});
    }
    EXPECT_EQ(colours.size(), ids.size());
}

// Object colours are a function of the drawable's path: the same after
// re-extraction and independent of the drawable's index.
TEST(Aov, ObjectColoursAreStable) {
    Fixture a = computeFor("scenes/two-mirrors.osgt", 16, 10);
    Fixture b = computeFor("scenes/two-mirrors.osgt", 16, 10);
    ASSERT_EQ(a.aov.objectColors.size(), a.ps.scene.drawables.size());
    for (size_t i = 0; i < a.aov.objectColors.size(); ++i) {
        EXPECT_EQ(a.aov.objectColors[i], b.aov.objectColors[i]);
        EXPECT_EQ(a.aov.objectColors[i], objectIdColor(a.ps.scene.drawables[i].pathString()));
    }
    EXPECT_EQ(objectIdColor("root/a"), objectIdColor("root/a"));
    EXPECT_NE(objectIdColor("root/a"), objectIdColor("root/b"));
    EXPECT_NE(objectIdColor("root/a", 0), objectIdColor("root/a", 1));
}

// Between the two mirrors some pixels reach the depth limit; none exceed it.
TEST(Aov, RecursionReachesDepthLimit) {
    Fixture f = computeFor("scenes/two-mirrors.osgt", 48, 30, 3);
    int atLimit = 0;
    for (int32_t r : f.aov.recursion) {
        EXPECT_LE(r, 3);
        atLimit += r == 3;
    }
    EXPECT_GT(atLimit, 0);
    Image show = aovImage(f.aov, AovKind::Recursion, AovEncoding::Display);
    float brightest = 0;
    for (const Vec3& p : show.pixels) brightest = std::max(brightest, p.x);
    EXPECT_EQ(brightest, 1.f);
}

// Written files keep the encodings: EXR the raw floats (infinite depth
// included), PNG the bytes of the display encoding.
TEST(Aov, FilesKeepTheirEncodings) {
    Fixture f = computeFor("scenes/mirror-lights.osgt", 24, 16);
    fs::path dir = scratchDir("files");
    for (AovKind k : allAovs()) {
        SCOPED_TRACE(toString(k));
        std::string exr = (dir / (std::string(toString(k)) + ".exr")).string();
        std::string png = (dir / (std::string(toString(k)) + ".png")).string();
        Image data = aovImage(f.aov, k, aovEncodingForPath(exr));
        Image show = aovImage(f.aov, k, aovEncodingForPath(png));
        writeImage(data, exr);
        writeImage(show, png);
        Image e = readImage(exr), p = readImage(png);
        ASSERT_EQ(e.pixels.size(), data.pixels.size());
        ASSERT_EQ(p.pixels.size(), show.pixels.size());
        for (size_t i = 0; i < data.pixels.size(); ++i) {
            ASSERT_EQ(e.pixels[i], data.pixels[i]);
            for (int c = 0; c < 3; ++c) ASSERT_EQ(toByte(p.pixels[i][c]), toByte(show.pixels[i][c]));
        }
    }
    fs::remove_all(dir);
}

TEST(AovCli, RenderWritesTheAov) {
    Fixture f = computeFor("scenes/two-mirrors.osgt", 32, 20);
    fs::path dir = scratchDir("cli");
    std::string out = (dir / "depth.exr").string(), log;
    ASSERT_EQ(test::runSpecula("render " + test::sourcePath("scenes/two-mirrors.osgt") +
                                   " --width 32 --height 20 --aov depth --out " + out,
                               &log),
              0)
        << log;
    Image img = readImage(out);
    Image want = aovImage(f.aov, AovKind::Depth, AovEncoding::Data);
    ASSERT_EQ(img.pixels.size(), want.pixels.size());
    for (size_t i = 0; i < img.pixels.size(); ++i) ASSERT_EQ(img.pixels[i], want.pixels[i]);

    std::string bad = (dir / "bad.png").string();
    EXPECT_EQ(test::runSpecula("render " + test::sourcePath("scenes/two-mirrors.osgt") +
                                   " --width 8 --height 6 --aov colour --out " + bad,
                               &log),
              1);
    EXPECT_NE(log.find("--aov"), std::string::npos) << log;
    EXPECT_NE(log.find("object-id"), std::string::npos) << "the message lists the names: " << log;
    EXPECT_FALSE(fs::exists(bad));
    fs::remove_all(dir);
}
