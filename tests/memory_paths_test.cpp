// What an instance costs beyond Embree's own: the drawable records and their
// node paths (one trie shared by the scene and its copies, counted in
// geometry_bytes), and the prototype arrays the Embree accelerator reads
// from the scene instead of copying (docs/performance.md, "Memory per unique
// triangle against Embree's own").
#include <gtest/gtest.h>

#include <osg/Geode>
#include <osg/Geometry>
#include <osg/MatrixTransform>
#include <string>
#include <type_traits>
#include <vector>

#include "core/render/memory.h"
#include "core/render/renderer.h"
#include "core/scene/graph_checks.h"
#include "core/scene/instancing.h"
#include "core/scene/scene_graph_map.h"
#include "test_util.h"

namespace specula {
namespace {

/// An n x n grid of quads (2 n^2 triangles) in two primitive sets: the
/// first row of quads, then the rest.
osg::ref_ptr<osg::Geometry> grid(int n) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* nrm = new osg::Vec3Array;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            v->push_back({float(i) / float(n) - 0.5f, float(j) / float(n) - 0.5f, 0.f});
            nrm->push_back({0, 0, 1});
        }
    auto* first = new osg::DrawElementsUInt(GL_TRIANGLES);
    auto* rest = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const unsigned a = unsigned(j * (n + 1) + i), b = a + 1, c = a + unsigned(n) + 2, d = a + unsigned(n) + 1;
            for (unsigned k : {a, b, c, a, c, d}) (j == 0 ? first : rest)->push_back(k);
        }
    g->setVertexArray(v);
    g->setNormalArray(nrm, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(first);
    g->addPrimitiveSet(rest);
    return g;
}

/// `copies` translated copies of one grid under transforms named "copy<k>".
osg::ref_ptr<osg::Group> copiesOf(int copies, int n = 8) {
    osg::ref_ptr<osg::Geode> mesh = test::geodeOf(grid(n).get(), "mesh");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("copies");
    for (int k = 0; k < copies; ++k) {
        osg::ref_ptr<osg::MatrixTransform> mt =
            new osg::MatrixTransform(osg::Matrix::translate(float(k % 32) * 2, float(k / 32) * 2, 0));
        mt->setName("copy" + std::to_string(k));
        mt->addChild(mesh.get());
        root->addChild(mt);
    }
    return root;
}

PreparedScene prepare(osg::Node* root, InstancingMode mode = InstancingMode::Auto) {
    RenderSettings rs;
    rs.accel = AccelKind::Embree;
    rs.threads = 2;
    rs.instancing = mode;
    return prepareSceneGraph(root, "paths", rs);
}

uint64_t pathCharacters(int from, int to) {  // the names "copy<from>" .. "copy<to - 1>"
    uint64_t n = 0;
    for (int k = from; k < to; ++k) n += ("copy" + std::to_string(k)).size();
    return n;
}

TEST(Memory, DrawableRecordsAndTheirPathsAreCounted) {
    osg::ref_ptr<osg::Group> small = copiesOf(64), large = copiesOf(1024);
    PreparedScene a = prepare(small.get()), b = prepare(large.get());
    ASSERT_EQ(a.scene.instances.size(), 64u);
    ASSERT_EQ(b.scene.instances.size(), 1024u);
    ASSERT_TRUE(b.scene.nodePaths);
    // A copy's record, and in the path table its three new entries (its
    // transform, the shared Geode and Geometry below it: 8 bytes each) and
    // its transform's name once (its characters and where it ends).
    const uint64_t recordsA = sceneDrawableBytes(a.scene), recordsB = sceneDrawableBytes(b.scene);
    EXPECT_EQ(recordsB - recordsA,
              960 * (sizeof(DrawableRecord) + 3 * 8 + sizeof(uint32_t)) + pathCharacters(64, 1024));
    EXPECT_EQ(recordsB, b.scene.drawables.size() * sizeof(DrawableRecord) + b.scene.nodePaths->bytes());
    // In geometry_bytes, so in the timings' memory object and its total.
    const MemoryUsage ma = measureMemory(a.scene, *a.accel, 0), mb = measureMemory(b.scene, *b.accel, 0);
    EXPECT_EQ(mb.geometryBytes - ma.geometryBytes,
              960 * (sizeof(InstanceRecord) + sizeof(AffineMatrix)) + (recordsB - recordsA));
    EXPECT_LE(sizeof(DrawableRecord), 40u);
    EXPECT_EQ(b.scene.drawables.capacity(), b.scene.drawables.size()) << "no spare capacity";
}

