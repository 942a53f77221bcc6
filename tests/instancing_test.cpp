// Instancing (docs/rendering-model.md, "Instances"): geometry shared by
// several node paths, traced through Embree instances, gives the image of the
// same scene with its shared nodes deep-copied (flattened), bit for bit; the
// inspector and the object ids name each instance's own path.
#include "core/scene/instancing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <osg/MatrixTransform>
#include <osg/Texture2D>

#include "core/inspect/inspect.h"
#include "core/render/renderer.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// A textured sphere (its own uvs) in a geode: the shared mesh.
osg::ref_ptr<osg::Geode> texturedSphere() {
    osg::ref_ptr<osg::Geometry> g = test::makeSphere({0, 0, 0}, 1.f, 16, 10);
    const auto* v = static_cast<const osg::Vec3Array*>(g->getVertexArray());
    auto* uv = new osg::Vec2Array;
    for (const osg::Vec3& p : *v)
        uv->push_back({float(std::atan2(p.y(), p.x()) / 6.2831853 + 0.5),
                       float(std::acos(std::fmax(-1.f, std::fmin(1.f, p.z()))) / 3.1415927)});
    g->setTexCoordArray(0, uv, osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "ball");
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(8, 8, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            unsigned char* p = img->data(x, y);
            const bool on = (x + y) % 2 == 0;
            p[0] = on ? 230 : 40;
            p[1] = on ? 200 : 90;
            p[2] = on ? 60 : 180;
            p[3] = 255;
        }
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img.get());
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    geode->getOrCreateStateSet()->setTextureAttributeAndModes(0, tex.get(), osg::StateAttribute::ON);
    return geode;
}

/// The transform of copy i of the 3 x 3 grid: x = 3 (i % 3 - 1), z = 3 (i / 3 - 1),
/// some scaled non-uniformly, copy 4 mirrored (negative determinant), copy 8 glass.
osg::Matrixd copyMatrix(int i) {
    const osg::Matrixd at = osg::Matrixd::translate(3.0 * (i % 3 - 1), 0.0, 3.0 * (i / 3 - 1));
    switch (i) {
        case 1:
            return osg::Matrixd::scale(1.4, 0.6, 0.8) * at;
        case 3:
            return osg::Matrixd::rotate(0.7, osg::Vec3d(0.3, 1, 0.2)) * osg::Matrixd::scale(0.5, 1.2, 1.0) * at;
        case 4:
            return osg::Matrixd::scale(-1.0, 1.0, 1.0) * osg::Matrixd::rotate(0.4, osg::Vec3d(0, 0, 1)) * at;
        default:
            return osg::Matrixd::rotate(0.3 * i, osg::Vec3d(0, 0, 1)) * at;
    }
}

/// Nine copies of one textured sphere ("copy0" .. "copy8"), a mirror behind
/// them, a floor, one light; `outer` wraps it all (scale and distance tests).
osg::ref_ptr<osg::Node> instancedScene(const osg::Matrixd& outer = osg::Matrixd()) {
    osg::ref_ptr<osg::MatrixTransform> root = new osg::MatrixTransform(outer);
    root->setName("root");
    osg::ref_ptr<osg::Geode> ball = texturedSphere();
    for (int i = 0; i < 9; ++i) {
        osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(copyMatrix(i));
        t->setName("copy" + std::to_string(i));
        t->addChild(ball.get());
        if (i == 8) t->addDescription("Photorealism: Material.refractiveIndex 1.5");
        root->addChild(t.get());
    }
    osg::ref_ptr<osg::Geode> mirror =
        test::geodeOf(test::makeQuad4({-6, 4, -5}, {6, 4, -5}, {6, 4, 5}, {-6, 4, 5}, {0, -1, 0}).get(), "mirror");
    mirror->addDescription("Photorealism: Material.reflectiveColor 0.6 0.6 0.6");
    root->addChild(mirror.get());
    root->addChild(test::geodeOf(test::makeQuad(-8, -8, 8, 8, -5).get(), "floor"));
    root->addChild(test::makeLight(0, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                   root->getOrCreateStateSet())
                       .get());
    return root;
}

/// Looking at the grid from -y, through `outer` (world coordinates).
RenderSettings settingsFor(AccelKind accel, const osg::Matrixd& outer = osg::Matrixd()) {
    RenderSettings s;
    const osg::Vec3d eye = osg::Vec3d(0, -14, 1) * outer, center = osg::Vec3d(0, 0, 0) * outer;
    s.camera.eye = Vec3d(eye.x(), eye.y(), eye.z());
    s.camera.center = Vec3d(center.x(), center.y(), center.z());
    s.camera.up = Vec3(0, 0, 1);
    s.width = 96;
    s.height = 72;
    s.threads = 2;
    s.depth = 4;
    s.accel = accel;
    s.mip = MipMode::Trilinear;
    return s;
}

