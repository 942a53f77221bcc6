// Memory accounting (the timings' `memory` object), the sharing counts of
// `specula info` and the flattening memory budget (docs/performance.md, "Memory").
#include "core/render/memory.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <osg/Image>
#include <osg/MatrixTransform>
#include <osg/Texture2D>
#include <osgDB/WriteFile>

#include "core/accel/embree_devices.h"
#include "core/base/error.h"
#include "core/base/process_memory.h"
#include "core/scene/extract.h"
#include "core/scene/graph_counts.h"
#include "core/scene/loader.h"
#include "test_util.h"

namespace specula {
namespace {

/// An n x n grid of quads as indexed triangles: (n+1)^2 vertices, 2 n^2
/// triangles, per-vertex normals and texture coordinates.
osg::ref_ptr<osg::Geometry> grid(int n) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* nrm = new osg::Vec3Array;
    auto* uv = new osg::Vec2Array;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            v->push_back({float(i) / float(n) - 0.5f, float(j) / float(n) - 0.5f, 0.f});
            nrm->push_back({0, 0, 1});
            uv->push_back({float(i) / float(n), float(j) / float(n)});
        }
    auto* idx = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const unsigned a = unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n) + 2, d = a + unsigned(n) + 1;
            for (unsigned k : {a, b, c, a, c, d}) idx->push_back(k);
        }
    g->setVertexArray(v);
    g->setNormalArray(nrm, osg::Array::BIND_PER_VERTEX);
    g->setTexCoordArray(0, uv);
    g->addPrimitiveSet(idx);
    return g;
}

osg::ref_ptr<osg::MatrixTransform> at(float x, float y, osg::Node* child) {
    osg::ref_ptr<osg::MatrixTransform> mt = new osg::MatrixTransform(osg::Matrix::translate(x, y, 0));
    mt->addChild(child);
    return mt;
}

RenderScene extract(osg::Node* root, uint64_t budget = 0) {
    std::vector<std::string> warnings;
    ExtractOptions o;
    o.memoryBudgetBytes = budget;
    return extractScene(root, "memory-test", o, warnings);
}

/// Texels of a full GL mip chain of a w x h image: every level down to 1 x 1.
uint64_t chainTexels(int w, int h) {
    uint64_t n = 0;
    for (;;) {
        n += uint64_t(w) * uint64_t(h);
        if (w == 1 && h == 1) return n;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
    }
}

// ---- bytes per part ---------------------------------------------------------

TEST(Memory, GeometryBytesFollowTheFormula) {
    const int n = 20;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(grid(n).get()));
    RenderScene s = extract(root.get());
    const uint64_t v = uint64_t(n + 1) * uint64_t(n + 1), t = 2ull * uint64_t(n) * uint64_t(n);
    ASSERT_EQ(s.positions.size(), v);
    ASSERT_EQ(s.triangles.size(), t);
    // The documented formula, and the one drawable record with its path
    // ([Group]/[Geode]/[Geometry]: three entries, three names and their ends).
    EXPECT_EQ(sceneDrawableBytes(s), sizeof(DrawableRecord) + 3 * 8 + (7 + 7 + 10) + 3 * 4);
    EXPECT_EQ(sceneGeometryBytes(s), 48 * v + 28 * t + sceneDrawableBytes(s));
}

TEST(Memory, TextureBytesCountTheMipPyramidAndSharedImagesOnce) {
    const int w = 64, h = 16;
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(w, h, 1, GL_RGB, GL_UNSIGNED_BYTE);
    std::fill(img->data(), img->data() + img->getTotalSizeInBytes(), 128);
    osg::ref_ptr<osg::Group> root = new osg::Group;
    // Two Texture2D objects over one image share one pyramid: counted once.
    for (int k = 0; k < 2; ++k) {
        osg::ref_ptr<osg::Geode> geode = test::geodeOf(grid(2).get());
        geode->getOrCreateStateSet()->setTextureAttributeAndModes(0, new osg::Texture2D(img.get()));
        root->addChild(at(float(k) * 2.f, 0, geode.get()));
    }
    RenderScene s = extract(root.get());
    ASSERT_EQ(s.textures.size(), 2u);
    EXPECT_EQ(sceneTextureBytes(s), 16 * chainTexels(w, h));  // 16 bytes a texel, all 7 levels
    EXPECT_EQ(chainTexels(w, h), 1024u + 256 + 64 + 16 + 4 + 2 + 1);
}

