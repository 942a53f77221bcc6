// Extraction's per-geometry work and Embree's per-prototype BLAS builds run
// on several threads (docs/performance.md, "Parallel prepare and build"):
// the RenderScene, the warnings, the first error and the image must be what
// one thread gives, for 1, 2 and 7 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <osg/Image>
#include <osg/LineWidth>
#include <osg/MatrixTransform>
#include <osg/Point>
#include <osg/ShadeModel>
#include <osg/TexGen>
#include <osg/Texture2D>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool sameVec(Vec4 a, Vec4 b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool sameVec(Vec3 a, Vec3 b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool sameSide(const MaterialSide& a, const MaterialSide& b) {
    return sameVec(a.emission, b.emission) && sameVec(a.ambient, b.ambient) && sameVec(a.diffuse, b.diffuse) &&
           sameVec(a.specular, b.specular) && a.shininess == b.shininess;
}

bool sameMaterial(const Material& a, const Material& b) {
    return sameSide(a.front, b.front) && sameSide(a.back, b.back) && a.colorMode == b.colorMode &&
           a.lighting == b.lighting && a.twoSided == b.twoSided && a.separateSpecular == b.separateSpecular &&
           sameVec(a.globalAmbient, b.globalAmbient) && a.lightMask == b.lightMask &&
           sameVec(a.reflective, b.reflective) && a.castShadow == b.castShadow &&
           a.refractiveIndex == b.refractiveIndex && sameVec(a.transmissive, b.transmissive) &&
           a.texture == b.texture && a.texEnv == b.texEnv && sameVec(a.texEnvColor, b.texEnvColor) &&
           a.firstUnit == b.firstUnit && a.unitCount == b.unitCount && a.blend.enabled == b.blend.enabled &&
           a.blend.srcRGB == b.blend.srcRGB && a.blend.dstRGB == b.blend.dstRGB &&
           a.alphaTest.enabled == b.alphaTest.enabled && a.alphaTest.func == b.alphaTest.func &&
           a.alphaTest.ref == b.alphaTest.ref && a.cull == b.cull && a.frontFaceCW == b.frontFaceCW &&
           a.flat == b.flat && a.fog.enabled == b.fog.enabled && a.fog.mode == b.fog.mode &&
           a.fog.density == b.fog.density;
}