/// Pixels that are not the background.
int covered(const Image& img) {
    int n = 0;
    for (const Vec3& p : img.pixels) n += p.x != 0.2f || p.y != 0.2f || p.z != 0.4f;
    return n;
}

void expectSameImage(osg::Node* instanced, const RenderSettings& s, const std::string& what) {
    osg::ref_ptr<osg::Node> flat = osg::clone(instanced, osg::CopyOp::DEEP_COPY_ALL);
    if (s.accel == AccelKind::Embree) {
        EXPECT_EQ(prepareSceneGraph(instanced, "instanced", s).scene.instances.size(), 9u) << what;
        EXPECT_TRUE(prepareSceneGraph(flat.get(), "deep copy", s).scene.instances.empty()) << what;
    }
    const Image a = test::renderGraph(instanced, s), b = test::renderGraph(flat.get(), s);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    int differ = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        differ += a.pixels[i].x != b.pixels[i].x || a.pixels[i].y != b.pixels[i].y || a.pixels[i].z != b.pixels[i].z;
    EXPECT_EQ(differ, 0) << what << ": pixels that differ from the deep-copied scene's";
    EXPECT_TRUE(toRGB8(a) == toRGB8(b)) << what;
    EXPECT_GT(covered(a), int(a.pixels.size() * 3 / 4)) << what << ": the scene should fill the view";
}

}  // namespace

TEST(Instancing, SharedGeometryBecomesPrototypeAndInstances) {
    osg::ref_ptr<osg::Node> root = instancedScene();
    RenderSettings s = settingsFor(AccelKind::Embree);
    PreparedScene ps = prepareSceneGraph(root.get(), "instanced", s);
    EXPECT_EQ(ps.scene.prototypes.size(), 1u);
    ASSERT_EQ(ps.scene.instances.size(), 9u);
    // The mirror and the floor, reached once, stay flattened.
    EXPECT_EQ(ps.scene.triangleCount(), 4u);
    // The glass copy: the same prototype under its own material.
    EXPECT_GT(ps.scene.materials[ps.scene.instances[8].material].refractiveIndex, 0.f);
    EXPECT_EQ(ps.scene.materials[ps.scene.instances[0].material].refractiveIndex, 0.f);
    s.instancing = InstancingMode::Off;
    PreparedScene off = prepareSceneGraph(root.get(), "flattened", s);
    EXPECT_TRUE(off.scene.instances.empty());
    EXPECT_EQ(off.scene.triangleCount(), 4u + 9u * ps.scene.protoTriangles.size());
}

TEST(Instancing, EmbreeRendersTheDeepCopiedImage) {
    osg::ref_ptr<osg::Node> root = instancedScene();
    expectSameImage(root.get(), settingsFor(AccelKind::Embree), "embree");
}

TEST(Instancing, OsgAcceleratorsRenderTheirFlattenedImage) {
    osg::ref_ptr<osg::Node> root = instancedScene();
    RenderSettings s = settingsFor(AccelKind::KdTree);
    s.width = 48;
    s.height = 36;
    expectSameImage(root.get(), s, "kdtree");
    s.accel = AccelKind::None;
    expectSameImage(root.get(), s, "plain");
}

TEST(Instancing, FarFromTheOriginAndAtExtremeScalesStaysTheFlattenedImage) {
    for (double scale : {1e-4, 1e6}) {
        const osg::Matrixd outer = osg::Matrixd::scale(scale, scale, scale) * osg::Matrixd::translate(3e6, -2e6, 1e6);
        RenderSettings s = settingsFor(AccelKind::Embree, outer);
        s.width = 64;
        s.height = 48;
        osg::ref_ptr<osg::Node> root = instancedScene(outer);
        expectSameImage(root.get(), s, "scale " + std::to_string(scale) + " at (3e6, -2e6, 1e6)");
    }
}