TEST(Memory, BvhBytesGrowWithTheTrianglesForEveryAccelerator) {
    for (AccelKind kind : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
        uint64_t previous = 0;
        for (int n : {8, 64}) {
            osg::ref_ptr<osg::Group> root = new osg::Group;
            root->addChild(test::geodeOf(grid(n).get()));
            RenderSettings rs;
            rs.accel = kind;
            PreparedScene ps = prepareSceneGraph(root.get(), "grid", rs);
            const uint64_t b = ps.accel->memoryBytes();
            EXPECT_GT(b, 0u) << toString(kind);
            // At least the copy of the positions it traces.
            EXPECT_GE(b, ps.scene.positions.size() * sizeof(Vec3)) << toString(kind);
            EXPECT_GT(b, previous) << toString(kind) << " n=" << n;
            if (kind == AccelKind::Embree)  // Embree's own allocations beyond the tables it is given
                EXPECT_GT(b, ps.scene.positions.size() * 12 + ps.scene.triangles.size() * (16 + 16));
            previous = b;
        }
    }
}

TEST(Memory, TheKdTreeCountsItsTrees) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(grid(32).get()));
    RenderSettings rs;
    rs.accel = AccelKind::None;
    PreparedScene plain = prepareSceneGraph(root.get(), "grid", rs);
    rs.accel = AccelKind::KdTree;
    PreparedScene kd = prepareSceneGraph(root.get(), "grid", rs);
    // The same tables, plus the kd-tree's nodes and indices.
    EXPECT_GT(kd.accel->memoryBytes(), plain.accel->memoryBytes());
}

// ---- the timings JSON -----------------------------------------------------------

TEST(Memory, TimingsJsonReportsEveryPart) {
    test::TempDir dir;
    const int w = 97, h = 61;
    std::string out;
    ASSERT_EQ(test::runSpecula("render " + test::sourcePath("scenes/mirror-lights.osgt") + " --out " +
                                   dir.file("a.png") + " --timings " + dir.file("a.json") + " --width " +
                                   std::to_string(w) + " --height " + std::to_string(h) + " --quiet",
                               &out),
              0)
        << out;
    std::ifstream f(dir.file("a.json"));
    nlohmann::json j = nlohmann::json::parse(f);
    ASSERT_TRUE(j.contains("memory")) << j.dump();
    const auto& m = j["memory"];
    EXPECT_EQ(m["framebuffer_bytes"].get<uint64_t>(), uint64_t(w) * h * 12);  // three floats a pixel
    EXPECT_GT(m["geometry_bytes"].get<uint64_t>(), 0u);
    EXPECT_GT(m["bvh_bytes"].get<uint64_t>(), 0u);
    // Its three textures (256², 256², 512²), each with its full pyramid.
    EXPECT_EQ(m["texture_bytes"].get<uint64_t>(), 16 * (2 * chainTexels(256, 256) + chainTexels(512, 512)));
    const uint64_t sum = m["geometry_bytes"].get<uint64_t>() + m["bvh_bytes"].get<uint64_t>() +
                         m["texture_bytes"].get<uint64_t>() + m["framebuffer_bytes"].get<uint64_t>();
    EXPECT_EQ(m["accounted_bytes"].get<uint64_t>(), sum);
    EXPECT_GE(m["peak_rss_bytes"].get<uint64_t>(), sum);
    EXPECT_NE(out.find("peak RSS"), std::string::npos) << out;
}

TEST(Memory, PeakRssCoversWhatWasAllocated) {
    // 64 MB touched: resident now, so the peak (in bytes) is at least that and
    // at least the resident set.
    const size_t n = size_t(64) << 20;
    std::vector<char> block(n, 1);
    const uint64_t now = currentRssBytes();
    EXPECT_GE(now, uint64_t(n));
    EXPECT_GE(peakRssBytes(), now);
    EXPECT_GT(physicalMemoryBytes(), uint64_t(n));
    EXPECT_EQ(block[n / 2], 1);
}