/// Every field of the two scenes, compared exactly (floats by their bits).
void expectSameScene(const RenderScene& a, const RenderScene& b, const std::string& what) {
    EXPECT_TRUE(sameBytes(a.positions, b.positions)) << what << ": positions";
    EXPECT_TRUE(sameBytes(a.normals, b.normals)) << what << ": normals";
    EXPECT_TRUE(sameBytes(a.uvs, b.uvs)) << what << ": uvs";
    EXPECT_TRUE(sameBytes(a.colors, b.colors)) << what << ": colors";
    EXPECT_TRUE(sameBytes(a.triangles, b.triangles)) << what << ": triangles";
    EXPECT_TRUE(sameBytes(a.triangleMaterial, b.triangleMaterial)) << what << ": triangle materials";
    EXPECT_TRUE(sameBytes(a.triangleSource, b.triangleSource)) << what << ": triangle sources";
    EXPECT_TRUE(sameBytes(a.flatNormals, b.flatNormals)) << what << ": flat normals";
    EXPECT_TRUE(sameBytes(a.flatColors, b.flatColors)) << what << ": flat colours";
    EXPECT_TRUE(sameBytes(a.flatCorners, b.flatCorners)) << what << ": flat corners";
    ASSERT_EQ(a.texCoords.size(), b.texCoords.size()) << what;
    for (size_t u = 0; u < a.texCoords.size(); ++u)
        EXPECT_TRUE(sameBytes(a.texCoords[u], b.texCoords[u])) << what << ": texture coordinates of unit " << u;
    ASSERT_EQ(a.materials.size(), b.materials.size()) << what;
    for (size_t m = 0; m < a.materials.size(); ++m)
        EXPECT_TRUE(sameMaterial(a.materials[m], b.materials[m])) << what << ": material " << m;
    ASSERT_EQ(a.textures.size(), b.textures.size()) << what;
    for (size_t t = 0; t < a.textures.size(); ++t) {
        EXPECT_EQ(a.textures[t].name, b.textures[t].name) << what;
        EXPECT_EQ(a.textures[t].sourceImage, b.textures[t].sourceImage) << what << ": texture " << t;
        ASSERT_EQ(a.textures[t].levelCount(), b.textures[t].levelCount()) << what;
        EXPECT_TRUE(sameBytes(a.textures[t].level(0).texels, b.textures[t].level(0).texels)) << what;
    }
    ASSERT_EQ(a.texUnits.size(), b.texUnits.size()) << what;
    for (size_t u = 0; u < a.texUnits.size(); ++u) {
        EXPECT_EQ(a.texUnits[u].unit, b.texUnits[u].unit) << what;
        EXPECT_EQ(a.texUnits[u].texture, b.texUnits[u].texture) << what;
        EXPECT_EQ(std::memcmp(a.texUnits[u].texMat, b.texUnits[u].texMat, sizeof a.texUnits[u].texMat), 0) << what;
    }
    ASSERT_EQ(a.lights.size(), b.lights.size()) << what;
    for (size_t l = 0; l < a.lights.size(); ++l) {
        EXPECT_EQ(a.lights[l].name, b.lights[l].name) << what;
        EXPECT_EQ(a.lights[l].lightNum, b.lights[l].lightNum) << what;
        EXPECT_TRUE(sameVec(a.lights[l].position, b.lights[l].position)) << what;
        EXPECT_TRUE(sameVec(a.lights[l].direction, b.lights[l].direction)) << what;
    }
    ASSERT_EQ(a.drawables.size(), b.drawables.size()) << what;
    for (size_t d = 0; d < a.drawables.size(); ++d) {
        const DrawableRecord &x = a.drawables[d], &y = b.drawables[d];
        EXPECT_EQ(x.pathString(), y.pathString()) << what << ": drawable " << d;
        EXPECT_EQ(x.nameEnds(), y.nameEnds()) << what << ": drawable " << d;
        EXPECT_EQ(x.firstTriangle, y.firstTriangle) << what << ": drawable " << d;
        EXPECT_EQ(x.triangleCount, y.triangleCount) << what << ": drawable " << d;
        EXPECT_EQ(x.material, y.material) << what << ": drawable " << d;
        EXPECT_EQ(x.firstWide, y.firstWide) << what << ": drawable " << d;
        EXPECT_EQ(x.wideCount, y.wideCount) << what << ": drawable " << d;
        EXPECT_EQ(x.instance, y.instance) << what << ": drawable " << d;
    }
    ASSERT_EQ(a.widePrims.size(), b.widePrims.size()) << what;
    for (size_t k = 0; k < a.widePrims.size(); ++k) {
        EXPECT_EQ(a.widePrims[k].radius[0], b.widePrims[k].radius[0]) << what;
        EXPECT_EQ(a.widePrims[k].radius[1], b.widePrims[k].radius[1]) << what;
        EXPECT_EQ(a.widePrims[k].point, b.widePrims[k].point) << what;
        EXPECT_EQ(a.widePrims[k].square, b.widePrims[k].square) << what;
    }
    ASSERT_EQ(a.notTraced.size(), b.notTraced.size()) << what;
    for (size_t k = 0; k < a.notTraced.size(); ++k) {
        EXPECT_EQ(a.notTraced[k].kind, b.notTraced[k].kind) << what;
        EXPECT_EQ(a.notTraced[k].path, b.notTraced[k].path) << what;
    }
    EXPECT_EQ(a.instancing, b.instancing) << what;
    ASSERT_EQ(a.prototypes.size(), b.prototypes.size()) << what;
    for (size_t p = 0; p < a.prototypes.size(); ++p) {
        EXPECT_EQ(a.prototypes[p].firstTriangle, b.prototypes[p].firstTriangle) << what;
        EXPECT_EQ(a.prototypes[p].triangleCount, b.prototypes[p].triangleCount) << what;
        EXPECT_EQ(a.prototypes[p].firstVertex, b.prototypes[p].firstVertex) << what;
        EXPECT_EQ(a.prototypes[p].colored, b.prototypes[p].colored) << what;
    }
    ASSERT_EQ(a.instances.size(), b.instances.size()) << what;
    for (size_t i = 0; i < a.instances.size(); ++i) {
        const InstanceRecord &x = a.instances[i], &y = b.instances[i];
        EXPECT_EQ(x.prototype, y.prototype) << what;
        EXPECT_EQ(x.drawable, y.drawable) << what;
        EXPECT_EQ(x.material, y.material) << what;
        EXPECT_TRUE(sameVec(x.color, y.color)) << what;
        EXPECT_EQ(std::memcmp(a.instanceMatrix(uint32_t(i)), b.instanceMatrix(uint32_t(i)), sizeof(AffineMatrix)), 0)
            << what;
        EXPECT_EQ(std::memcmp(x.inverse, y.inverse, sizeof x.inverse), 0) << what;
    }
    EXPECT_TRUE(sameBytes(a.protoPositions.get(), b.protoPositions.get())) << what;
    EXPECT_TRUE(sameBytes(a.protoNormals, b.protoNormals)) << what;
    EXPECT_TRUE(sameBytes(a.protoUvs, b.protoUvs)) << what;
    EXPECT_TRUE(sameBytes(a.protoColors, b.protoColors)) << what;
    EXPECT_TRUE(sameBytes(a.protoTriangles.get(), b.protoTriangles.get())) << what;
    EXPECT_TRUE(sameBytes(a.protoSetRuns, b.protoSetRuns)) << what;
    EXPECT_EQ(std::memcmp(&a.origin, &b.origin, sizeof a.origin), 0) << what;
    EXPECT_TRUE(sameVec(a.camera.eye, b.camera.eye) && sameVec(a.camera.center, b.camera.center)) << what;
    EXPECT_TRUE(sameVec(a.background, b.background)) << what;
    EXPECT_TRUE(sameVec(a.boundCenter, b.boundCenter) && a.boundRadius == b.boundRadius) << what;
    EXPECT_EQ(a.features.list(), b.features.list()) << what;
    EXPECT_EQ(a.nodeCount, b.nodeCount) << what;
}

