// Output is bit-identical for any thread count (Tracer, renderImage): tiles are
// independent and every pixel is traced by the same code whichever worker
// takes it.
#include <gtest/gtest.h>

#include <cstring>
#include <future>

#include "tests/test_util.h"

using namespace specula;

namespace {

bool sameFloats(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Vec3)) == 0;
}

size_t firstDifference(const Image& a, const Image& b) {
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (std::memcmp(&a.pixels[i], &b.pixels[i], sizeof(Vec3)) != 0) return i;
    return a.pixels.size();
}

}  // namespace

TEST(Determinism, OneTwoAndSevenThreadsGiveIdenticalBytes) {
    RenderSettings s;
    s.width = 160;
    s.height = 96;
    const std::string scene = test::sourcePath("scenes/mirror-lights.osgt");
    PreparedScene ps = prepareSceneFile(scene, s);
    ASSERT_EQ(ps.scene.textures.size(), 3u) << "the default scene's textures resolved";
    test::TempDir dir;
    Image reference;
    RayCounts referenceRays;
    std::string referencePng;
    for (int threads : {1, 2, 7}) {
        s.threads = threads;
        ThreadPool pool(threads);
        ASSERT_EQ(pool.size(), threads);
        RenderOutcome r = renderPrepared(ps, s, pool);
        ASSERT_TRUE(r.completed);
        std::string png = dir.file("t" + std::to_string(threads) + ".png");
        writeImage(r.image, png);
        if (threads == 1) {
            reference = r.image;
            referenceRays = r.rays;
            referencePng = test::readFileBytes(png);
            // Not trivially identical: the image has content beyond the background.
            size_t notBackground = 0;
            for (const Vec3& p : r.image.pixels) notBackground += p != ps.scene.background ? 1 : 0;
            EXPECT_GT(notBackground, r.image.pixels.size() / 8);
            EXPECT_GT(r.rays.reflection, 0u);
            EXPECT_GT(r.rays.shadow, 0u);
            continue;
        }
        size_t i = firstDifference(reference, r.image);
        EXPECT_TRUE(sameFloats(reference, r.image)) << threads << " threads: first differing pixel ("
                                                    << i % size_t(s.width) << ", " << i / size_t(s.width) << ")";
        EXPECT_EQ(test::readFileBytes(png), referencePng) << threads << " threads: PNG bytes differ";
        EXPECT_EQ(r.rays.primary, referenceRays.primary);
        EXPECT_EQ(r.rays.shadow, referenceRays.shadow);
        EXPECT_EQ(r.rays.reflection, referenceRays.reflection);
        EXPECT_EQ(r.rays.refraction, referenceRays.refraction);
    }
}

TEST(Determinism, TileSizeDoesNotChangeTheImage) {
    RenderSettings s;
    s.width = 97;  // not a multiple of any tile size used
    s.height = 61;
    s.threads = 2;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    ThreadPool pool(2);
    Image reference;
    for (int tile : {16, 7, 64}) {
        s.tileSize = tile;
        RenderOutcome r = renderPrepared(ps, s, pool);
        if (tile == 16)
            reference = r.image;
        else
            EXPECT_TRUE(sameFloats(reference, r.image)) << "tile size " << tile;
    }
}

TEST(Determinism, CliOneAndSevenThreadsWriteIdenticalFiles) {
    test::TempDir dir;
    const std::string scene = test::shellQuote(test::sourcePath("scenes/mirror-lights.osgt"));
    std::string out;
    std::future<int> seven = std::async(std::launch::async, [&] {
        return test::runSpecula("render " + scene + " --width 120 --height 72 --threads 7 --out " +
                                test::shellQuote(dir.file("t7.png")));
    });
    ASSERT_EQ(test::runSpecula("render " + scene + " --width 120 --height 72 --threads 1 --out " +
                                   test::shellQuote(dir.file("t1.png")),
                               &out),
              0)
        << out;
    ASSERT_EQ(seven.get(), 0);
    std::string a = test::readFileBytes(dir.file("t1.png")), b = test::readFileBytes(dir.file("t7.png"));
    EXPECT_GT(a.size(), 100u);
    EXPECT_EQ(a, b);
}

TEST(Determinism, FourSamplesPerPixelAcrossThreadsAndTileSizes) {
    // The multi-sample path: every pixel's samples come from the fixed pattern and
    // are summed in one order whichever worker takes its tile.
    RenderSettings s;
    s.width = 97;  // not a multiple of any tile size used
    s.height = 61;
    s.spp = 4;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    Image reference;
    RayCounts referenceRays;
    for (int threads : {1, 2, 7}) {
        ThreadPool pool(threads);
        ASSERT_EQ(pool.size(), threads);
        for (int tile : {16, 7, 64}) {
            s.threads = threads;
            s.tileSize = tile;
            RenderOutcome r = renderPrepared(ps, s, pool);
            ASSERT_TRUE(r.completed);
            if (threads == 1 && tile == 16) {
                reference = r.image;
                referenceRays = r.rays;
                EXPECT_EQ(r.rays.primary, uint64_t(4) * uint64_t(s.width) * uint64_t(s.height));
                continue;
            }
            size_t i = firstDifference(reference, r.image);
            EXPECT_TRUE(sameFloats(reference, r.image))
                << threads << " threads, tile " << tile << ": first differing pixel (" << i % size_t(s.width) << ", "
                << i / size_t(s.width) << ")";
            EXPECT_EQ(r.rays.primary, referenceRays.primary) << threads << " threads, tile " << tile;
            EXPECT_EQ(r.rays.shadow, referenceRays.shadow) << threads << " threads, tile " << tile;
            EXPECT_EQ(r.rays.reflection, referenceRays.reflection) << threads << " threads, tile " << tile;
        }
    }
    // Four samples are not one: the image is not the pixel-centre render.
    RenderSettings one = s;
    one.spp = 1;
    one.threads = 2;
    ThreadPool pool(2);
    RenderOutcome single = renderPrepared(ps, one, pool);
    EXPECT_FALSE(sameFloats(reference, single.image)) << "spp 4 rendered the same floats as spp 1";
}
