// A moved transform over instances (core/scene/instance_moves.h): the cheap
// update of the render scene equals a full re-extraction of the edited graph,
// and an Embree BVH made for it with withMovedInstances builds a top level
// alone (the engine's own count) and renders the bytes of a BVH built afresh;
// where more than instances would move, the update refuses.
#include "core/scene/instance_moves.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <osg/MatrixTransform>
#include <thread>

#include "core/accel/accelerator.h"
#include "core/render/renderer.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// Six copies of one sphere ("copy0" .. "copy5") over a floor, one of them
/// a mirror, one glass, a light; plus a single-path box under "single".
struct Scene {
    osg::ref_ptr<osg::Group> root;
    osg::ref_ptr<osg::MatrixTransform> copy[6], single, lamp;
};

Scene makeScene() {
    Scene s;
    s.root = new osg::Group;
    s.root->setName("root");
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 1.f, 14, 9).get(), "ball");
    for (int i = 0; i < 6; ++i) {
        s.copy[i] = new osg::MatrixTransform(osg::Matrixd::rotate(0.4 * i, osg::Vec3d(0, 0, 1)) *
                                             osg::Matrixd::translate(3.0 * (i % 3 - 1), 0.0, 3.0 * (i / 3) - 1.5));
        s.copy[i]->setName("copy" + std::to_string(i));
        s.copy[i]->addChild(ball.get());
        if (i == 2) s.copy[i]->addDescription("Photorealism: Material.reflectiveColor 0.7 0.7 0.7");
        if (i == 4) s.copy[i]->addDescription("Photorealism: Material.refractiveIndex 1.5");
        s.root->addChild(s.copy[i].get());
    }
    s.single = new osg::MatrixTransform(osg::Matrixd::translate(0, -2, -2.5));
    s.single->setName("single");
    s.single->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "tile").get());
    s.root->addChild(s.single.get());
    s.root->addChild(test::geodeOf(test::makeQuad(-8, -8, 8, 8, -3).get(), "floor").get());
    s.lamp = new osg::MatrixTransform;
    s.lamp->setName("lamp");
    s.lamp->addChild(test::makeLight(1, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                     s.root->getOrCreateStateSet())
                         .get());
    s.root->addChild(s.lamp.get());
    return s;
}

RenderSettings settingsFor(bool camera) {
    RenderSettings s;
    if (camera) {
        s.camera.eye = Vec3d(0, -16, 2);
        s.camera.center = Vec3d(0, 0, 0);
        s.camera.up = Vec3(0, 0, 1);
    }
    s.width = 80;
    s.height = 60;
    s.threads = 2;
    s.depth = 4;
    s.accel = AccelKind::Embree;
    return s;
}

RenderScene extract(osg::Node* root, const ExtractOptions& o, SceneGraphBinding* g) {
    std::vector<std::string> warnings;
    return extractScene(root, "moves", o, warnings, g);
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Every field a moved transform can change, and the arrays around them.
void expectSameScene(const RenderScene& a, const RenderScene& b, const std::string& what) {
    ASSERT_EQ(a.instances.size(), b.instances.size()) << what;
    for (size_t i = 0; i < a.instances.size(); ++i) {
        const InstanceRecord &x = a.instances[i], &y = b.instances[i];
        EXPECT_EQ(std::memcmp(a.instanceMatrix(uint32_t(i)), b.instanceMatrix(uint32_t(i)), sizeof(AffineMatrix)), 0)
            << what << ": instance " << i;
        EXPECT_EQ(std::memcmp(x.inverse, y.inverse, sizeof x.inverse), 0) << what << ": inverse " << i;
        EXPECT_EQ(x.prototype, y.prototype) << what;
        EXPECT_EQ(x.drawable, y.drawable) << what;
        EXPECT_EQ(x.material, y.material) << what;
        EXPECT_TRUE(x.color == y.color) << what;
    }
    EXPECT_TRUE(sameBytes(a.positions, b.positions)) << what;
    EXPECT_TRUE(sameBytes(a.normals, b.normals)) << what;
    EXPECT_TRUE(sameBytes(a.triangles, b.triangles)) << what;
    EXPECT_TRUE(sameBytes(a.protoPositions.get(), b.protoPositions.get())) << what;
    EXPECT_TRUE(sameBytes(a.protoTriangles.get(), b.protoTriangles.get())) << what;
    EXPECT_EQ(a.prototypes.size(), b.prototypes.size()) << what;
    EXPECT_EQ(a.materials.size(), b.materials.size()) << what;
    EXPECT_EQ(a.drawables.size(), b.drawables.size()) << what;
    EXPECT_TRUE(a.origin == b.origin) << what;
    EXPECT_TRUE(a.boundCenter == b.boundCenter) << what;
    EXPECT_EQ(a.boundRadius, b.boundRadius) << what;
    EXPECT_TRUE(a.camera.eye == b.camera.eye && a.camera.center == b.camera.center && a.camera.up == b.camera.up &&
                a.camera.fovyDeg == b.camera.fovyDeg)
        << what << ": camera";
    ASSERT_EQ(a.lights.size(), b.lights.size()) << what;
    for (size_t i = 0; i < a.lights.size(); ++i) {
        EXPECT_TRUE(a.lights[i].position == b.lights[i].position) << what << ": light " << i;
        EXPECT_TRUE(a.lights[i].direction == b.lights[i].direction) << what << ": light " << i;
        EXPECT_EQ(a.lights[i].headlight, b.lights[i].headlight) << what;
    }
    EXPECT_TRUE(sameGeometry(a, b)) << what;
}

Image render(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s) {
    Tracer tracer(scene, accel, s);
    ThreadPool pool(s.threads);
    Image img(s.width, s.height);
    RayCounts rc;
    renderImage(tracer, pool, s.tileSize, img, rc, RenderControl{});
    return img;
}

bool sameImage(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && sameBytes(a.pixels, b.pixels);
}

}  // namespace