TEST(Memory, AccountedPartsFitUnderThePeak) {
    // A frame of 2000 x 1000 (24 MB) and a 600k-triangle grid: the parts are
    // large next to the process's baseline, so a unit slip shows.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(grid(550).get()));
    RenderSettings rs;
    rs.width = 2000;
    rs.height = 1000;
    PreparedScene ps = prepareSceneGraph(root.get(), "grid", rs);
    Image frame(rs.width, rs.height);
    const MemoryUsage m = measureMemory(ps.scene, *ps.accel, imageBytes(frame));
    EXPECT_EQ(m.framebufferBytes, 2000u * 1000u * 12u);
    EXPECT_GT(m.bvhBytes, ps.scene.triangles.size() * 12);  // at least the index copy
    EXPECT_GE(m.peakRssBytes, m.accountedBytes());
}

// ---- sharing: unique against drawn ---------------------------------------------------

TEST(Sharing, AGeodeUnderSeveralTransforms) {
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(4).get(), "mesh");  // 32 triangles
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int k = 0; k < 5; ++k) root->addChild(at(float(k) * 2, 0, mesh.get()));
    const GraphCounts c = countGraph(root.get());
    EXPECT_EQ(c.trianglesUnique, 32u);
    EXPECT_EQ(c.trianglesDrawn, 5u * 32);
    EXPECT_EQ(c.drawablesUnique, 1u);
    EXPECT_EQ(c.drawablesDrawn, 5u);
    EXPECT_EQ(c.instances, 5u);
    EXPECT_EQ(c.sharedSubgraphs, 1u);
    EXPECT_EQ(c.instancesNested, 5u);
    EXPECT_EQ(extract(root.get()).triangleCount(), c.trianglesDrawn);  // what is traced today
}

// Counting reads no index and trusts no count: a DrawArrays of 2^31 - 1
// vertices over a 3-vertex array (which extraction refuses) is counted by
// arithmetic at once, and every mode gives what OSG's triangle functor and
// so extraction make (an incomplete last GL_TRIANGLES triangle dropped).
TEST(Sharing, CountsFromEachSetsCountWithoutReadingIt) {
    struct Case {
        GLenum mode;
        unsigned count;
        uint64_t triangles;
    };
    const Case cases[] = {{GL_TRIANGLES, 7, 2},  {GL_TRIANGLE_STRIP, 7, 5}, {GL_TRIANGLE_FAN, 6, 4},
                          {GL_POLYGON, 5, 3},    {GL_QUADS, 11, 4},         {GL_QUAD_STRIP, 8, 6},
                          {GL_QUAD_STRIP, 7, 4}, {GL_LINES, 8, 0},          {GL_TRIANGLES, 2, 0}};
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
        auto* v = new osg::Vec3Array;
        for (unsigned i = 0; i < 12; ++i) v->push_back({float(i % 4), float(i / 4), float((i * 7) % 3)});
        g->setVertexArray(v);
        auto* e = new osg::DrawElementsUShort(c.mode);
        for (unsigned i = 0; i < c.count; ++i) e->push_back(GLushort(i));
        g->addPrimitiveSet(e);
        osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
        EXPECT_EQ(countGraph(geode.get()).trianglesDrawn, c.triangles) << "mode " << c.mode << ", " << c.count;
        if (c.triangles > 0)
            EXPECT_EQ(extract(geode.get()).triangleCount(), c.triangles) << "mode " << c.mode << ", " << c.count;
    }
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back({0, 0, 0});
    v->push_back({1, 0, 0});
    v->push_back({0, 1, 0});
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 2147483647));
    EXPECT_EQ(countGraph(test::geodeOf(g.get()).get()).trianglesDrawn, 2147483647u / 3);
}

TEST(Sharing, NestedSharingAndASharedGeometry) {
    // A block of 4 copies of a tree, the block itself copied 3 times; beside
    // it one unshared ground, and one geometry shared by two Geodes.
    osg::ref_ptr<osg::Geode> tree = test::geodeOf(grid(2).get(), "tree");  // 8 triangles
    osg::ref_ptr<osg::Group> block = new osg::Group;
    for (int k = 0; k < 4; ++k) block->addChild(at(float(k), 0, tree.get()));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int k = 0; k < 3; ++k) root->addChild(at(0, float(k) * 5, block.get()));
    root->addChild(test::geodeOf(grid(3).get(), "ground"));  // 18 triangles
    osg::ref_ptr<osg::Geometry> rock = grid(1);              // 2 triangles
    root->addChild(at(9, 0, test::geodeOf(rock.get(), "rockA").get()));
    root->addChild(at(9, 3, test::geodeOf(rock.get(), "rockB").get()));
    const GraphCounts c = countGraph(root.get());
    EXPECT_EQ(c.trianglesDrawn, 12u * 8 + 18 + 2 * 2);
    EXPECT_EQ(c.trianglesUnique, 8u + 18 + 2);
    EXPECT_EQ(c.drawablesDrawn, 12u + 1 + 2);
    EXPECT_EQ(c.drawablesUnique, 3u);
    // One level: 3 block instances (the trees flattened into the block) and 2 rocks.
    EXPECT_EQ(c.instances, 3u + 2);
    EXPECT_EQ(c.sharedSubgraphs, 2u);
    // Every level: 3 blocks, 4 trees inside the block, 2 rocks.
    EXPECT_EQ(c.instancesNested, 3u + 4 + 2);
    EXPECT_EQ(extract(root.get()).triangleCount(), c.trianglesDrawn);
}