TEST(Memory, SceneCopiesShareThePathStorage) {
    osg::ref_ptr<osg::Group> root = copiesOf(20);
    PreparedScene ps = prepare(root.get());
    // A record is plain numbers: copying one allocates nothing.
    EXPECT_TRUE(std::is_trivially_copyable_v<DrawableRecord>);
    const RenderScene copy = ps.scene;
    ASSERT_TRUE(copy.nodePaths);
    EXPECT_EQ(copy.nodePaths.get(), ps.scene.nodePaths.get()) << "the copy holds the same table";
    for (size_t d = 0; d < copy.drawables.size(); ++d) {
        EXPECT_EQ(copy.drawables[d].paths, ps.scene.nodePaths.get()) << "record " << d;
        EXPECT_EQ(copy.drawables[d].pathString(), ps.scene.drawables[d].pathString());
    }
    // The table outlives the scene it was made for while a copy holds it.
    RenderScene kept = ps.scene;
    ps = PreparedScene();
    EXPECT_EQ(kept.drawables[7].pathString(), "copies/copy7/mesh/[Geometry]");
}

TEST(Memory, PathsOfEveryCopyNameItsOwnTransform) {
    osg::ref_ptr<osg::Group> root = copiesOf(12);
    PreparedScene ps = prepare(root.get());
    ASSERT_EQ(ps.scene.instances.size(), 12u);
    ASSERT_EQ(ps.graph->drawables.size(), ps.scene.drawables.size());
    for (uint32_t i = 0; i < ps.scene.instances.size(); ++i) {
        const DrawableRecord& d = ps.scene.drawables[ps.scene.instances[i].drawable];
        EXPECT_EQ(d.pathNames(), (std::vector<std::string>{"copies", "copy" + std::to_string(i), "mesh", "[Geometry]"}))
            << "instance " << i;
    }
    // Every record as nodePathString names its OSG path, ends included.
    for (size_t d = 0; d < ps.scene.drawables.size(); ++d) {
        std::vector<uint32_t> ends;
        EXPECT_EQ(ps.scene.drawables[d].pathString(), nodePathString(ps.graph->drawables[d].nodePath, &ends));
        EXPECT_EQ(ps.scene.drawables[d].nameEnds(), ends);
    }
    const DrawableRecord& seventh = ps.scene.drawables[ps.scene.instances[6].drawable];
    EXPECT_EQ(seventh.pathString(), "copies/copy6/mesh/[Geometry]");
    EXPECT_EQ(seventh.nameEnds(), (std::vector<uint32_t>{6, 12, 17, 28}));
}