RenderScene extractWith(osg::Node* root, int threads, bool instancing, std::vector<std::string>& warnings,
                        const std::string& name = "scene") {
    ExtractOptions o;
    o.threads = threads;
    o.minParallelWork = 0;  // every batch on the pool, however small the scene
    o.instancing = instancing;
    o.width = 96;
    o.height = 64;
    return extractScene(root, name, o, warnings);
}

/// Extracts `root` with 1, 2 and 7 threads and expects the same scene and warnings.
void expectSameForThreadCounts(osg::Node* root, bool instancing, const std::string& what) {
    std::vector<std::string> w1;
    const RenderScene one = extractWith(root, 1, instancing, w1, what);
    ASSERT_GT(one.triangleCount() + one.instances.size(), 0u) << what;
    for (int threads : {2, 7}) {
        std::vector<std::string> w;
        const RenderScene many = extractWith(root, threads, instancing, w, what);
        const std::string label = what + " (" + std::to_string(threads) + " threads)";
        expectSameScene(one, many, label);
        EXPECT_EQ(w1, w) << label << ": warnings";
    }
}

osg::ref_ptr<osg::Vec3Array> quadVerts(float x, float y, float s) {
    osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
    v->push_back({x, y, 0});
    v->push_back({x + s, y, 0});
    v->push_back({x + s, y + s, 0.2f * s});
    v->push_back({x, y + s, 0.1f * s});
    return v;
}

osg::ref_ptr<osg::Texture2D> smallTexture() {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(4, 4, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    for (int i = 0; i < 64; ++i) img->data()[i] = static_cast<unsigned char>(i * 37);
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img.get());
    return tex;
}