TEST(InstanceMoves, AMovedCopyEqualsAFullReextractionAndItsTopLevelRendersTheFreshBytes) {
    // With the camera given, and with OSG's home camera (which follows the
    // bound, and the headlight with it): copy 0 is a corner of the bound.
    for (bool camera : {true, false}) {
        const std::string what = camera ? "given camera" : "home camera";
        Scene sc = makeScene();
        const RenderSettings s = settingsFor(camera);
        const ExtractOptions o = extractOptionsFor(s);
        ASSERT_TRUE(o.instancing);
        SceneGraphBinding g;
        const RenderScene before = extract(sc.root.get(), o, &g);
        ASSERT_EQ(before.instances.size(), 6u);
        const std::unique_ptr<Accelerator> built = createAccelerator(AccelKind::Embree, before);
        // One bottom level per prototype and one for the flat geometry, one top level.
        EXPECT_EQ(built->buildCounts().bottomLevel, uint32_t(before.prototypes.size()) + 1) << what;
        EXPECT_EQ(built->buildCounts().topLevel, 1u) << what;
        const Image imageBefore = render(before, *built, s);

        sc.copy[0]->setMatrix(sc.copy[0]->getMatrix() * osg::Matrixd::rotate(0.3, osg::Vec3d(1, 0, 0)) *
                              osg::Matrixd::translate(-9.0, 0.5, -0.7));
        RenderScene moved;
        std::string why;
        ASSERT_TRUE(moveInstances(before, g, *sc.copy[0], o, moved, why)) << what << ": " << why;
        SceneGraphBinding g2;
        const RenderScene fresh = extract(sc.root.get(), o, &g2);
        if (!camera) EXPECT_FALSE(fresh.camera.eye == before.camera.eye) << "the home camera did not move";
        expectSameScene(moved, fresh, what);
        EXPECT_FALSE(sameGeometry(moved, before)) << what;
        EXPECT_TRUE(sameBottomLevels(moved, before)) << what;

        const std::unique_ptr<Accelerator> top = withMovedInstances(*built, moved);
        ASSERT_NE(top, nullptr) << what;
        EXPECT_EQ(top->buildCounts().bottomLevel, 0u) << what << ": a bottom level was rebuilt";
        EXPECT_EQ(top->buildCounts().topLevel, 1u) << what;
        const std::unique_ptr<Accelerator> rebuilt = createAccelerator(AccelKind::Embree, fresh);
        const Image imageMoved = render(moved, *top, s);
        EXPECT_TRUE(sameImage(imageMoved, render(fresh, *rebuilt, s))) << what << ": not the fresh BVH's bytes";
        EXPECT_FALSE(sameImage(imageMoved, imageBefore)) << what << ": the move changed nothing";
        // The BVH it was made from still traces the old instances.
        EXPECT_TRUE(sameImage(render(before, *built, s), imageBefore)) << what;
    }
}

