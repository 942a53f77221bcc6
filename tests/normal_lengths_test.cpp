// GL lights with the normal as it is transformed (GL_NORMALIZE and
// GL_RESCALE_NORMAL off by default): a scaled transform or a file's non-unit
// or zero normals scale the diffuse and specular terms, and the tracer lights
// with the same length (docs/rendering-model.md, "Normal lengths"). Copies
// keep the length of their own transform, moved or not.
#include <gtest/gtest.h>

#include <cstring>
#include <osg/MatrixTransform>

#include "core/accel/accelerator.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "core/scene/instance_moves.h"
#include "tests/normal_length_cases.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

RenderSettings topView() {
    return test::viewDownZ(64, 48);
}

RenderScene extract(osg::Node* root, const RenderSettings& s, SceneGraphBinding* graph = nullptr) {
    std::vector<std::string> warnings;
    return extractScene(root, "normals", extractOptionsFor(s), warnings, graph);
}

}  // namespace

TEST(NormalLengths, TheQuadIsLitWithTheLengthGlLightsItsNormalWith) {
    // Headlight diffuse 0.8 on diffuse 1, ambient 0: the centre pixel is 0.8 * length.
    const RenderSettings s = topView();
    int checked = 0;
    for (const auto& c : test::normalLengthCases()) {
        osg::ref_ptr<osg::Node> root = c.make();
        const RenderScene scene = extract(root.get(), s);
        EXPECT_EQ(scene.features.scaledNormals, c.scaled) << c.name;
        const Image img = test::renderGraph(root.get(), s);
        const float expected = std::min(1.f, float(0.8 * c.length));
        EXPECT_NEAR(img.at(s.width / 2, s.height / 2).x, expected, 2e-3f) << c.name;
        ++checked;
    }
    EXPECT_GE(checked, 11);
}

TEST(NormalLengths, ScaledNormalsGiveGlsLengthOnEveryAccelerator) {
    // The length travels with the vertex data: the kd-tree and plain paths light the same.
    for (const char* name : {"normals of length 0.5", "unit normals scaled by 2", "zero normals"}) {
        for (const auto& c : test::normalLengthCases()) {
            if (c.name != name) continue;
            for (AccelKind a : {AccelKind::KdTree, AccelKind::None, AccelKind::Embree}) {
                osg::ref_ptr<osg::Node> root = c.make();
                RenderSettings s = topView();
                s.accel = a;
                const Image img = test::renderGraph(root.get(), s);
                // Off the quad's diagonal: OSG's intersector can miss a ray along the edge two triangles share.
                EXPECT_NEAR(img.at(s.width / 2 - 6, s.height / 2 - 4).x, float(0.8 * c.length), 2e-3f)
                    << c.name << ", " << toString(a);
            }
        }
    }
}

TEST(NormalLengths, InstancesLightAtTheLengthOfTheirOwnTransform) {
    // One sphere under three transforms: plain, rotated, and scaled by 2, which
    // GL lights at half the normal length. All three are instances; each hit
    // works out its copy's length as flattening does, so the image is the deep
    // copy's byte for byte.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 0.5f, 24, 16).get(), "ball");
    ball->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    osg::ref_ptr<osg::MatrixTransform> plain = new osg::MatrixTransform(osg::Matrixd::translate(-1.5, 0, 0));
    osg::ref_ptr<osg::MatrixTransform> turned =
        new osg::MatrixTransform(osg::Matrixd::rotate(0.7, osg::Vec3d(0, 0, 1)));
    osg::ref_ptr<osg::MatrixTransform> scaled =
        new osg::MatrixTransform(osg::Matrixd::scale(2, 2, 2) * osg::Matrixd::translate(1.5, 0, -1));
    for (auto* t : {plain.get(), turned.get(), scaled.get()}) {
        t->addChild(ball.get());
        root->addChild(t);
    }
    RenderSettings s = topView();
    s.width = 96;
    s.camera.eye = Vec3d{0, 0, 6};
    SceneGraphBinding g;
    const RenderScene scene = extract(root.get(), s, &g);
    EXPECT_EQ(scene.instances.size(), 3u);
    EXPECT_TRUE(scene.features.scaledNormals);
    const Image img = test::renderGraph(root.get(), s);
    // The brightest pixel of each third of the image: where a sphere's normal faces the light.
    auto brightest = [&](const Image& im, int third) {
        float m = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = third * s.width / 3; x < (third + 1) * s.width / 3; ++x) m = std::max(m, im.at(x, y).x);
        return m;
    };
    EXPECT_NEAR(brightest(img, 0), 0.8f, 0.01f);
    EXPECT_NEAR(brightest(img, 1), 0.8f, 0.01f);
    EXPECT_NEAR(brightest(img, 2), 0.4f, 0.01f);
    // The deep copy: each transform its own sphere, so every copy is flattened.
    osg::ref_ptr<osg::Group> deepRoot = new osg::Group;
    for (auto* t : {plain.get(), turned.get(), scaled.get()}) {
        osg::ref_ptr<osg::MatrixTransform> c = new osg::MatrixTransform(t->getMatrix());
        c->addChild(static_cast<osg::Node*>(ball->clone(osg::CopyOp::DEEP_COPY_ALL)));
        deepRoot->addChild(c.get());
    }
    EXPECT_TRUE(extract(deepRoot.get(), s).instances.empty());
    const Image flat = test::renderGraph(deepRoot.get(), s);
    EXPECT_EQ(std::memcmp(img.pixels.data(), flat.pixels.data(), img.pixels.size() * sizeof(Vec3)), 0)
        << "an instance and its flattened copy give the same bits";
    // Under GL_NORMALIZE every copy is lit at unit length.
    root->getOrCreateStateSet()->setMode(GL_NORMALIZE, osg::StateAttribute::ON);
    EXPECT_FALSE(extract(root.get(), s).features.scaledNormals);
    EXPECT_NEAR(brightest(test::renderGraph(root.get(), s), 2), 0.8f, 0.01f);
    root->getOrCreateStateSet()->setMode(GL_NORMALIZE, osg::StateAttribute::OFF);

    // Moving an instance to a scaled matrix is an instance move whose hits light
    // at the new length: the image a full re-extraction gives.
    RenderScene moved;
    std::string why;
    const ExtractOptions o = extractOptionsFor(s);
    plain->setMatrix(osg::Matrixd::scale(0.5, 0.5, 0.5) * osg::Matrixd::translate(-1.5, 0, 0));
    ASSERT_TRUE(moveInstances(scene, g, *plain, o, moved, why)) << why;
    EXPECT_TRUE(moved.features.scaledNormals);
    const std::unique_ptr<Accelerator> a = createAccelerator(AccelKind::Embree, moved);
    Tracer tracer(moved, *a, s);
    RayCounts rc;
    const Image fresh = test::renderGraph(root.get(), s);
    float brightestMoved = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width / 3; ++x) {
            const Vec3 c = tracer.tracePixel(x, y, rc);
            EXPECT_EQ(std::memcmp(&c, &fresh.at(x, y), sizeof c), 0) << x << ", " << y;
            brightestMoved = std::max(brightestMoved, c.x);
        }
    EXPECT_NEAR(brightestMoved, 1.f, 1e-6f) << "0.8 at twice the length, clamped";
}