/// One geometry of kind `k` (every binding and primitive path of extraction).
osg::ref_ptr<osg::Geometry> geometryOfKind(int k, float x, float y) {
    osg::ref_ptr<osg::Geometry> g;
    switch (k % 10) {
        case 0:
            return test::makeSphere({x, y, 0}, 0.4f, 10, 6);
        case 1:
            return test::makeQuad(x, y, x + 0.8f, y + 0.8f, 0.f, false);  // normals computed
        case 2: {
            g = new osg::Geometry;  // a strip with per-vertex colours
            g->setVertexArray(quadVerts(x, y, 0.8f).get());
            osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
            for (int i = 0; i < 4; ++i) c->push_back({0.2f * i, 1 - 0.2f * i, 0.5f, 1});
            g->setColorArray(c.get(), osg::Array::BIND_PER_VERTEX);
            osg::ref_ptr<osg::DrawElementsUShort> e = new osg::DrawElementsUShort(GL_TRIANGLE_STRIP);
            for (int i : {0, 1, 3, 2}) e->push_back(static_cast<unsigned short>(i));
            g->addPrimitiveSet(e.get());
            return g;
        }
        case 3: {
            g = new osg::Geometry;  // per-primitive-set normals and colours, two sets
            g->setVertexArray(quadVerts(x, y, 0.8f).get());
            osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
            n->push_back({0, 0, 1});
            n->push_back({0, 0.6f, 0.8f});
            g->setNormalArray(n.get(), osg::Array::BIND_PER_PRIMITIVE_SET);
            osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
            c->push_back({1, 0, 0, 1});
            c->push_back({0, 1, 0, 1});
            g->setColorArray(c.get(), osg::Array::BIND_PER_PRIMITIVE_SET);
            g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3));
            osg::ref_ptr<osg::DrawElementsUInt> e = new osg::DrawElementsUInt(GL_TRIANGLES);
            for (unsigned i : {0u, 2u, 3u}) e->push_back(i);
            g->addPrimitiveSet(e.get());
            return g;
        }
        case 4: {
            g = new osg::Geometry;  // points and a line strip beside a triangle
            g->setVertexArray(quadVerts(x, y, 0.8f).get());
            g->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, 4));
            g->addPrimitiveSet(new osg::DrawArrays(GL_LINE_STRIP, 0, 4));
            g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 1, 3));
            g->getOrCreateStateSet()->setAttribute(new osg::Point(3.f));
            g->getOrCreateStateSet()->setAttribute(new osg::LineWidth(2.f));
            return g;
        }
        case 5: {
            g = test::makeQuad(x, y, x + 0.8f, y + 0.8f, 0.1f);  // flat shaded, coloured
            osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
            for (int i = 0; i < 4; ++i) c->push_back({1, 0.25f * i, 0, 1});
            g->setColorArray(c.get(), osg::Array::BIND_PER_VERTEX);
            g->getOrCreateStateSet()->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
            return g;
        }
        case 6: {
            g = new osg::Geometry;  // a normal array shorter than the vertices: a warning
            g->setVertexArray(quadVerts(x, y, 0.8f).get());
            osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
            n->push_back({0, 0, 1});
            n->push_back({0, 0, 1});
            g->setNormalArray(n.get(), osg::Array::BIND_PER_VERTEX);
            g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
            return g;
        }
        case 7: {
            g = new osg::Geometry;  // double vertices, a fan
            osg::ref_ptr<osg::Vec3dArray> v = new osg::Vec3dArray;
            const osg::ref_ptr<osg::Vec3Array> quad = quadVerts(x, y, 0.8f);  // alive through the loop
            for (const auto& p : *quad) v->push_back(osg::Vec3d(p) + osg::Vec3d(1e-9, 0, 0));
            g->setVertexArray(v.get());
            g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLE_FAN, 0, 4));
            return g;
        }
        case 8: {
            g = test::makeQuad(x, y, x + 0.8f, y + 0.8f, 0.2f);  // texgen on two units: the units path
            osg::StateSet* ss = g->getOrCreateStateSet();
            for (unsigned u : {0u, 1u}) {
                ss->setTextureAttributeAndModes(u, smallTexture().get());
                osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
                tg->setMode(osg::TexGen::OBJECT_LINEAR);
                ss->setTextureAttributeAndModes(u, tg.get());
            }
            return g;
        }
        default: {
            g = test::makeQuad(x, y, x + 0.8f, y + 0.8f, 0.3f);  // textured, uncoloured, a material of its own
            osg::ref_ptr<osg::Vec2Array> uv = new osg::Vec2Array;
            for (int i = 0; i < 4; ++i) uv->push_back({float(i & 1), float(i >> 1)});
            g->setTexCoordArray(0, uv.get());
            g->getOrCreateStateSet()->setTextureAttributeAndModes(0, smallTexture().get());
            g->getOrCreateStateSet()->setAttribute(
                test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f + 0.01f * x, 0.5f, 0.6f, 1}).get());
            return g;
        }
    }
}

