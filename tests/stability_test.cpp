// Numerical stability at the extremes: the bundled scenes scaled
// from 1e-4 to 1e6 and moved far from the origin, grazing mirrors, deep
// mirror recursion, degenerate input and extreme material/light values.
// Each case documents the behaviour a user should expect.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <osg/LightSource>
#include <osg/MatrixTransform>
#include <osg/NodeVisitor>

#include "core/scene/loader.h"
#include "eval/image_compare.h"
#include "eval/report.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// Scales the distance attenuation of every light so that a scene scaled
/// by `s` is lit exactly as before: kl / s, kq / s^2.
struct ScaleAttenuation : osg::NodeVisitor {
    double s;
    explicit ScaleAttenuation(double scale) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), s(scale) {}
    void apply(osg::LightSource& ls) override {
        osg::Light* l = ls.getLight();
        l->setLinearAttenuation(float(l->getLinearAttenuation() / s));
        l->setQuadraticAttenuation(float(l->getQuadraticAttenuation() / (s * s)));
        traverse(ls);
    }
};

/// Counts lit pixels whose shadow ray is blocked by the very triangle it
/// starts on (shadow acne), through the tracer's own recorded rays.
struct AcneCounter : TraceRecorder {
    const Accelerator* accel = nullptr;
    uint32_t primaryPrim = Hit::kNone;
    int depthOfCurrent = 0;
    bool lit = false, acne = false;
    int beginRay(int parent, RayKind, const Ray&, Vec3, int) override { return parent + 1; }
    void hit(int id, const Hit& h, const SurfaceHit&) override {
        if (id == 0) primaryPrim = h.prim;
    }
    void light(int id, const LightTerm& t) override {
        if (id != 0 || t.shadow == LightTerm::Shadow::NotTraced) return;
        lit = true;
        if (t.shadow == LightTerm::Shadow::Blocked) {
            Hit h;
            if (accel->intersect(t.shadowRay, h) && h.prim == primaryPrim) acne = true;
        }
    }
    void local(int, const LocalTerms&) override {}
    void endRay(int, Vec3) override {}
};

struct Transformed {
    Image image;
    double acneFraction = 0;
    size_t litPixels = 0;
};

/// The camera `cam` moved by `xf`, positions in double: it is as far out as the scene.
CameraOverride movedCamera(const CameraDef& cam, const osg::Matrixd& xf) {
    auto move = [&](Vec3 p) {
        osg::Vec3d q = osg::Vec3d(p.x, p.y, p.z) * xf;
        return Vec3d(q.x(), q.y(), q.z());
    };
    CameraOverride o;
    o.eye = move(cam.eye);
    o.center = move(cam.center);
    o.up = cam.up;
    o.fovyDeg = cam.fovyDeg;
    return o;
}

/// Renders `file` wrapped in `xf`, the camera moved with it.
Transformed renderTransformed(const std::string& file, const osg::Matrixd& xf, double scale, int w, int h) {
    osg::ref_ptr<osg::Node> scene = loadSceneFile(file);
    RenderSettings base;
    base.width = w;
    base.height = h;
    base.threads = 2;
    PreparedScene original = prepareSceneGraph(scene.get(), file, base);
    RenderSettings s = base;
    s.camera = movedCamera(original.scene.camera, xf);

    osg::ref_ptr<osg::MatrixTransform> root = new osg::MatrixTransform(xf);
    root->addChild(loadSceneFile(file));
    // GL lights a scaled scene's normals at 1/scale of their length unless they are
    // normalized (docs/rendering-model.md, "Normal lengths"): as a scaled scene is shown.
    root->getOrCreateStateSet()->setMode(GL_NORMALIZE, osg::StateAttribute::ON);
    ScaleAttenuation sa(scale);
    root->accept(sa);
    PreparedScene ps = prepareSceneGraph(root.get(), file, s);
    ThreadPool pool(2);
    Transformed out;
    out.image = renderPrepared(ps, s, pool).image;
    Tracer tracer(ps.scene, *ps.accel, s);
    size_t acne = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            AcneCounter c;
            c.accel = ps.accel.get();
            RayCounts rc;
            tracer.tracePixel(x, y, rc, &c);
            out.litPixels += c.lit;
            acne += c.acne;
        }
    out.acneFraction = out.litPixels ? double(acne) / double(out.litPixels) : 0;
    return out;
}