TEST(InstanceMoves, WhereMoreThanInstancesMoveTheUpdateRefuses) {
    Scene sc = makeScene();
    const RenderSettings s = settingsFor(true);
    ExtractOptions o = extractOptionsFor(s);
    SceneGraphBinding g;
    const RenderScene before = extract(sc.root.get(), o, &g);
    RenderScene moved;
    std::string why;
    // The single-path tile is flattened; the lamp holds a light.
    sc.single->setMatrix(osg::Matrixd::translate(0.5, -2, -2.5));
    EXPECT_FALSE(moveInstances(before, g, *sc.single, o, moved, why));
    EXPECT_NE(why.find("flattened geometry"), std::string::npos) << why;
    sc.lamp->setMatrix(osg::Matrixd::translate(1, 0, 0));
    EXPECT_FALSE(moveInstances(before, g, *sc.lamp, o, moved, why));
    EXPECT_NE(why.find("LightSource"), std::string::npos) << why;
    EXPECT_TRUE(moved.instances.empty()) << "a refused update wrote its output";
    sc.lamp->setMatrix(osg::Matrixd());
    // A singular copy, or one Embree's float inverse cannot trace, is no
    // instance (extraction flattens it): the update refuses.
    const osg::Matrixd asExtracted = sc.copy[1]->getMatrix();
    for (const osg::Matrixd& m : {osg::Matrixd::scale(0, 1, 1), osg::Matrixd::scale(1e-12, 1e-12, 1e-12)}) {
        sc.copy[1]->setMatrix(m * asExtracted);
        EXPECT_FALSE(moveInstances(before, g, *sc.copy[1], o, moved, why));
        EXPECT_NE(why.find("singular or scaled beyond"), std::string::npos) << why;
        EXPECT_TRUE(moved.instances.empty()) << "a refused update wrote its output";
    }
    sc.copy[1]->setMatrix(asExtracted);
    sc.single->setMatrix(osg::Matrixd::translate(0, -2, -2.5));  // as extracted
    // Without instancing nothing is an instance.
    ExtractOptions flat = o;
    flat.instancing = false;
    SceneGraphBinding gf;
    const RenderScene flatScene = extract(sc.root.get(), flat, &gf);
    EXPECT_FALSE(moveInstances(flatScene, gf, *sc.copy[1], flat, moved, why));
    const std::unique_ptr<Accelerator> oneLevel = createAccelerator(AccelKind::Embree, flatScene);
    EXPECT_EQ(oneLevel->buildCounts().bottomLevel, 1u);
    EXPECT_EQ(oneLevel->buildCounts().topLevel, 0u);
    EXPECT_EQ(withMovedInstances(*oneLevel, flatScene), nullptr) << "a one-level BVH has no top level to rebuild";

    // With the tile's transform in instancedSubgraphs its geometry is an
    // instance, and the same image; then moving it is an instance move.
    ExtractOptions forced = o;
    forced.instancedSubgraphs.push_back(sc.single.get());
    SceneGraphBinding g2;
    const RenderScene inst = extract(sc.root.get(), forced, &g2);
    EXPECT_EQ(inst.instances.size(), before.instances.size() + 1);
    const std::unique_ptr<Accelerator> a = createAccelerator(AccelKind::Embree, before);
    const std::unique_ptr<Accelerator> b = createAccelerator(AccelKind::Embree, inst);
    EXPECT_TRUE(sameImage(render(before, *a, s), render(inst, *b, s))) << "instancing the subgraph changed the image";
    sc.single->setMatrix(osg::Matrixd::translate(1.0, -2, -2.5));
    ASSERT_TRUE(moveInstances(inst, g2, *sc.single, forced, moved, why)) << why;
    SceneGraphBinding g3;
    expectSameScene(moved, extract(sc.root.get(), forced, &g3), "forced");
    // A bottom level that differs (another prototype set) is no top-level-only build.
    EXPECT_EQ(withMovedInstances(*a, moved), nullptr);
    EXPECT_NE(withMovedInstances(*b, moved), nullptr);
}

// The workbench traces an old BVH on the render thread while the UI thread
// builds the next top levels over the same bottom levels (and drops
// earlier successors): the old one keeps giving its bytes throughout, and
// the last successor gives a fresh build's. In the TSan step's list.
TEST(ConcurrencyInstanceMoves, AnOldBvhTracesWhileTopLevelsOverItsBottomLevelsAreBuiltAndDropped) {
    Scene sc = makeScene();
    const RenderSettings s = settingsFor(true);
    const ExtractOptions o = extractOptionsFor(s);
    SceneGraphBinding g;
    const RenderScene before = extract(sc.root.get(), o, &g);
    const std::unique_ptr<Accelerator> built = createAccelerator(AccelKind::Embree, before);
    const Image imageBefore = render(before, *built, s);

    std::atomic<bool> stop{false};
    std::atomic<int> traced{0}, differed{0};
    std::thread tracer([&] {
        while (!stop.load() || traced.load() < 3) {
            if (!sameImage(render(before, *built, s), imageBefore)) ++differed;
            ++traced;
        }
    });
    std::unique_ptr<Accelerator> last;
    RenderScene moved;
    for (int k = 1; k <= 6; ++k) {
        // A drag of copy 0: each step's matrices are the graph's, the rest before's.
        sc.copy[0]->setMatrix(sc.copy[0]->getMatrix() * osg::Matrixd::translate(0.4, 0.0, 0.1));
        std::string why;
        ASSERT_TRUE(moveInstances(before, g, *sc.copy[0], o, moved, why)) << why;
        // Alternately from the first BVH and from the previous successor, which then goes.
        std::unique_ptr<Accelerator> next = withMovedInstances(k % 2 ? *built : (last ? *last : *built), moved);
        ASSERT_NE(next, nullptr);
        EXPECT_EQ(next->buildCounts().bottomLevel, 0u);
        last = std::move(next);
    }
    stop = true;
    tracer.join();
    EXPECT_GE(traced.load(), 3);
    EXPECT_EQ(differed.load(), 0) << "the old BVH changed while successors were built";
    SceneGraphBinding g2;
    const RenderScene fresh = extract(sc.root.get(), o, &g2);
    const std::unique_ptr<Accelerator> rebuilt = createAccelerator(AccelKind::Embree, fresh);
    EXPECT_TRUE(sameImage(render(moved, *last, s), render(fresh, *rebuilt, s)));
}
