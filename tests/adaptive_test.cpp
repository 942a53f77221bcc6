// Adaptive quality: --min-weight (adaptive depth) and --aa adaptive (corner
// subdivision), and the per-pixel `time` AOV (docs/rendering-model.md,
// "Adaptive depth" and "Adaptive antialiasing").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <osg/Group>

#include "core/inspect/aov.h"
#include "core/inspect/inspect.h"
#include "core/render/adaptive_aa.h"
#include "core/render/renderer.h"
#include "eval/image_compare.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

RenderSettings small(int w, int h, int depth) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.depth = depth;
    s.threads = 2;
    s.tileSize = 8;
    return s;
}

Image renderWith(const PreparedScene& ps, const RenderSettings& s, RayCounts* rays = nullptr) {
    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    if (rays) *rays = r.rays;
    return r.image;
}

bool sameBytes(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return false;
    return std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Vec3)) == 0;
}

/// An unlit 8 x 8 checkerboard seen at a slant: long oblique edges between
/// large flat squares, the case adaptive antialiasing is for.
osg::ref_ptr<osg::Group> checkerboard() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            osg::ref_ptr<osg::Geometry> q =
                test::makeQuad(float(i) - 4.f, float(j) - 4.f, float(i) - 3.f, float(j) - 3.f, 0.f);
            const float v = (i + j) % 2 ? 0.95f : 0.05f;
            test::setOverallColor(q.get(), osg::Vec4(v, v, v, 1));
            osg::ref_ptr<osg::Geode> g = test::geodeOf(q.get());
            test::setUnlit(g.get());
            root->addChild(g);
        }
    return root;
}

/// Between the two mirrors of scenes/two-mirrors.osgt, looking along their
/// common normal: the centre pixels bounce to the depth limit.
RenderSettings corridor(int w, int h) {
    RenderSettings s = small(w, h, 64);
    s.camera.eye = Vec3d(0.192, 0.515, 1.3);
    s.camera.center = Vec3d(0.566, 1.442, 1.3);
    s.camera.up = Vec3(0, 0, 1);
    return s;
}

RenderSettings checkerSettings(int w, int h) {
    RenderSettings s = small(w, h, 0);
    s.camera.eye = Vec3d(0.7, -7.3, 4.1);
    s.camera.center = Vec3d(0.3, 0.2, 0);
    s.camera.up = Vec3(0, 0, 1);
    s.camera.fovyDeg = 45.f;
    return s;
}

}  // namespace

// --min-weight 0 is the default and today's render, byte for byte (float
// colour, EXR), and cuts nothing.
TEST(MinWeight, ZeroIsByteIdenticalToNoFlag) {
    test::TempDir dir;
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    const std::string common =
        " --width 48 --height 32 --depth 64 --threads 2 --quiet --eye 0.192,0.515,1.3 --center 0.566,1.442,1.3 --up "
        "0,0,1";
    std::string log;
    ASSERT_EQ(
        test::runSpecula(
            "render " + scene + common + " --out " + dir.file("a.exr") + " --timings " + dir.file("a.json"), &log),
        0)
        << log;
    ASSERT_EQ(test::runSpecula("render " + scene + common + " --min-weight 0 --out " + dir.file("b.exr") +
                                   " --timings " + dir.file("b.json"),
                               &log),
              0)
        << log;
    EXPECT_TRUE(sameBytes(readImage(dir.file("a.exr")), readImage(dir.file("b.exr"))));
    const auto a = nlohmann::json::parse(test::readFileBytes(dir.file("a.json")));
    const auto b = nlohmann::json::parse(test::readFileBytes(dir.file("b.json")));
    EXPECT_EQ(a["rays"], b["rays"]);
    EXPECT_EQ(b["min_weight_cut"]["rays"], 0);
    EXPECT_EQ(b["settings"]["min_weight"], 0.0);
    // The in-process default is the same render.
    RenderSettings s = corridor(48, 32);
    PreparedScene ps = prepareSceneFile(scene, s);
    Image def = renderWith(ps, s);
    EXPECT_TRUE(sameBytes(def, readImage(dir.file("a.exr"))));
}