TEST(Instancing, InspectorAndObjectIdsNameTheInstancesPath) {
    osg::ref_ptr<osg::Node> root = instancedScene();
    RenderSettings s = settingsFor(AccelKind::Embree);
    // Looking at copy 6 (x = -3, z = 3) head on from -y.
    s.camera.eye = Vec3d(-3, -12, 3);
    s.camera.center = Vec3d(-3, 0, 3);
    s.camera.up = Vec3(0, 0, 1);
    s.camera.fovyDeg = 10;
    PreparedScene ps = prepareSceneGraph(root.get(), "instanced", s);
    ASSERT_EQ(ps.scene.instances.size(), 9u);
    RayTree tree = inspectPixel(ps.scene, *ps.accel, s, s.width / 2, s.height / 2);
    ASSERT_TRUE(tree.root().hit.has_value());
    const ObjectRef& o = tree.root().hit->object;
    const std::vector<std::string> names = o.names;
    EXPECT_NE(std::find(names.begin(), names.end(), "copy6"), names.end()) << o.path;
    for (int i = 0; i < 9; ++i)
        if (i != 6) EXPECT_EQ(std::find(names.begin(), names.end(), "copy" + std::to_string(i)), names.end()) << o.path;
    EXPECT_EQ(ps.scene.drawables[o.drawable].instance, 6u);
    // The primary hit's object id: the instance's own drawable record.
    Tracer tracer(ps.scene, *ps.accel, s);
    RayCounts counts;
    int32_t object = -1;
    tracer.traceSample(tracer.primaryRay(s.width / 2, s.height / 2), RayCone{0.f, 0.f}, counts, object);
    EXPECT_EQ(object, int32_t(o.drawable));
    EXPECT_EQ(ps.scene.drawables[size_t(object)].pathString(), o.path);
}

namespace {

/// Every primary ray of `s` through the packet and the single-ray kernels:
/// the same answers to the bit (refined hits are a function of the triangle
/// and the ray alone). `ties`: the scene holds coincident triangles, where
/// the kernels may each take another at the same distance (only the hit and
/// its t are compared). Returns the hits on instances.
int expectPacketsAnswerAsSingleRays(const PreparedScene& ps, const RenderSettings& s, const std::string& what,
                                    bool ties = false) {
    Tracer tracer(ps.scene, *ps.accel, s);
    int onInstances = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x0 = 0; x0 < s.width; x0 += Accelerator::kPacket) {
            Ray rays[Accelerator::kPacket];
            Hit packet[Accelerator::kPacket];
            bool found[Accelerator::kPacket];
            const int n = std::min(Accelerator::kPacket, s.width - x0);
            for (int i = 0; i < n; ++i) rays[i] = tracer.primaryRay(x0 + i, y);
            ps.accel->intersectPacket(rays, packet, found, n);
            for (int i = 0; i < n; ++i) {
                Hit single;
                const bool hit = ps.accel->intersect(rays[i], single);
                EXPECT_EQ(hit, found[i]) << what << " " << x0 + i << "," << y;
                if (!hit || !found[i]) continue;
                onInstances += single.instance != Hit::kNone;
                EXPECT_EQ(single.t, packet[i].t) << what;
                if (ties) continue;
                EXPECT_EQ(single.instance, packet[i].instance) << what;
                EXPECT_EQ(single.prim, packet[i].prim) << what;
                EXPECT_EQ(single.u, packet[i].u) << what;
                EXPECT_EQ(single.v, packet[i].v) << what;
            }
        }
    return onInstances;
}

}  // namespace

TEST(Instancing, PacketsAnswerAsSingleRays) {
    osg::ref_ptr<osg::Node> root = instancedScene();
    RenderSettings s = settingsFor(AccelKind::Embree);
    PreparedScene ps = prepareSceneGraph(root.get(), "instanced", s);
    EXPECT_GT(expectPacketsAnswerAsSingleRays(ps, s, "instanced"), s.width * s.height / 4);
}