class ScaleStability : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

/// "mirror_lights_1e_05": the scene and the factor, for readable test names.
std::string sceneAndFactor(const ::testing::TestParamInfo<std::tuple<const char*, double>>& info) {
    std::string n = std::get<0>(info.param);
    n = n.substr(0, n.find('.'));
    char f[32];
    std::snprintf(f, sizeof f, "_%g", std::get<1>(info.param));
    n += f;
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
}

}  // namespace

// Uniform scales: positions, camera, lights and attenuation scale together,
// so the image must not change beyond float rounding at edges.
TEST_P(ScaleStability, SameImageNoNaNNoAcne) {
    auto [name, scale] = GetParam();
    std::string file = test::sourcePath(std::string("scenes/") + name);
    const int w = 96, h = 64;
    Transformed ref = renderTransformed(file, osg::Matrixd::identity(), 1.0, w, h);
    Transformed t = renderTransformed(file, osg::Matrixd::scale(scale, scale, scale), scale, w, h);
    ImageError e = compareImages(t.image, ref.image);
    EXPECT_EQ(e.nonFinite, 0u);
    EXPECT_GE(e.psnr, 40.0) << name << " at scale " << scale << ": rmse " << e.rmse;
    EXPECT_LT(t.acneFraction, 0.001) << t.litPixels << " lit pixels";
    EXPECT_GT(t.litPixels, size_t(w * h / 20));  // the check saw real lit surface
}

INSTANTIATE_TEST_SUITE_P(BundledScenes, ScaleStability,
                         ::testing::Combine(::testing::Values("mirror-lights.osgt", "two-mirrors.osgt",
                                                              "spot-attenuation.osgt", "wrap-texenv.osgt", "glass.osgt",
                                                              "cornell-box.osgt"),
                                            ::testing::Values(1e-4, 1e-2, 1e2, 1e4, 1e6)),
                         sceneAndFactor);

// Translations far from the origin. Float coordinates near 1e5 are spaced
// 2^-7 ≈ 0.008 apart and near 1e7 a whole unit, coarser than these scenes'
// details. Extraction therefore gives a scene that lies far from the world
// origin its own frame (RenderScene::origin, the bound's centre): world
// positions are computed in double and the origin subtracted before they
// are rounded to float, and the camera is given in double. So the image is
// the untransformed one up to the rounding of the offsets themselves.
class TranslationStability : public ::testing::TestWithParam<std::tuple<const char*, double>> {};

TEST_P(TranslationStability, SameImageNoNaNNoAcne) {
    auto [name, offset] = GetParam();
    std::string file = test::sourcePath(std::string("scenes/") + name);
    const int w = 96, h = 64;
    Transformed ref = renderTransformed(file, osg::Matrixd::identity(), 1.0, w, h);
    Transformed t = renderTransformed(file, osg::Matrixd::translate(offset, -0.5 * offset, 0.25 * offset), 1.0, w, h);
    ImageError e = compareImages(t.image, ref.image);
    EXPECT_EQ(e.nonFinite, 0u);
    EXPECT_GE(e.psnr, 40.0) << name << " translated by " << offset << ": rmse " << e.rmse;
    EXPECT_LT(t.acneFraction, 0.001) << t.litPixels << " lit pixels";
    EXPECT_GT(t.litPixels, size_t(w * h / 20));
    std::printf("%s translated %g: PSNR %.1f dB, acne %.4f%%\n", name, offset, e.psnr, 100 * t.acneFraction);
}

INSTANTIATE_TEST_SUITE_P(BundledScenes, TranslationStability,
                         ::testing::Combine(::testing::Values("mirror-lights.osgt", "two-mirrors.osgt",
                                                              "spot-attenuation.osgt", "wrap-texenv.osgt", "glass.osgt",
                                                              "cornell-box.osgt"),
                                            ::testing::Values(1e5, 1e7)),
                         sceneAndFactor);