// A positive weight on two facing mirrors at depth 64 casts fewer rays, and
// every pixel stays within the bound the stats state: the sum over the
// pixel's cut rays of (path weight x Tracer::subtreeBound(depth left)).
TEST(MinWeight, SavesRaysWithinTheStatedBound) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    RenderSettings full = corridor(48, 32);
    PreparedScene ps = prepareSceneFile(scene, full);
    RayCounts fullRays, cutRays;
    Image ref = renderWith(ps, full, &fullRays);
    RenderSettings cut = full;
    cut.minWeight = 0.01f;
    Image img = renderWith(ps, cut, &cutRays);
    EXPECT_EQ(fullRays.cutMinWeight, 0u);
    ASSERT_GT(cutRays.cutMinWeight, 0u);
    EXPECT_LT(cutRays.total(), fullRays.total());
    EXPECT_LT(cutRays.reflection, fullRays.reflection);
    EXPECT_FALSE(sameBytes(ref, img)) << "nothing was cut that mattered";

    Tracer tracer(ps.scene, *ps.accel, cut);
    double errorSum = 0, boundSum = 0;
    int cutPixels = 0;
    for (int y = 0; y < cut.height; ++y)
        for (int x = 0; x < cut.width; ++x) {
            RayCounts c;
            const Vec3 v = tracer.tracePixel(x, y, c);
            ASSERT_EQ(v, img.at(x, y)) << "tracePixel is the render's colour";
            const double bound = c.cutBound();
            for (int ch = 0; ch < 3; ++ch) {
                const double e = std::fabs(double(ref.at(x, y)[ch]) - double(img.at(x, y)[ch]));
                ASSERT_LE(e, bound + 1e-5) << "pixel " << x << "," << y << " channel " << ch;
                errorSum += e;
            }
            boundSum += bound;
            cutPixels += c.cutMinWeight > 0;
        }
    EXPECT_GT(cutPixels, 0);
    EXPECT_GT(errorSum, 0.0);
    // The image's summed bound is the stats' (fixed-point, so exactly).
    EXPECT_NEAR(boundSum, cutRays.cutBound(), 1e-6 * boundSum);
    // The bound is a real one: the local shading a cut ray could add is its
    // weight (< 0.01) times Lmax, and two 0.9 mirrors give at most 1/(1-0.9).
    EXPECT_LE(boundSum / double(cutRays.cutMinWeight), 0.01 * 10.0 + 1e-6);
}

// The inspector shows where the path was cut and why.
TEST(MinWeight, InspectorReportsTheCut) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    RenderSettings s = corridor(48, 32);
    s.minWeight = 0.01f;
    PreparedScene ps = prepareSceneFile(scene, s);
    Tracer tracer(ps.scene, *ps.accel, s);
    int px = -1, py = -1;
    for (int y = 0; y < s.height && px < 0; ++y)
        for (int x = 0; x < s.width && px < 0; ++x) {
            RayCounts c;
            tracer.tracePixel(x, y, c);
            if (c.cutMinWeight > 0) px = x, py = y;
        }
    ASSERT_GE(px, 0) << "no pixel was cut";
    RayTree tree = inspectPixel(ps.scene, *ps.accel, s, px, py);
    EXPECT_GT(tree.counts.cutMinWeight, 0u);
    const RayNode* cutNode = nullptr;
    for (const RayNode& n : tree.nodes)
        if (!n.cut.empty()) cutNode = &n;
    ASSERT_NE(cutNode, nullptr);
    EXPECT_EQ(cutNode->cut, "min-weight");
    EXPECT_FALSE(cutNode->hit);
    // Its path weight is below the limit, its parent's is not.
    auto pathWeight = [&](const RayNode* n) {
        Vec3 w(1.f);
        for (; n->parent >= 0; n = &tree.nodes[size_t(n->parent)]) w = w * n->weight;
        return maxComponent(w);
    };
    EXPECT_LT(pathWeight(cutNode), s.minWeight);
    EXPECT_GE(pathWeight(&tree.nodes[size_t(cutNode->parent)]), s.minWeight);
    const std::string json = rayTreeJson(tree).dump();
    EXPECT_NE(json.find("\"cut\":\"min-weight\""), std::string::npos);
    EXPECT_NE(rayTreeText(tree).find("cut (min-weight)"), std::string::npos);
    bool segment = false;
    for (const RaySegment& sg : raySegments(tree, 1.f, 0.1f)) segment |= sg.cut;
    EXPECT_TRUE(segment);
    // Without the limit the same pixel has no cut node.
    RenderSettings full = s;
    full.minWeight = 0;
    for (const RayNode& n : inspectPixel(ps.scene, *ps.accel, full, px, py).nodes) EXPECT_TRUE(n.cut.empty());
}