TEST(Sharing, CountsFollowWhatExtractionWalks) {
    // A node masked off and a switched-off child draw nothing; a shared
    // Geode with no triangles (points only) makes no instance.
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(2).get());
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(at(0, 0, mesh.get()));
    osg::ref_ptr<osg::MatrixTransform> hidden = at(3, 0, mesh.get());
    hidden->setNodeMask(0);
    root->addChild(hidden.get());
    osg::ref_ptr<osg::Geometry> points = new osg::Geometry;
    auto* pv = new osg::Vec3Array;
    pv->push_back({0, 0, 0});
    points->setVertexArray(pv);
    points->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, 1));
    osg::ref_ptr<osg::Geode> dots = test::geodeOf(points.get());
    root->addChild(at(0, 3, dots.get()));
    root->addChild(at(0, 6, dots.get()));
    const GraphCounts c = countGraph(root.get());
    EXPECT_EQ(c.trianglesDrawn, 8u);
    EXPECT_EQ(c.instances, 0u);
    EXPECT_EQ(c.instancesNested, 0u);
    EXPECT_EQ(extract(root.get()).triangleCount(), c.trianglesDrawn);
}

TEST(Sharing, DrawnTrianglesAreTheExtractedOnesOnRealScenes) {
    std::vector<std::string> files;
    for (const char* s : {"mirror-lights.osgt", "glass.osgt", "cornell-box.osgt", "texture-units.osgt"})
        files.push_back(test::sourcePath(std::string("scenes/") + s));
    if (test::haveModels()) files.push_back(std::string(SPECULA_MODELS_DIR) + "/lz.osgt");  // billboards
    LoadOptions lo = defaultLoadOptions();
    lo.isolate = false;
    for (const std::string& f : files) {
        osg::ref_ptr<osg::Node> root = loadSceneFile(f, lo);
        std::vector<std::string> warnings;
        RenderScene s = extractScene(root.get(), f, ExtractOptions(), warnings);
        EXPECT_EQ(countGraph(root.get()).trianglesDrawn, s.triangleCount()) << f;
    }
}

TEST(Sharing, InfoReportsUniqueDrawnAndInstances) {
    test::TempDir dir;
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(4).get(), "mesh");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int k = 0; k < 7; ++k) root->addChild(at(float(k) * 2, 0, mesh.get()));
    const std::string file = dir.file("shared.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*root, file));
    std::string out;
    ASSERT_EQ(test::runSpecula("info " + file + " --json", &out), 0) << out;
    nlohmann::json j = nlohmann::json::parse(out.substr(out.find('{')));
    const auto& c = j["counts"];
    EXPECT_EQ(c["triangles"].get<uint64_t>(), 7u * 32);  // the existing field, unchanged
    EXPECT_EQ(c["triangles_drawn"].get<uint64_t>(), 7u * 32);
    EXPECT_EQ(c["triangles_unique"].get<uint64_t>(), 32u);
    EXPECT_EQ(c["instances"].get<uint64_t>(), 7u);
    EXPECT_EQ(c["shared_subgraphs"].get<uint64_t>(), 1u);
    ASSERT_EQ(test::runSpecula("info " + file, &out), 0) << out;
    EXPECT_NE(out.find("32 unique / 224 drawn triangles"), std::string::npos) << out;
}

// ---- the flattening budget -------------------------------------------------------

// ---- instances: bytes per copy, and accelerators sharing bottom levels --------

/// `copies` translated copies of one 16 x 16 grid (512 triangles), instanced with Embree.
PreparedScene gridCopies(int copies) {
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(16).get(), "mesh");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int k = 0; k < copies; ++k) root->addChild(at(float(k % 32) * 2, float(k / 32) * 2, mesh.get()));
    RenderSettings rs;
    rs.accel = AccelKind::Embree;
    rs.threads = 2;
    return prepareSceneGraph(root.get(), "copies", rs);
}