/// `count` drawables of every kind under their own transforms, one of them
/// scaled to denormal size (the pool's workers flush denormals: extraction
/// must not), plus geometry shared by several paths: instanced, flattened
/// for lack of normals, and flattened for flat shading.
osg::ref_ptr<osg::Group> manyDrawables(int count) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("many");
    for (int i = 0; i < count; ++i) {
        osg::ref_ptr<osg::MatrixTransform> t =
            new osg::MatrixTransform(osg::Matrixd::rotate(0.01 * i, osg::Vec3d(0, 0, 1)));
        t->setName("t" + std::to_string(i));
        t->addChild(test::geodeOf(geometryOfKind(i, float(i % 12), float(i / 12)).get(), "g" + std::to_string(i)));
        if (i % 7 == 3) t->addDescription("Photorealism: Material.reflectiveColor 0.3 0.3 0.3");
        root->addChild(t.get());
    }
    osg::ref_ptr<osg::MatrixTransform> tiny = new osg::MatrixTransform(osg::Matrixd::scale(1e-39, 1e-39, 1e-39));
    tiny->setName("tiny");
    tiny->addChild(test::geodeOf(test::makeQuad(1, 1, 3, 3, 1).get(), "denormal"));
    root->addChild(tiny.get());
    osg::ref_ptr<osg::Geode> shared[3] = {test::geodeOf(test::makeSphere({0, 0, 0}, 0.3f, 8, 5).get(), "ball"),
                                          test::geodeOf(test::makeQuad(0, 0, 0.5f, 0.5f, 0, false).get(), "bare"),
                                          test::geodeOf(geometryOfKind(5, 0, 0).get(), "flat")};
    for (int c = 0; c < 9; ++c) {
        osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(osg::Matrixd::translate(c, -2.0 - c % 3, 0.5));
        t->setName("copy" + std::to_string(c));
        t->addChild(shared[c % 3].get());
        root->addChild(t.get());
    }
    root->addChild(test::makeLight(0, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                   root->getOrCreateStateSet())
                       .get());
    return root;
}

/// `prototypes` spheres, each shared by three transforms: that many BLASes.
osg::ref_ptr<osg::Group> manyPrototypes(int prototypes) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int p = 0; p < prototypes; ++p) {
        osg::ref_ptr<osg::Geode> ball =
            test::geodeOf(test::makeSphere({0, 0, 0}, 0.35f, 8 + p, 5 + p % 4).get(), "ball" + std::to_string(p));
        for (int c = 0; c < 3; ++c) {
            osg::ref_ptr<osg::MatrixTransform> t =
                new osg::MatrixTransform(osg::Matrixd::translate(p % 6, p / 6 + 0.3 * c, 0.4 * c));
            t->setName("p" + std::to_string(p) + "c" + std::to_string(c));
            t->addChild(ball.get());
            root->addChild(t.get());
        }
    }
    root->addChild(test::geodeOf(test::makeQuad(-2, -2, 8, 6, -0.6f).get(), "floor"));
    root->addChild(test::makeLight(0, {2, -6, 8, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1},
                                   root->getOrCreateStateSet())
                       .get());
    return root;
}