// At threshold 0 every square subdivides down to depth D, so each pixel is
// the trapezoid rule over the full (2^D + 1)^2 corner lattice: corner weights
// a_i a_j with a = 1/(2n) at the pixel's edges and 1/n inside (n = 2^D).
// The lattice is built here by tracing every lattice point on its own.
TEST(AdaptiveAa, ThresholdZeroIsFullLatticeSupersampling) {
    const int W = 20, H = 14, D = 2, n = 1 << D;
    RenderSettings s = small(W, H, 2);
    s.aa = AaMode::Adaptive;
    s.aaThreshold = 0;
    s.aaDepth = D;
    s.tileSize = 64;  // one tile: every lattice point traced once
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    RayCounts rays;
    Image img = renderWith(ps, s, &rays);
    EXPECT_EQ(rays.primary, uint64_t(W * n + 1) * uint64_t(H * n + 1));

    Tracer tracer(ps.scene, *ps.accel, s);
    std::vector<Vec3> lattice(size_t(W * n + 1) * size_t(H * n + 1));
    const RayCone cone{0.f, tracer.camera().pixelSpread()};
    for (int Y = 0; Y <= H * n; ++Y)
        for (int X = 0; X <= W * n; ++X) {
            Ray r;
            r.origin = tracer.camera().eye();
            r.dir = tracer.camera().direction(float(X) / float(n), float(Y) / float(n));
            RayCounts c;
            lattice[size_t(Y) * size_t(W * n + 1) + size_t(X)] = tracer.trace(r, cone, s.depth, c);
        }
    double worst = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double sum[3] = {0, 0, 0};
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    const double a = (i == 0 || i == n) ? 0.5 / n : 1.0 / n;
                    const double b = (j == 0 || j == n) ? 0.5 / n : 1.0 / n;
                    const Vec3 v = lattice[size_t(y * n + j) * size_t(W * n + 1) + size_t(x * n + i)];
                    for (int c = 0; c < 3; ++c) sum[c] += a * b * double(v[c]);
                }
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(sum[c] - double(img.at(x, y)[c])));
        }
    EXPECT_LT(worst, 2e-6);
}

// On edges between flat squares, adaptive sampling spends fewer samples than
// fixed 16 spp for an equal or lower error against a 64-spp reference.
TEST(AdaptiveAa, FewerSamplesForLessErrorOnCheckerEdges) {
    const int W = 96, H = 64;
    osg::ref_ptr<osg::Group> board = checkerboard();
    RenderSettings ref = checkerSettings(W, H);
    ref.spp = 64;
    PreparedScene ps = prepareSceneGraph(board.get(), "checkerboard", ref);
    Image reference = renderWith(ps, ref);

    RenderSettings fixed = ref;
    fixed.spp = 16;
    RayCounts fixedRays;
    Image fixedImg = renderWith(ps, fixed, &fixedRays);

    RenderSettings adaptive = ref;
    adaptive.spp = 1;
    adaptive.aa = AaMode::Adaptive;
    adaptive.aaThreshold = 0.1f;
    adaptive.aaDepth = 3;
    adaptive.tileSize = 16;
    RayCounts adaptiveRays;
    Image adaptiveImg = renderWith(ps, adaptive, &adaptiveRays);

    const double eFixed = compareImages(fixedImg, reference).rmse;
    const double eAdaptive = compareImages(adaptiveImg, reference).rmse;
    std::printf("checkerboard %dx%d: fixed 16 spp %.2f samples/pixel rmse %.5f; adaptive T 0.1 D 3 %.2f rmse %.5f\n", W,
                H, double(fixedRays.primary) / (W * H), eFixed, double(adaptiveRays.primary) / (W * H), eAdaptive);
    EXPECT_LT(adaptiveRays.primary, fixedRays.primary);
    EXPECT_LE(eAdaptive, eFixed);
    // And it does subdivide: more than one corner per pixel, far fewer than the full lattice.
    EXPECT_GT(adaptiveRays.primary, uint64_t(W + 1) * uint64_t(H + 1));
}