TEST(Memory, TheAcceleratorReadsTheScenesPrototypeArrays) {
    osg::ref_ptr<osg::Group> root = copiesOf(3, 32);  // 2048 triangles, 1089 vertices
    PreparedScene ps = prepare(root.get());
    ASSERT_EQ(ps.scene.prototypes.size(), 1u);
    const uint64_t protoBytes = ps.scene.protoPositions.size() * sizeof(Vec3d) +
                                ps.scene.protoTriangles.size() * sizeof(ps.scene.protoTriangles[0]);
    const uint64_t shared = ps.accel->memoryBytesBeside(ps.scene);
    // A scene with the same geometry but arrays of its own (as a new
    // extraction has): the accelerator's arrays are then not that scene's,
    // and its report beside it grows by exactly them. Beside its own scene
    // it holds no copy.
    RenderScene other = ps.scene;
    other.protoPositions.mut();
    other.protoTriangles.mut();
    ASSERT_TRUE(sameGeometry(ps.scene, other));
    EXPECT_EQ(ps.accel->memoryBytesBeside(other), shared + protoBytes);
    EXPECT_EQ(ps.accel->memoryBytes(), shared);
    // Shared, and never changed under it: a change to the scene copies the
    // array first, and the accelerator (which outlives the scene) still
    // traces what it was built over.
    std::vector<Ray> rays;
    for (int k = 0; k < 3; ++k)
        for (float f : {-0.3f, 0.1f, 0.45f}) rays.push_back({{float(k) * 2 + f, f, 5}, {0, 0, -1}});
    std::vector<Hit> before;
    for (const Ray& r : rays) {
        Hit h;
        ASSERT_TRUE(ps.accel->intersect(r, h));
        before.push_back(h);
    }
    ps.scene.protoPositions.mut()[0] = {100, 100, 100};
    ps.scene = RenderScene();
    for (size_t k = 0; k < rays.size(); ++k) {
        Hit h;
        ASSERT_TRUE(ps.accel->intersect(rays[k], h));
        EXPECT_EQ(h.prim, before[k].prim);
        EXPECT_EQ(h.instance, before[k].instance);
        EXPECT_EQ(h.t, before[k].t);
        EXPECT_EQ(h.u, before[k].u);
        EXPECT_EQ(h.v, before[k].v);
    }
}

TEST(Memory, RefiningFlatHitsKeepsNoSecondIndexCopy) {
    // One copy: flattened. Refining its hits (instancing on) reads the index
    // buffer Embree reads, so the accelerator is no bigger than without
    // refinement (instancing off), where a copy of the indices took 12
    // bytes a triangle more. Embree's own bytes may differ by a little.
    osg::ref_ptr<osg::Group> root = copiesOf(1, 64);  // 8192 triangles
    PreparedScene on = prepare(root.get()), off = prepare(root.get(), InstancingMode::Off);
    ASSERT_TRUE(on.scene.instances.empty());
    ASSERT_TRUE(on.scene.instancing);
    const double tris = double(on.scene.triangleCount());
    ASSERT_EQ(tris, 8192.0);
    EXPECT_NEAR(double(on.accel->memoryBytes()), double(off.accel->memoryBytes()), 4.0 * tris);
    // And the refined hits are those of the flattened triangles.
    for (float x : {-0.31f, 0.02f, 0.27f}) {
        Hit a, b;
        const Ray r{{x, x * 0.5f, 3}, {0.01f, 0, -1}};
        ASSERT_TRUE(on.accel->intersect(r, a));
        ASSERT_TRUE(off.accel->intersect(r, b));
        EXPECT_EQ(a.prim, b.prim);
        EXPECT_NEAR(a.t, b.t, 1e-5f);
    }
}

TEST(Memory, InstancedTrianglesKeepTheirPrimitiveSetAndIndex) {
    // No record per prototype triangle: set and index come from the runs
    // and the ordinal, as the flattened triangle's record has them.
    osg::ref_ptr<osg::Group> root = copiesOf(2);
    PreparedScene inst = prepare(root.get()), flat = prepare(root.get(), InstancingMode::Off);
    ASSERT_EQ(inst.scene.instances.size(), 2u);
    ASSERT_EQ(inst.scene.protoSetRuns.size(), 2u) << "one run per primitive set";
    const uint32_t count = inst.scene.prototypes[0].triangleCount;
    for (uint32_t i = 0; i < 2; ++i) {
        const DrawableRecord& fd = flat.scene.drawables[i];
        ASSERT_EQ(fd.triangleCount, count);
        for (uint32_t t = 0; t < count; ++t) {
            const TriangleSource a = hitSource(inst.scene, t, i), b = flat.scene.triangleSource[fd.firstTriangle + t];
            EXPECT_EQ(a.primitiveSet, b.primitiveSet) << "instance " << i << " triangle " << t;
            EXPECT_EQ(a.primitiveIndex, b.primitiveIndex) << "instance " << i << " triangle " << t;
            EXPECT_EQ(inst.scene.drawables[a.drawable].pathString(), fd.pathString());
        }
    }
}

}  // namespace
}  // namespace specula