/// The error extraction throws for `root` with `threads` threads ("" if none).
std::string errorWith(osg::Node* root, int threads) {
    try {
        std::vector<std::string> w;
        extractWith(root, threads, false, w, "bad.osgt");
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

/// `count` quads under transforms "t0" ..; the `nanAt` ones get a NaN vertex.
osg::ref_ptr<osg::Group> quadsWithNaN(int count, std::vector<int> nanAt) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    for (int i = 0; i < count; ++i) {
        osg::ref_ptr<osg::Geometry> q = test::makeQuad(float(i), 0, float(i) + 0.8f, 0.8f, 0);
        for (int bad : nanAt)
            if (bad == i) (*static_cast<osg::Vec3Array*>(q->getVertexArray()))[2].x() = std::nanf("");
        osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform;
        t->setName("t" + std::to_string(i));
        t->addChild(test::geodeOf(q.get(), "q" + std::to_string(i)).get());
        root->addChild(t.get());
    }
    return root;
}

}  // namespace

TEST(ParallelPrepare, BundledScenesExtractTheSameForOneTwoAndSevenThreads) {
    std::vector<std::string> names = {"mirror-lights", "cornell-box", "glass",       "fragment-state",
                                      "texture-units", "two-mirrors", "wrap-texenv", "spot-attenuation"};
    for (const std::string& n : names) {
        const std::string path = test::sourcePath("scenes/" + n + ".osgt");
        osg::ref_ptr<osg::Node> root = loadSceneFile(path);
        ASSERT_TRUE(root.valid()) << path;
        expectSameForThreadCounts(root.get(), true, n);
        expectSameForThreadCounts(root.get(), false, n + ", flattened");
    }
}

TEST(ParallelPrepare, ManyDrawablesExtractTheSameForOneTwoAndSevenThreads) {
    osg::ref_ptr<osg::Group> root = manyDrawables(150);
    std::vector<std::string> w;
    const RenderScene s = extractWith(root.get(), 1, true, w);
    // The scene covers what the comparison is for.
    // The ball is instanced; the bare quad (no normals) is flattened before
    // a prototype is made, the flat-shaded one after (by its material).
    EXPECT_EQ(s.prototypes.size(), 2u);
    EXPECT_EQ(s.instances.size(), 3u);
    EXPECT_GT(s.widePrims.size(), 0u);
    EXPECT_GT(s.flatNormals.size(), 0u);
    EXPECT_GT(s.texUnits.size(), 0u);
    EXPECT_FALSE(s.textures.empty());
    EXPECT_TRUE(s.features.computedNormals && s.features.vertexColors);
    bool shorter = false;
    for (const std::string& m : w) shorter |= m.find("normal array shorter") != std::string::npos;
    EXPECT_TRUE(shorter) << "the warning a task raises is among the walk's";
    // The denormal copy keeps its digits (a flush to zero would make it 0).
    const DrawableRecord* tiny = nullptr;
    for (const DrawableRecord& d : s.drawables)
        if (d.pathString().find("denormal") != std::string::npos) tiny = &d;
    ASSERT_NE(tiny, nullptr);
    const Vec3 p = s.positions[s.triangles[tiny->firstTriangle][0]];
    EXPECT_TRUE(p.x != 0.f && std::fabs(p.x) < std::numeric_limits<float>::min()) << p.x;
    expectSameForThreadCounts(root.get(), true, "many drawables");
    expectSameForThreadCounts(root.get(), false, "many drawables, flattened");
}