TEST(Memory, EachInstanceCostsItsRecordItsMatrixAndEmbreesInstance) {
    PreparedScene a = gridCopies(64), b = gridCopies(64 + 960);
    ASSERT_EQ(a.scene.instances.size(), 64u);
    ASSERT_EQ(b.scene.instances.size(), 1024u);
    const MemoryUsage ma = measureMemory(a.scene, *a.accel, 0), mb = measureMemory(b.scene, *b.accel, 0);
    // The scene: one instance record, one affine double matrix and one
    // drawable record with its node path's share per instance, nothing else
    // grows with the copies (no spare capacity either; the paths:
    // tests/memory_paths_test.cpp).
    EXPECT_EQ(mb.geometryBytes - ma.geometryBytes, 960 * (sizeof(InstanceRecord) + sizeof(AffineMatrix)) +
                                                       sceneDrawableBytes(b.scene) - sceneDrawableBytes(a.scene));
    EXPECT_LE(sizeof(InstanceRecord) + sizeof(AffineMatrix), 200u);
    // The accelerator: Embree's instance geometry and top-level BVH (153
    // bytes a copy here, measured) and 8 bytes of flags; no copy of the
    // matrix (it reads the scene's array, 96 bytes a copy more) and no
    // lookup table.
    const double bvhPerCopy = double(mb.bvhBytes - ma.bvhBytes) / 960.0;
    EXPECT_LE(bvhPerCopy, 200.0);
    EXPECT_GE(bvhPerCopy, 8.0);
    EXPECT_EQ(a.scene.instanceToWorld.use_count(), 2) << "the scene and the accelerator hold one array";
}

TEST(Memory, AnAcceleratorKeepingAnotherScenesMatricesCountsThem) {
    PreparedScene ps = gridCopies(100);
    RenderScene copy = ps.scene;  // the same geometry, its own matrix array (as a new extraction has)
    copy.instanceToWorld = std::make_shared<const std::vector<AffineMatrix>>(*ps.scene.instanceToWorld);
    ASSERT_TRUE(sameGeometry(ps.scene, copy));
    const uint64_t own = measureMemory(ps.scene, *ps.accel, 0).bvhBytes;
    EXPECT_EQ(measureMemory(copy, *ps.accel, 0).bvhBytes, own + 100 * sizeof(AffineMatrix));
}

TEST(Memory, AcceleratorsSharingBottomLevelsEachCountTheirOwnTopLevel) {
    PreparedScene ps = gridCopies(300);
    const uint64_t before = ps.accel->memoryBytes();
    RenderScene moved = ps.scene;
    auto matrices = std::make_shared<std::vector<AffineMatrix>>(*ps.scene.instanceToWorld);
    (*matrices)[7][9] += 0.5;  // copy 7 moves along x
    moved.instanceToWorld = std::move(matrices);
    std::unique_ptr<Accelerator> top = withMovedInstances(*ps.accel, moved);
    ASSERT_NE(top, nullptr);
    EXPECT_EQ(top->buildCounts().bottomLevel, 0u);
    // The first accelerator's report does not grow by the second's top level
    // on the device they share, and the second's reports the shared part
    // once plus its own top level: about the first's, and unchanged when the
    // first goes away (it never included the first's top level).
    EXPECT_EQ(ps.accel->memoryBytes(), before);
    const uint64_t second = top->memoryBytes();
    EXPECT_NEAR(double(second), double(before), 0.05 * double(before));
    ps.accel.reset();
    EXPECT_EQ(top->memoryBytes(), second);
    // It still traces: the moved copy's matrix is read from `moved`'s array.
    EXPECT_EQ(moved.instanceToWorld.use_count(), 2);
}

TEST(MemoryBudget, ExtractionRefusesAboveTheBudget) {
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(10).get(), "mesh");  // 200 triangles
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int k = 0; k < 10; ++k) root->addChild(at(float(k) * 2, 0, mesh.get()));
    const uint64_t need = 2000 * kFlattenedBytesPerTriangle;
    EXPECT_EQ(estimateFlattenedBytes(countGraph(root.get())), need);
    EXPECT_EQ(extract(root.get(), need).triangleCount(), 2000u);  // at the budget: flattened
    try {
        extract(root.get(), need - 1);
        FAIL() << "flattened above the budget";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("memory-test"), std::string::npos) << m;
        EXPECT_NE(m.find("2000 drawn triangles"), std::string::npos) << m;
        EXPECT_NE(m.find("200 unique"), std::string::npos) << m;
        EXPECT_NE(m.find("--memory-budget-mb"), std::string::npos) << m;
    }
}