// The scene frame is what makes that work: the same far scene with its
// positions rounded to float in world coordinates (origin forced to 0, as
// before the frame existed) loses most of its precision at 1e5. This keeps
// the test above honest: it must fail without the frame.
TEST(TranslationStability, WorldFloatWouldNotBeEnough) {
    std::string file = test::sourcePath("scenes/mirror-lights.osgt");
    osg::ref_ptr<osg::MatrixTransform> root = new osg::MatrixTransform(osg::Matrixd::translate(1e5, -5e4, 2.5e4));
    root->addChild(loadSceneFile(file));
    RenderSettings s;
    s.width = 32;
    s.height = 24;
    PreparedScene ps = prepareSceneGraph(root.get(), file, s);
    const RenderScene& scene = ps.scene;
    ASSERT_NE(scene.origin, Vec3d());
    // Scene-frame positions are small; in world float they would be coarse.
    double worst = 0;
    for (const Vec3& p : scene.positions) {
        Vec3d w = scene.toWorld(p);
        Vec3 f = w.toFloat();
        worst = std::max(worst, length(Vec3d(f) - w));
        EXPECT_LT(length(Vec3d(p)), 4.0 * scene.boundRadius + 1.0);
    }
    EXPECT_GT(worst, 1e-3) << "world float at 1e5 rounds by ~0.004";
    // `specula info --json` reports the frame, and the camera and bound in world coordinates.
    nlohmann::json info = sceneInfoJson(scene);
    EXPECT_EQ(info["origin"][0].get<double>(), scene.origin.x);
    EXPECT_NEAR(info["bounding_sphere"]["center"][0].get<double>(), 1e5, 10.0);
    EXPECT_GT(info["camera"]["eye"][0].get<double>(), 9e4);
    // A scene at the origin keeps the world frame.
    osg::ref_ptr<osg::Node> plain = loadSceneFile(file);
    EXPECT_EQ(prepareSceneGraph(plain.get(), file, s).scene.origin, Vec3d());
}

// OSG's own intersection paths walk the graph in world coordinates: the
// scene frame's origin goes back onto their rays in double, so all three
// accelerators still agree far from the origin.
TEST(TranslationStability, AcceleratorsAgreeFarFromTheOrigin) {
    std::string file = test::sourcePath("scenes/mirror-lights.osgt");
    osg::Matrixd xf = osg::Matrixd::translate(1e6, 2e6, -1e6);
    RenderSettings s;
    s.width = 48;
    s.height = 32;
    s.threads = 2;
    osg::ref_ptr<osg::Node> plain = loadSceneFile(file);
    s.camera = movedCamera(prepareSceneGraph(plain.get(), file, s).scene.camera, xf);
    osg::ref_ptr<osg::MatrixTransform> root = new osg::MatrixTransform(xf);
    root->addChild(plain.get());
    std::vector<Image> images;
    for (AccelKind a : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
        s.accel = a;
        PreparedScene ps = prepareSceneGraph(root.get(), file, s);
        ThreadPool pool(2);
        images.push_back(renderPrepared(ps, s, pool).image);
    }
    for (size_t k = 1; k < images.size(); ++k) {
        ImageError e = compareImages(images[k], images[0]);
        EXPECT_EQ(e.nonFinite, 0u);
        EXPECT_GE(e.psnr, 40.0) << "accelerator " << k << " against embree: rmse " << e.rmse;
    }
}

// Two facing mirrors at depth 64: the recursion stops at the depth limit, so
// the ray count is bounded by pixels x (1 + 64) primary+reflection rays.
TEST(ExtremeCases, ParallelMirrorsAtDepth64Terminate) {
    RenderSettings s;
    s.width = 64;
    s.height = 40;
    s.depth = 64;
    s.threads = 2;
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt"));
    RayCounts rays;
    Image img = test::renderGraph(root.get(), s, &rays);
    for (const auto& p : img.pixels) ASSERT_TRUE(isFinite(p));
    EXPECT_LE(rays.reflection, uint64_t(s.width) * uint64_t(s.height) * 64u);
    EXPECT_GT(rays.reflection, uint64_t(s.width) * uint64_t(s.height) / 20u);  // deep bounces really happen
}