TEST(ParallelPrepare, ImagesAreTheSameBytesForOneTwoAndSevenPrepareThreads) {
    struct Case {
        std::string name;
        osg::ref_ptr<osg::Node> root;
    };
    std::vector<Case> cases = {{"mirror-lights", loadSceneFile(test::sourcePath("scenes/mirror-lights.osgt"))},
                               {"many drawables", manyDrawables(60)},
                               {"many prototypes", manyPrototypes(12)}};
    for (const Case& c : cases) {
        RenderSettings s;
        s.width = 96;
        s.height = 64;
        s.depth = 2;
        if (c.name != "mirror-lights") {  // from above the grid the generated scenes lie on
            s.camera.eye = Vec3d(5, -3, 12);
            s.camera.center = Vec3d(5, 5, 0);
            s.camera.up = Vec3(0, 0, 1);
        }
        std::vector<uint8_t> reference;
        for (int threads : {1, 2, 7}) {
            s.threads = threads;
            // As prepareSceneGraph, with every batch of extraction's tasks on the pool.
            PreparedScene ps;
            ExtractOptions eo = extractOptionsFor(s);
            eo.minParallelWork = 0;
            ps.scene = extractScene(c.root.get(), c.name, eo, ps.warnings);
            ps.accel = createAccelerator(s.accel, ps.scene, nullptr, threads);  // BLASes built concurrently
            if (c.name == "many prototypes") EXPECT_EQ(ps.scene.prototypes.size(), 12u);
            ThreadPool pool(2);  // the render itself on the same threads every time
            RenderOutcome r = renderPrepared(ps, s, pool);
            ASSERT_TRUE(r.completed);
            std::vector<uint8_t> bytes(r.image.pixels.size() * sizeof(Vec3));
            std::memcpy(bytes.data(), r.image.pixels.data(), bytes.size());
            if (threads == 1) {
                reference = bytes;
                int covered = 0;
                for (const Vec3& p : r.image.pixels) covered += p != ps.scene.background;
                EXPECT_GT(covered, int(r.image.pixels.size() / 8)) << c.name;
                continue;
            }
            EXPECT_TRUE(bytes == reference) << c.name << ": " << threads << " threads";
        }
    }
}

TEST(ParallelPrepare, TheFirstBadDrawableInWalkOrderIsReportedAsSerially) {
    osg::ref_ptr<osg::Group> root = quadsWithNaN(80, {23, 61});
    const std::string serial = errorWith(root.get(), 1);
    EXPECT_NE(serial.find("bad.osgt: root/t23/q23"), std::string::npos) << serial;
    EXPECT_NE(serial.find("is not finite"), std::string::npos) << serial;
    for (int threads : {2, 7}) EXPECT_EQ(errorWith(root.get(), threads), serial) << threads << " threads";

    // An error the walk itself raises after the bad drawable comes second;
    // one before it comes first.
    for (int lightAt : {40, 5}) {
        osg::ref_ptr<osg::Group> r = quadsWithNaN(80, {23, 61});
        osg::ref_ptr<osg::LightSource> ls =
            test::makeLight(1, {std::nanf(""), 0, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, nullptr);
        ls->setName("lamp");
        r->insertChild(unsigned(lightAt), ls.get());
        const std::string first = errorWith(r.get(), 1);
        EXPECT_NE(first.find(lightAt < 23 ? "light position is not finite" : "root/t23/q23"), std::string::npos)
            << first;
        for (int threads : {2, 7}) EXPECT_EQ(errorWith(r.get(), threads), first) << threads << " threads";
    }

    // A bad index, found by the check before extraction, per unique geometry.
    osg::ref_ptr<osg::Group> idx = quadsWithNaN(80, {});
    for (int bad : {31, 57}) {
        osg::Geode* geode = idx->getChild(unsigned(bad))->asGroup()->getChild(0)->asGeode();
        osg::Geometry* g = geode->getDrawable(0)->asGeometry();
        osg::ref_ptr<osg::DrawElementsUInt> e = new osg::DrawElementsUInt(GL_TRIANGLES);
        for (unsigned i : {0u, 1u, unsigned(9 + bad)}) e->push_back(i);
        g->addPrimitiveSet(e.get());
    }
    const std::string index = errorWith(idx.get(), 1);
    EXPECT_NE(index.find("root/t31/q31"), std::string::npos) << index;
    EXPECT_NE(index.find("uses vertex index 40"), std::string::npos) << index;
    for (int threads : {2, 7}) EXPECT_EQ(errorWith(idx.get(), threads), index) << threads << " threads";
}