TEST(Instancing, CullingRulesCullWhatTheyCullOnTheDeepCopies) {
    // The back-facing rule reads each instance's scene-frame normal, the
    // threshold its distance to the light: the same shadow rays are culled
    // as on the deep copies, and the image stays theirs.
    osg::ref_ptr<osg::Node> root = instancedScene();
    // A second light, attenuated with distance: the far copies fall below the threshold.
    osg::ref_ptr<osg::LightSource> near =
        test::makeLight(1, {-2, -4, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet());
    near->getLight()->setQuadraticAttenuation(0.1f);
    root->asGroup()->addChild(near.get());
    RenderSettings s = settingsFor(AccelKind::Embree);
    s.cullThreshold = 0.1f;
    osg::ref_ptr<osg::Node> flat = osg::clone(root.get(), osg::CopyOp::DEEP_COPY_ALL);
    RayCounts a, b;
    const Image ia = test::renderGraph(root.get(), s, &a), ib = test::renderGraph(flat.get(), s, &b);
    EXPECT_TRUE(toRGB8(ia) == toRGB8(ib));
    EXPECT_GT(a.culledBackFacing, 0u);
    EXPECT_GT(a.culledThreshold, 0u) << "shadow rays " << a.shadow << ", culled back-facing " << a.culledBackFacing;
    EXPECT_EQ(a.culledBackFacing, b.culledBackFacing);
    EXPECT_EQ(a.culledThreshold, b.culledThreshold);
    EXPECT_EQ(a.shadow, b.shadow);
}

TEST(Instancing, CopiesEmbreeCannotInvertInFloatAreFlattened) {
    // Embree inverts an instance's matrix in float and traces the ray it
    // makes in the prototype's frame, asserting (in Debian's build) that it
    // is one it can traverse: a singular copy gave NaN rays, a copy shrunk
    // 1e-30 rays beyond its 1.8e18, a copy grown 1e30 in every axis a
    // determinant past float's range. Such copies are traced flattened, the
    // rest stay instances, and the image is the deep copy's.
    struct Case {
        osg::Vec3d scale;
        const char* what;
    };
    for (const Case& c : {Case{{0, 1, 1}, "singular (x scale 0)"}, Case{{1e-30, 1, 1}, "x shrunk 1e-30"},
                          Case{{1e-13, 1e-13, 1e-13}, "shrunk 1e-13"}, Case{{1e30, 1e30, 1e30}, "grown 1e30"}}) {
        osg::ref_ptr<osg::Node> root = instancedScene();
        auto* copy2 = dynamic_cast<osg::MatrixTransform*>(root->asGroup()->getChild(2));
        ASSERT_TRUE(copy2 && copy2->getName() == "copy2");
        copy2->setMatrix(osg::Matrixd::scale(c.scale) * copyMatrix(2));
        RenderSettings s = settingsFor(AccelKind::Embree);
        s.width = 48;
        s.height = 36;
        PreparedScene ps = prepareSceneGraph(root.get(), c.what, s);
        EXPECT_EQ(ps.scene.instances.size(), 8u) << c.what;
        osg::ref_ptr<osg::Node> flat = osg::clone(root.get(), osg::CopyOp::DEEP_COPY_ALL);
        const Image a = test::renderGraph(root.get(), s), b = test::renderGraph(flat.get(), s);
        EXPECT_TRUE(toRGB8(a) == toRGB8(b)) << c.what;
        // The packet and single-ray kernels meet every copy, the odd one too
        // (a copy flattened in x is coincident triangles: the sphere's two
        // halves on one plane).
        EXPECT_GT(expectPacketsAnswerAsSingleRays(ps, s, c.what, c.scale.x() <= 1e-30), 0) << c.what;
    }
}

TEST(Instancing, ARayWhoseFrameInACopyLeavesEmbreesRangeIsAMiss) {
    // A copy shrunk 1e-6 stays an instance: its reach is 1e6, so a world
    // ray from 1e13 away would start 1e19 away in its frame, beyond the
    // 1.844e18 Embree asserts. The accelerator answers such a ray
    // as a miss, single or in a packet, shadow or not; nearer rays trace.
    osg::ref_ptr<osg::Node> root = instancedScene();
    auto* copy2 = dynamic_cast<osg::MatrixTransform*>(root->asGroup()->getChild(2));
    ASSERT_TRUE(copy2 && copy2->getName() == "copy2");
    copy2->setMatrix(osg::Matrixd::scale(1e-6, 1e-6, 1e-6) * copyMatrix(2));
    RenderSettings s = settingsFor(AccelKind::Embree);
    PreparedScene ps = prepareSceneGraph(root.get(), "shrunk 1e-6", s);
    ASSERT_EQ(ps.scene.instances.size(), 9u);
    for (float from : {-1e3f, -1e13f}) {
        Ray rays[Accelerator::kPacket];
        for (int i = 0; i < Accelerator::kPacket; ++i) {
            // Through the shrunk copy's centre (3, 0, -3) and copy 4's; the mirror behind both.
            rays[i].origin = i % 2 ? Vec3(3.f, from, -3.f) : Vec3(0.f, from, 0.f);
            rays[i].dir = Vec3(0, 1, 0);
        }
        Hit hits[Accelerator::kPacket], single;
        bool found[Accelerator::kPacket], active[Accelerator::kPacket], blocked[Accelerator::kPacket];
        std::fill(active, active + Accelerator::kPacket, true);
        ps.accel->intersectPacket(rays, hits, found, Accelerator::kPacket);
        ps.accel->occludedPacket(rays, active, blocked, Accelerator::kPacket, nullptr);
        const bool near = from > -1e4f;
        for (int i = 0; i < Accelerator::kPacket; ++i) {
            EXPECT_EQ(found[i], near) << from << " lane " << i;
            EXPECT_EQ(blocked[i], near) << from << " lane " << i;
            EXPECT_EQ(ps.accel->intersect(rays[i], single), near) << from << " lane " << i;
            EXPECT_EQ(ps.accel->occluded(rays[i]), near) << from << " lane " << i;
        }
    }
}