TEST(MemoryBudget, TheDefaultIsAShareOfPhysicalMemory) {
    EXPECT_EQ(defaultMemoryBudgetBytes(), physicalMemoryBytes() / 4 * 3);
    EXPECT_GT(defaultMemoryBudgetBytes(), 0u);
    EXPECT_EQ(memoryBudgetDefault(), defaultMemoryBudgetBytes());
    setMemoryBudgetDefault(1234);
    EXPECT_EQ(memoryBudgetDefault(), 1234u);
    setMemoryBudgetDefault(0);
    EXPECT_EQ(memoryBudgetDefault(), defaultMemoryBudgetBytes());
}

TEST(MemoryBudget, RenderRefusesWithATinyBudgetAndWritesNothing) {
    test::TempDir dir;
    const std::string scene = test::sourcePath("scenes/mirror-lights.osgt");
    std::string out;
    const int rc = test::runSpecula("render " + scene + " --out " + dir.file("a.png") + " --timings " +
                                        dir.file("a.json") + " --width 32 --height 24 --memory-budget-mb 0.01 --quiet",
                                    &out);
    EXPECT_NE(rc, 0) << out;
    EXPECT_NE(out.find("mirror-lights.osgt"), std::string::npos) << out;
    EXPECT_NE(out.find("drawn triangles"), std::string::npos) << out;
    EXPECT_NE(out.find("memory budget of 10.0 kB"), std::string::npos) << out;
    EXPECT_NE(out.find("--memory-budget-mb"), std::string::npos) << out;
    EXPECT_TRUE(dir.list().empty());  // no image, no timings
    // The same scene within a budget renders.
    EXPECT_EQ(test::runSpecula("render " + scene + " --out " + dir.file("a.png") +
                                   " --width 32 --height 24 --memory-budget-mb 100 --quiet",
                               &out),
              0)
        << out;
    EXPECT_NE(test::runSpecula("render " + scene + " --out " + dir.file("b.png") + " --memory-budget-mb -3", &out), 0);
    EXPECT_NE(out.find("--memory-budget-mb"), std::string::npos) << out;
}

// Accelerators reuse an idle Embree device (core/accel/embree_devices.h):
// each still reports its own bytes, exactly what it reports on a new device.
TEST(Memory, AReusedEmbreeDeviceCountsOnlyItsAcceleratorsBytes) {
    auto prepared = [](int n) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(test::geodeOf(grid(n).get()));
        RenderSettings rs;
        rs.accel = AccelKind::Embree;
        return prepareSceneGraph(root.get(), "grid", rs);
    };
    PreparedScene small = prepared(8);
    const uint64_t alone = small.accel->memoryBytes();
    // Embree's own allocations beyond the tables it is given (as above).
    EXPECT_GT(alone, small.scene.positions.size() * 12 + small.scene.triangles.size() * (16 + 16));
    {
        // A second accelerator while the first lives gets a device of its own.
        const uint64_t created = embreeDevicesCreated();
        PreparedScene large = prepared(64);
        EXPECT_EQ(embreeDevicesCreated(), created + 1);
        EXPECT_GT(large.accel->memoryBytes(), alone);
        EXPECT_EQ(small.accel->memoryBytes(), alone) << "the first counts nothing of the second's build";
    }
    small.accel.reset();
    // The large scene's device is idle now: the next accelerator takes it,
    // and counts from zero, not from what the large scene allocated there.
    const uint64_t created = embreeDevicesCreated();
    PreparedScene again = prepared(8);
    EXPECT_EQ(embreeDevicesCreated(), created) << "the idle device is reused";
    EXPECT_EQ(again.accel->memoryBytes(), alone);
    PreparedScene third = prepared(8);
    EXPECT_EQ(embreeDevicesCreated(), created + 1);
    EXPECT_EQ(third.accel->memoryBytes(), alone);
    again.accel.reset();
    EXPECT_EQ(third.accel->memoryBytes(), alone);
}

}  // namespace
}  // namespace specula