// The same bytes for any thread count and tiling: corners two tiles share are
// pure functions of their lattice coordinates.
TEST(AdaptiveAa, DeterministicAcrossThreadsAndTiles) {
    RenderSettings s = small(40, 26, 3);
    s.aa = AaMode::Adaptive;
    s.aaThreshold = 0.05f;
    s.aaDepth = 3;
    s.threads = 1;
    s.tileSize = 16;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    const Image base = renderWith(ps, s);
    for (int threads : {2, 3})
        for (int tile : {1, 5, 7, 64}) {
            RenderSettings t = s;
            t.threads = threads;
            t.tileSize = tile;
            EXPECT_TRUE(sameBytes(base, renderWith(ps, t))) << threads << " threads, tile " << tile;
        }
    // The inspector's pixel and tracePixel are the render's value.
    Tracer tracer(ps.scene, *ps.accel, s);
    for (int y : {0, 13, 25})
        for (int x : {0, 17, 39}) {
            RayCounts c;
            EXPECT_EQ(tracer.tracePixel(x, y, c), base.at(x, y));
            RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
            EXPECT_EQ(tree.color, base.at(x, y));
            float w = 0;
            for (int r : tree.roots) w += tree.nodes[size_t(r)].weight.x;
            EXPECT_NEAR(w, 1.f, 1e-6f);
        }
}

// The `time` AOV: present, non-negative, and larger where the pixel costs
// more: pixels that bounce between the two mirrors against pixels whose
// hit a wall directly (at most 3 rays: primary and two shadow rays), by medians.
TEST(AovTime, LargerWhereThePixelCostsMore) {
    RenderSettings s = small(96, 64, 64);  // the home view: walls, floor and the two mirrors
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    ThreadPool pool(s.threads);
    AovBuffers b;
    ASSERT_TRUE(computeAovs(ps.scene, *ps.accel, s, pool, b));
    ASSERT_EQ(b.timeNs.size(), size_t(s.width) * size_t(s.height));
    std::vector<float> cheap, dear;
    for (size_t i = 0; i < b.timeNs.size(); ++i) {
        ASSERT_GE(b.timeNs[i], 0.f);
        if (b.rays[i] <= 3) cheap.push_back(b.timeNs[i]);
        if (b.rays[i] >= 12) dear.push_back(b.timeNs[i]);
    }
    ASSERT_GE(cheap.size(), 10u) << "the view should show walls seen directly";
    ASSERT_GE(dear.size(), 10u) << "the view should show the mirrors";
    auto median = [](std::vector<float> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    std::printf("time AOV medians: %zu pixels of <= 3 rays %.0f ns, %zu pixels of >= 12 rays %.0f ns\n", cheap.size(),
                median(cheap), dear.size(), median(dear));
    EXPECT_GT(median(dear), 2.f * median(cheap));
    Image shown = aovImage(b, AovKind::Time, AovEncoding::Display);
    float brightest = 0;
    for (const Vec3& p : shown.pixels) brightest = std::max(brightest, p.x + p.y + p.z);
    EXPECT_GT(brightest, 0.f);
}