// A camera grazing a mirror: reflections leave on the mirror's side (never
// into it), no NaN, and the reflected image is the scene, not black noise.
TEST(ExtremeCases, GrazingMirror) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> mirror = test::geodeOf(test::makeQuad(-50, -50, 50, 50, 0), "mirror");
    mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
    mirror->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {0, 0, 0, 1}));
    root->addChild(mirror);
    osg::ref_ptr<osg::Geode> wall =
        test::geodeOf(test::makeQuad4({-50, 40, 0}, {50, 40, 0}, {50, 40, 20}, {-50, 40, 20}, {0, -1, 0}), "wall");
    test::setOverallColor(static_cast<osg::Geometry*>(wall->getDrawable(0)), {0.2f, 0.9f, 0.3f, 1});
    test::setUnlit(wall.get());
    root->addChild(wall);
    RenderSettings s;
    s.width = 64;
    s.height = 32;
    s.depth = 2;
    s.camera.eye = Vec3(0, -40, 0.01f);  // 0.01 above a 100-unit mirror
    s.camera.center = Vec3(0, 40, 0.0f);
    s.camera.up = Vec3(0, 0, 1);
    s.camera.fovyDeg = 20;
    PreparedScene ps = prepareSceneGraph(root.get(), "grazing", s);
    ThreadPool pool(2);
    Image img = renderPrepared(ps, s, pool).image;
    int green = 0;
    for (int y = s.height / 2 + 1; y < s.height; ++y)  // below the horizon: the mirror
        for (int x = 0; x < s.width; ++x) {
            const Vec3& p = img.at(x, y);
            ASSERT_TRUE(isFinite(p));
            if (p.y > 0.8f && p.x < 0.3f) ++green;
        }
    EXPECT_GT(green, s.width * (s.height / 2 - 1) / 2) << "the wall should be seen in the grazing mirror";
}

// Degenerate and zero-area triangles render nothing and break nothing; zero
// and NaN normals fall back to the geometric normal.
TEST(ExtremeCases, DegenerateTrianglesAndBadNormals) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    // A good quad (two triangles) with one zero normal and one NaN normal...
    for (osg::Vec3 p : {osg::Vec3(-1, -1, 0), osg::Vec3(1, -1, 0), osg::Vec3(1, 1, 0), osg::Vec3(-1, 1, 0)})
        v->push_back(p);
    n->push_back({0, 0, 0});
    n->push_back({NAN, 0, 1});
    n->push_back({0, 0, 0});
    n->push_back({0, 0, 0});
    // ...and degenerate triangles: repeated index, collinear, zero area at one point.
    for (osg::Vec3 p :
         {osg::Vec3(0, 0, 0.5f), osg::Vec3(0.5f, 0, 0.5f), osg::Vec3(1, 0, 0.5f), osg::Vec3(0.2f, 0.2f, 0.7f)}) {
        v->push_back(p);
        n->push_back({0, 0, 1});
    }
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    auto* idx = new osg::DrawElementsUShort(GL_TRIANGLES);
    for (unsigned short i : {0, 1, 2, 0, 2, 3, 4, 4, 5, 4, 5, 6, 7, 7, 7}) idx->push_back(i);
    g->addPrimitiveSet(idx);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "degenerate");
    geode->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    RenderSettings s;
    s.width = s.height = 32;
    s.camera.eye = Vec3(0, 0, 5);
    s.camera.center = Vec3(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    Image img = test::renderGraph(geode.get(), s);
    // Headlight straight down, geometric normal +Z: diffuse 0.8 + global ambient 0.
    for (const auto& p : img.pixels) ASSERT_TRUE(isFinite(p));
    EXPECT_NEAR(img.at(16, 16).x, 0.8f, 1.f / 255);
    EXPECT_NEAR(img.at(8, 24).x, 0.8f, 1.f / 255);
}

namespace {

/// One lit plane z = 0 under a single light; returns pixel (px, 4) of a 9x9
/// image (the centre ray, px = 4, hits (0,0,0) exactly).
Vec3 plane(osg::Vec4 lightPos, float kc, float kl, float kq, float spotCutoff, float spotExp, osg::Vec3 spotDir,
           float shininess, osg::Vec4 diffuse, osg::Vec4 spec = {0, 0, 0, 1}, int px = 4) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> g = test::geodeOf(test::makeQuad(-10, -10, 10, 10, 0));
    g->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, shininess));
    root->addChild(g);
    osg::ref_ptr<osg::LightSource> ls =
        test::makeLight(1, lightPos, diffuse, spec, {0, 0, 0, 1}, root->getOrCreateStateSet());
    ls->getLight()->setConstantAttenuation(kc);
    ls->getLight()->setLinearAttenuation(kl);
    ls->getLight()->setQuadraticAttenuation(kq);
    ls->getLight()->setSpotCutoff(spotCutoff);
    ls->getLight()->setSpotExponent(spotExp);
    ls->getLight()->setDirection(spotDir);
    root->addChild(ls);
    root->getOrCreateStateSet()->setAttribute(test::makeLightModel({0, 0, 0, 1}));
    RenderSettings s;
    s.width = s.height = 9;
    s.headlight = false;
    s.camera.eye = Vec3(0, 0, 5);
    s.camera.center = Vec3(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    s.camera.fovyDeg = 10;
    Image img = test::renderGraph(root.get(), s);
    for (const auto& p : img.pixels) EXPECT_TRUE(isFinite(p));
    return img.at(px, 4);
}

}  // namespace

TEST(ExtremeCases, LightOnAndInsideTheSurface) {
    // On the plane: L lies in the plane, N.L = 0, no diffuse. (At the light's
    // own position the direction is undefined; the tracer takes L = N there.)
    EXPECT_NEAR(plane({0, 0, 0, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 0, {1, 1, 1, 1}, {0, 0, 0, 1}, 5).x, 0.f, 1e-6f);
    // Just below (inside the ground): the lit side faces away, so dark.
    EXPECT_NEAR(plane({0, 0, -0.01f, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 0, {1, 1, 1, 1}).x, 0.f, 1e-6f);
}

TEST(ExtremeCases, AttenuationAllZeroMeansNone) {
    Vec3 none = plane({0, 0, 2, 1}, 0, 0, 0, 180, 0, {0, 0, -1}, 0, {0.5f, 0.5f, 0.5f, 1});
    Vec3 unit = plane({0, 0, 2, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 0, {0.5f, 0.5f, 0.5f, 1});
    EXPECT_FLOAT_EQ(none.x, unit.x);
    EXPECT_NEAR(none.x, 0.5f, 1e-5f);
}

TEST(ExtremeCases, SpotExponentAndCutoffLimits) {
    // Cutoff 90: a hemisphere spot, full intensity straight below with exponent 0.
    EXPECT_NEAR(plane({0, 0, 2, 1}, 1, 0, 0, 90, 0, {0, 0, -1}, 0, {0.5f, 0.5f, 0.5f, 1}).x, 0.5f, 1e-5f);
    // Exponent 128 on the axis: cos = 1, still full.
    EXPECT_NEAR(plane({0, 0, 2, 1}, 1, 0, 0, 45, 128, {0, 0, -1}, 0, {0.5f, 0.5f, 0.5f, 1}).x, 0.5f, 1e-5f);
    // Exponent 128 slightly off axis: cos^128 falls off fast.
    Vec3 off = plane({0.3f, 0, 2, 1}, 1, 0, 0, 45, 128, {0, 0, -1}, 0, {1, 1, 1, 1});
    EXPECT_LT(off.x, 0.5f);
    EXPECT_GT(off.x, 0.f);
    // Cutoff 0: only the exact axis is lit; the pixel centre is off it, so dark.
    EXPECT_NEAR(plane({0.2f, 0, 2, 1}, 1, 0, 0, 0, 0, {0, 0, -1}, 0, {1, 1, 1, 1}).x, 0.f, 1e-6f);
}

TEST(ExtremeCases, ShininessLimitsAndIntensitiesAboveOne) {
    // Shininess 0: GL's (R.V)^0 = 1 wherever N.L > 0, so specular adds S_L S_m fully.
    Vec3 s0 = plane({3, 0, 2, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 0, {0, 0, 0, 1}, {0.25f, 0.25f, 0.25f, 1});
    EXPECT_NEAR(s0.x, 0.25f, 1e-5f);
    // Shininess 128 away from the mirror direction: nearly nothing.
    Vec3 s128 = plane({3, 0, 2, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 128, {0, 0, 0, 1}, {0.25f, 0.25f, 0.25f, 1});
    EXPECT_LT(s128.x, 1e-4f);
    // A light of intensity 4: the local result clamps to 1, as GL does.
    Vec3 bright = plane({0, 0, 2, 1}, 1, 0, 0, 180, 0, {0, 0, -1}, 0, {4, 4, 4, 1});
    EXPECT_FLOAT_EQ(bright.x, 1.f);
}
