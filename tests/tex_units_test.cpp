// Texture units beyond the one-unit path: texgen (OBJECT_LINEAR, EYE_LINEAR,
// SPHERE_MAP, NORMAL_MAP, REFLECTION_MAP), TexMat, cube maps, several units
// in order, and TexEnvCombine. Expected values are worked out by hand from
// the GL 2.1 spec (section 2.11.4 for texgen, table 3.21 for cube faces,
// tables 3.24/3.25 for the combiner), not from the code.
#include "core/render/tex_units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <osg/MatrixTransform>
#include <osg/TexEnv>
#include <osg/TexEnvCombine>
#include <osg/TexGen>
#include <osg/TexMat>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>

#include "tests/test_util.h"

using namespace specula;

namespace {

/// A w x h RGB byte image whose texel (x, y) is colour(x, y).
template <class F>
osg::ref_ptr<osg::Image> image(int w, int h, F colour) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(w, h, 1, GL_RGB, GL_UNSIGNED_BYTE);
    img->setInternalTextureFormat(GL_RGB);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            osg::Vec3 c = colour(x, y);
            unsigned char* p = img->data(unsigned(x), unsigned(y));
            p[0] = (unsigned char)std::lround(c.x() * 255);
            p[1] = (unsigned char)std::lround(c.y() * 255);
            p[2] = (unsigned char)std::lround(c.z() * 255);
        }
    return img;
}

osg::ref_ptr<osg::Texture2D> nearest2D(osg::Image* img, osg::Texture::WrapMode wrap = osg::Texture::REPEAT) {
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(img);
    t->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    t->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    t->setResizeNonPowerOfTwoHint(false);
    t->setWrap(osg::Texture::WRAP_S, wrap);
    t->setWrap(osg::Texture::WRAP_T, wrap);
    return t;
}

/// An 8 x 8 texture whose texel (x, y) is (x/8 + 1/16, y/8 + 1/16, 0.5): the
/// colour names the texel.
osg::ref_ptr<osg::Texture2D> gridTexture() {
    return nearest2D(image(8, 8, [](int x, int y) { return osg::Vec3(x / 8.f + 1 / 16.f, y / 8.f + 1 / 16.f, 0.5f); }));
}

/// The texel of gridTexture() at (s, t) (REPEAT, NEAREST).
Vec3 gridTexel(double s, double t) {
    auto idx = [](double c) {
        double f = c - std::floor(c);
        return std::min(7, int(std::floor(f * 8)));
    };
    auto q = [](float v) { return std::round(v * 255.f) / 255.f; };  // the 8-bit texel
    return {q(idx(s) / 8.f + 1 / 16.f), q(idx(t) / 8.f + 1 / 16.f), q(0.5f)};
}

/// World (x, y) of pixel (i, j)'s centre on the plane z = 0 for test::topView(n).
void pixelPoint(int n, int i, int j, double& x, double& y) {
    x = (i + 0.5) / n * 2 - 1;
    y = 1 - (j + 0.5) / n * 2;
}

void expectRgb(Vec3 got, Vec3 want, float tol, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tol) << what;
    EXPECT_NEAR(got.y, want.y, tol) << what;
    EXPECT_NEAR(got.z, want.z, tol) << what;
}

osg::ref_ptr<osg::Geode> unlitQuad(bool texCoords = false) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    if (!texCoords) g->setTexCoordArray(0, nullptr);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    test::setUnlit(geode.get());
    return geode;
}

}  // namespace

// OBJECT_LINEAR: s = 0.25 x + 0.5, t = 0.5 y + 0.25 (planes in the
// drawable's own coordinates). The geometry has no texture coordinates.
TEST(TexUnits, ObjectLinearTexGenCoordinates) {
    osg::ref_ptr<osg::Geode> geode = unlitQuad();
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, gridTexture().get());
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(osg::TexGen::OBJECT_LINEAR);
    tg->setPlane(osg::TexGen::S, osg::Plane(0.25, 0, 0, 0.5));
    tg->setPlane(osg::TexGen::T, osg::Plane(0, 0.5, 0, 0.25));
    ss->setTextureAttributeAndModes(0, tg.get());
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    const int n = 16;
    test::TraceScene ts(geode.get(), test::topView(n));
    EXPECT_TRUE(ts.scene().features.texGen);
    for (int j = 0; j < n; j += 3)
        for (int i = 0; i < n; i += 3) {
            double x, y;
            pixelPoint(n, i, j, x, y);
            expectRgb(ts.pixel(i, j), gridTexel(0.25 * x + 0.5, 0.5 * y + 0.25), 1e-3f,
                      "pixel " + std::to_string(i) + "," + std::to_string(j));
        }
}

// EYE_LINEAR from a StateSet: OSG loads the drawable's modelview before it
// applies the TexGen, so GL's eye plane p M^-1 meets eye coordinates M v:
// s = p . v in the drawable's own coordinates, also under a transform.
// Here the quad is [-0.5, 0.5]^2 scaled by 2: object x = world x / 2.
TEST(TexUnits, EyeLinearPlanesActInTheDrawablesFrame) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-0.5f, -0.5f, 0.5f, 0.5f, 0);
    g->setTexCoordArray(0, nullptr);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    osg::ref_ptr<osg::MatrixTransform> xf = new osg::MatrixTransform(osg::Matrix::scale(2, 2, 1));
    xf->addChild(geode.get());
    test::setUnlit(xf.get());
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, gridTexture().get());
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(osg::TexGen::EYE_LINEAR);
    tg->setPlane(osg::TexGen::S, osg::Plane(1, 0, 0, 0.5));
    tg->setPlane(osg::TexGen::T, osg::Plane(0, -1, 0, 0.5));
    ss->setTextureAttributeAndModes(0, tg.get());
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    const int n = 16;
    test::TraceScene ts(xf.get(), test::topView(n));
    for (int j = 1; j < n; j += 3)
        for (int i = 1; i < n; i += 3) {
            double x, y;
            pixelPoint(n, i, j, x, y);
            expectRgb(ts.pixel(i, j), gridTexel(x / 2 + 0.5, -y / 2 + 0.5), 1e-3f,
                      "pixel " + std::to_string(i) + "," + std::to_string(j));
        }
}

// TexMat on array coordinates: (s, t) -> (2 s + 0.25, t) (row vector times
// matrix, as OSG applies it); the quad's uvs run 0..1 over [-1, 1]^2.
TEST(TexUnits, TexMatTransformsCoordinates) {
    osg::ref_ptr<osg::Geode> geode = unlitQuad(true);
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, gridTexture().get());
    ss->setTextureAttribute(0, new osg::TexMat(osg::Matrix::scale(2, 1, 1) * osg::Matrix::translate(0.25, 0, 0)));
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    const int n = 16;
    test::TraceScene ts(geode.get(), test::topView(n));
    for (int j = 0; j < n; j += 5)
        for (int i = 0; i < n; ++i) {
            double x, y;
            pixelPoint(n, i, j, x, y);
            const double s = (x + 1) / 2, t = (y + 1) / 2;
            expectRgb(ts.pixel(i, j), gridTexel(2 * s + 0.25, t), 1e-3f, "pixel " + std::to_string(i));
        }
}

// SPHERE_MAP on a flat quad facing the camera: eye-space u = unit(x, y, -1)
// (eye at the origin of eye space), n = (0, 0, 1), r = u - 2 n (n.u) =
// (ux, uy, -uz), m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), s = rx/m + 1/2.
TEST(TexUnits, SphereMapCoordinates) {
    osg::ref_ptr<osg::Geode> geode = unlitQuad();
    osg::StateSet* ss = geode->getOrCreateStateSet();
    test::mapWithTexgen(ss, gridTexture().get(), osg::TexGen::SPHERE_MAP);
    const int n = 16;
    test::TraceScene ts(geode.get(), test::topView(n));
    int distinct = 0;
    Vec3 first = ts.pixel(0, 0);
    for (int j = 0; j < n; j += 3)
        for (int i = 0; i < n; i += 3) {
            double x, y;
            pixelPoint(n, i, j, x, y);
            const double len = std::sqrt(x * x + y * y + 1);
            const double ux = x / len, uy = y / len, uz = -1 / len;
            const double rx = ux, ry = uy, rz = -uz;
            const double m = 2 * std::sqrt(rx * rx + ry * ry + (rz + 1) * (rz + 1));
            const Vec3 got = ts.pixel(i, j);
            expectRgb(got, gridTexel(rx / m + 0.5, ry / m + 0.5), 1e-3f,
                      "pixel " + std::to_string(i) + "," + std::to_string(j));
            if (std::fabs(got.x - first.x) + std::fabs(got.y - first.y) > 0.01f) ++distinct;
        }
    EXPECT_GT(distinct, 4);  // the map varies over the quad
    // The formula itself, at the centre and at 45 degrees off axis.
    Vec2 c = sphereMapCoords(Vec3(0, 0, -1), Vec3(0, 0, 1));
    EXPECT_NEAR(c.x, 0.5f, 1e-6f);
    EXPECT_NEAR(c.y, 0.5f, 1e-6f);
    // u = (1, 0, 0) grazing, n = (0, 0, 1): r = (1, 0, 0), m = 2 sqrt(2).
    c = sphereMapCoords(Vec3(1, 0, 0), Vec3(0, 0, 1));
    EXPECT_NEAR(c.x, 1 / (2 * std::sqrt(2.f)) + 0.5f, 1e-6f);
}

// GL 2.1 table 3.21, face by face, and the seams (ties go to X, then Y).
TEST(TexUnits, CubeFaceSelectionAndCoordinates) {
    struct Case {
        Vec3 r;
        int face;
        float s, t;
    };
    const Case cases[] = {
        // +X: sc = -rz, tc = -ry, ma = rx: (1, 0.5, -0.25) -> s = (0.25 + 1)/2, t = (-0.5 + 1)/2
        {{1, 0.5f, -0.25f}, 0, 0.625f, 0.25f},
        // -X: sc = rz, tc = -ry: (-2, 1, 1) -> s = (0.5 + 1)/2, t = (-0.5 + 1)/2
        {{-2, 1, 1}, 1, 0.75f, 0.25f},
        // +Y: sc = rx, tc = rz: (0.5, 1, -0.5) -> (0.75, 0.25)
        {{0.5f, 1, -0.5f}, 2, 0.75f, 0.25f},
        // -Y: sc = rx, tc = -rz: (0.5, -1, -0.5) -> (0.75, 0.75)
        {{0.5f, -1, -0.5f}, 3, 0.75f, 0.75f},
        // +Z: sc = rx, tc = -ry: (-0.5, 0.25, 1) -> (0.25, 0.375)
        {{-0.5f, 0.25f, 1}, 4, 0.25f, 0.375f},
        // -Z: sc = -rx, tc = -ry: (-0.5, 0.25, -1) -> (0.75, 0.375)
        {{-0.5f, 0.25f, -1}, 5, 0.75f, 0.375f},
        // Seams: |x| = |y| goes to X, |y| = |z| to Y; the edge coordinate is 0 or 1.
        {{1, 1, 0}, 0, 0.5f, 0.f},
        {{0, -1, 1}, 3, 0.5f, 0.f},
    };
    for (const Case& c : cases) {
        Vec2 st;
        const int face = cubeFace(c.r, st);
        EXPECT_EQ(face, c.face) << c.r.x << "," << c.r.y << "," << c.r.z;
        EXPECT_NEAR(st.x, c.s, 1e-6f) << c.r.x << "," << c.r.y << "," << c.r.z;
        EXPECT_NEAR(st.y, c.t, 1e-6f) << c.r.x << "," << c.r.y << "," << c.r.z;
    }
}

namespace {

const osg::Vec3 kFaceColours[6] = {{1, 0, 0}, {0, 1, 1}, {0, 1, 0}, {1, 0, 1}, {0, 0, 1}, {1, 1, 0}};

/// A cube map whose face f is 4 x 4 of kFaceColours[f], except texel (0, 0)
/// of +Z, which is grey (the corner at s, t near 0).
osg::ref_ptr<osg::TextureCubeMap> faceCube() {
    osg::ref_ptr<osg::TextureCubeMap> cube = new osg::TextureCubeMap;
    for (unsigned f = 0; f < 6; ++f)
        cube->setImage(f, image(4, 4, [f](int x, int y) {
                           return f == 4 && x == 0 && y == 0 ? osg::Vec3(0.5f, 0.5f, 0.5f) : kFaceColours[f];
                       }));
    cube->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    cube->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    cube->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    cube->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    return cube;
}

Vec3 faceColour(int f) {
    return {kFaceColours[f].x(), kFaceColours[f].y(), kFaceColours[f].z()};
}

}  // namespace

// NORMAL_MAP with a cube map on a sphere seen from +Z: eye-space normals
// (eye space is world space for this camera) pick the face of their major axis.
TEST(TexUnits, CubeMapNormalMapPicksFaces) {
    osg::ref_ptr<osg::Geometry> g = test::makeSphere({0, 0, 0}, 0.8f, 48, 24);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    test::setUnlit(geode.get());
    osg::StateSet* ss = geode->getOrCreateStateSet();
    test::mapWithTexgen(ss, faceCube().get(), osg::TexGen::NORMAL_MAP);
    RenderSettings s = test::topView(32);
    s.camera.eye = Vec3(0, 0, 3);
    s.camera.fovyDeg = 40;
    test::TraceScene ts(geode.get(), s);
    EXPECT_TRUE(ts.scene().features.cubeMaps);
    // Centre: n = +Z (face 4); towards the right limb n -> +X, the top limb +Y.
    expectRgb(ts.towards({0.05f, 0.05f, 0.8f}), faceColour(4), 1e-3f, "centre");
    expectRgb(ts.towards({0.79f, 0.f, 0.05f}), faceColour(0), 1e-3f, "right limb");
    expectRgb(ts.towards({-0.79f, 0.f, 0.05f}), faceColour(1), 1e-3f, "left limb");
    expectRgb(ts.towards({0.f, 0.79f, 0.05f}), faceColour(2), 1e-3f, "top limb");
    expectRgb(ts.towards({0.f, -0.79f, 0.05f}), faceColour(3), 1e-3f, "bottom limb");
}

// REFLECTION_MAP with a cube map on a flat quad facing the camera: r =
// (ux, uy, -uz) points back to +Z, so the whole quad shows face +Z; at a
// point (x, y) the +Z face's (s, t) = ((rx/rz + 1)/2, (-ry/rz + 1)/2) =
// ((x + 1)/2, (1 - y)/2): the grey texel (0, 0) sits at the top left corner.
TEST(TexUnits, CubeMapReflectionMapCoordinates) {
    osg::ref_ptr<osg::Geode> geode = unlitQuad();
    osg::StateSet* ss = geode->getOrCreateStateSet();
    test::mapWithTexgen(ss, faceCube().get(), osg::TexGen::REFLECTION_MAP);
    const int n = 16;
    test::TraceScene ts(geode.get(), test::topView(n));
    for (int j = 0; j < n; j += 2)
        for (int i = 0; i < n; i += 2) {
            double x, y;
            pixelPoint(n, i, j, x, y);
            const bool corner = (x + 1) / 2 < 0.25 && (1 - y) / 2 < 0.25;
            expectRgb(ts.pixel(i, j), corner ? Vec3(0.5f, 0.5f, 0.5f) : faceColour(4), 2e-3f,
                      "pixel " + std::to_string(i) + "," + std::to_string(j));
        }
}

// Combiner arithmetic, function by function (GL 2.1 tables 3.24, 3.25):
// Arg0 = texel, Arg1 = previous, Arg2 = constant unless said otherwise.
TEST(TexUnits, CombinerArithmetic) {
    const Vec4 prim{0.9f, 0.1f, 0.5f, 0.7f}, prev{0.2f, 0.4f, 0.6f, 0.8f}, tex{0.5f, 0.25f, 1.f, 0.5f},
        k{0.25f, 0.75f, 0.5f, 0.25f};
    const Vec4 units[8] = {{0.1f, 0.2f, 0.3f, 0.4f}, {0.6f, 0.7f, 0.8f, 0.9f}};
    auto make = [](CombineFunc f, CombineFunc fa) {
        TexCombine c;
        c.rgb = f;
        c.alpha = fa;
        c.rgbArg[0] = {uint8_t(CombineSource::Texture), CombineOperand::SrcColor};
        c.rgbArg[1] = {uint8_t(CombineSource::Previous), CombineOperand::SrcColor};
        c.rgbArg[2] = {uint8_t(CombineSource::Constant), CombineOperand::SrcColor};
        c.alphaArg[0] = {uint8_t(CombineSource::Texture), CombineOperand::SrcAlpha};
        c.alphaArg[1] = {uint8_t(CombineSource::Previous), CombineOperand::SrcAlpha};
        c.alphaArg[2] = {uint8_t(CombineSource::Constant), CombineOperand::SrcAlpha};
        return c;
    };
    struct Case {
        const char* name;
        CombineFunc f;
        Vec4 want;
    };
    const Case cases[] = {
        {"REPLACE", CombineFunc::Replace, {0.5f, 0.25f, 1.f, 0.5f}},
        {"MODULATE", CombineFunc::Modulate, {0.1f, 0.1f, 0.6f, 0.4f}},
        // ADD: 0.7, 0.65, 1.6 -> 1; alpha 1.3 -> 1
        {"ADD", CombineFunc::Add, {0.7f, 0.65f, 1.f, 1.f}},
        // ADD_SIGNED: a0 + a1 - 0.5: 0.2, 0.15, 1.1 -> 1; alpha 0.8
        {"ADD_SIGNED", CombineFunc::AddSigned, {0.2f, 0.15f, 1.f, 0.8f}},
        // INTERPOLATE: a0 a2 + a1 (1 - a2): .5*.25+.2*.75, .25*.75+.4*.25, 1*.5+.6*.5; alpha .5*.25+.8*.75
        {"INTERPOLATE", CombineFunc::Interpolate, {0.275f, 0.2875f, 0.8f, 0.725f}},
        // SUBTRACT: 0.3, -0.15 -> 0, 0.4; alpha -0.3 -> 0
        {"SUBTRACT", CombineFunc::Subtract, {0.3f, 0.f, 0.4f, 0.f}},
    };
    for (const Case& c : cases) {
        const Vec4 got = applyCombine(make(c.f, c.f), prim, prev, tex, k, units);
        EXPECT_NEAR(got.x, c.want.x, 1e-5f) << c.name;
        EXPECT_NEAR(got.y, c.want.y, 1e-5f) << c.name;
        EXPECT_NEAR(got.z, c.want.z, 1e-5f) << c.name;
        EXPECT_NEAR(got.w, c.want.w, 1e-5f) << c.name;
    }
    // DOT3_RGB: 4 ((.5-.5)(.2-.5) + (.25-.5)(.4-.5) + (1-.5)(.6-.5)) = 4 (0 + .025 + .05) = 0.3
    // in r, g, b; alpha from the alpha function (MODULATE: 0.4).
    Vec4 got = applyCombine(make(CombineFunc::Dot3Rgb, CombineFunc::Modulate), prim, prev, tex, k, units);
    EXPECT_NEAR(got.x, 0.3f, 1e-5f);
    EXPECT_NEAR(got.z, 0.3f, 1e-5f);
    EXPECT_NEAR(got.w, 0.4f, 1e-5f);
    // DOT3_RGBA: the dot product in alpha too, COMBINE_ALPHA ignored.
    got = applyCombine(make(CombineFunc::Dot3Rgba, CombineFunc::Replace), prim, prev, tex, k, units);
    EXPECT_NEAR(got.y, 0.3f, 1e-5f);
    EXPECT_NEAR(got.w, 0.3f, 1e-5f);
    // Scales: MODULATE x2 in rgb (0.2, 0.2, 1.2 -> 1), x4 in alpha (1.6 -> 1);
    TexCombine sc = make(CombineFunc::Modulate, CombineFunc::Modulate);
    sc.rgbScale = 2;
    sc.alphaScale = 4;
    got = applyCombine(sc, prim, prev, tex, k, units);
    EXPECT_NEAR(got.x, 0.2f, 1e-5f);
    EXPECT_NEAR(got.z, 1.f, 1e-5f);
    EXPECT_NEAR(got.w, 1.f, 1e-5f);
    // Operands and the other sources: REPLACE with ONE_MINUS_SRC_COLOR of
    // PRIMARY_COLOR (0.1, 0.9, 0.5), SRC_ALPHA of TEXTURE1 in alpha (0.9),
    // and SRC_ALPHA replicated into rgb (CONSTANT's 0.25).
    TexCombine op = make(CombineFunc::Replace, CombineFunc::Replace);
    op.rgbArg[0] = {uint8_t(CombineSource::Primary), CombineOperand::OneMinusSrcColor};
    op.alphaArg[0] = {uint8_t(uint8_t(CombineSource::Texture0) + 1), CombineOperand::SrcAlpha};
    got = applyCombine(op, prim, prev, tex, k, units);
    EXPECT_NEAR(got.x, 0.1f, 1e-5f);
    EXPECT_NEAR(got.y, 0.9f, 1e-5f);
    EXPECT_NEAR(got.w, 0.9f, 1e-5f);
    op.rgbArg[0] = {uint8_t(CombineSource::Constant), CombineOperand::SrcAlpha};
    op.alphaArg[0] = {uint8_t(CombineSource::Texture0), CombineOperand::OneMinusSrcAlpha};
    got = applyCombine(op, prim, prev, tex, k, units);
    EXPECT_NEAR(got.y, 0.25f, 1e-5f);
    EXPECT_NEAR(got.w, 0.6f, 1e-5f);
}

namespace {

osg::ref_ptr<osg::Texture2D> solid(osg::Vec3 c) {
    return nearest2D(image(1, 1, [c](int, int) { return c; }));
}

/// The unlit white quad with texture units as given; the centre pixel's colour.
Vec3 centreWith(const std::function<void(osg::StateSet*)>& setup) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    g->setTexCoordArray(1, g->getTexCoordArray(0));
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    test::setUnlit(geode.get());
    test::setOverallColor(g.get(), {0.5f, 0.5f, 0.5f, 1});
    setup(geode->getOrCreateStateSet());
    test::TraceScene ts(geode.get(), test::topView(4));
    return ts.pixel(2, 2);
}

}  // namespace

// Two units, applied in unit order to the geometry colour (0.5, 0.5, 0.5):
// unit 0 MODULATE A = (0.8, 0.4, 0.2), unit 1 ADD B = (0.1, 0.2, 0.3):
// 0.5 A + B = (0.5, 0.4, 0.4). Swapped environments: (0.5 + B) A = (0.48, 0.28, 0.16).
TEST(TexUnits, TwoUnitsApplyInUnitOrder) {
    const osg::Vec3 a(0.8f, 0.4f, 0.2f), b(0.1f, 0.2f, 0.3f);
    Vec3 got = centreWith([&](osg::StateSet* ss) {
        ss->setTextureAttributeAndModes(0, solid(a).get());
        ss->setTextureAttributeAndModes(1, solid(b).get());
        ss->setTextureAttribute(1, new osg::TexEnv(osg::TexEnv::ADD));
    });
    expectRgb(got, {0.5f, 0.4f, 0.4f}, 3e-3f, "MODULATE then ADD");
    got = centreWith([&](osg::StateSet* ss) {
        ss->setTextureAttributeAndModes(0, solid(b).get());
        ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::ADD));
        ss->setTextureAttributeAndModes(1, solid(a).get());
    });
    expectRgb(got, {0.48f, 0.28f, 0.16f}, 3e-3f, "ADD then MODULATE");
}

// TexEnvCombine on unit 1 reading unit 0's result (PREVIOUS), its own
// texel and the primary colour: INTERPOLATE(PREVIOUS, TEXTURE, PRIMARY)
// with unit 0 REPLACE A: A * 0.5 + B * 0.5, scaled by RGB_SCALE 2:
// (0.9, 0.6, 0.5) (clamped: none above 1).
TEST(TexUnits, CombinerOnSecondUnit) {
    const osg::Vec3 a(0.8f, 0.4f, 0.2f), b(0.1f, 0.2f, 0.3f);
    Vec3 got = centreWith([&](osg::StateSet* ss) {
        ss->setTextureAttributeAndModes(0, solid(a).get());
        ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
        ss->setTextureAttributeAndModes(1, solid(b).get());
        osg::ref_ptr<osg::TexEnvCombine> c = new osg::TexEnvCombine;
        c->setCombine_RGB(osg::TexEnvCombine::INTERPOLATE);
        c->setSource0_RGB(osg::TexEnvCombine::PREVIOUS);
        c->setSource1_RGB(osg::TexEnvCombine::TEXTURE);
        c->setSource2_RGB(osg::TexEnvCombine::PRIMARY_COLOR);
        c->setOperand2_RGB(osg::TexEnvCombine::SRC_COLOR);
        c->setScale_RGB(2);
        ss->setTextureAttribute(1, c.get());
    });
    expectRgb(got, {0.9f, 0.6f, 0.5f}, 4e-3f, "INTERPOLATE x2");
}

// DOT3_RGB as bump lighting: unit 0 a normal-map texel (0.5, 0.5, 1) =
// normal (0, 0, 1), unit 1 DOT3_RGB of PREVIOUS with the CONSTANT light
// direction encoded as (0.5, 0.5 + 0.5 sin 30, 0.5 + 0.5 cos 30):
// 4 (0 + 0 + 0.5 * 0.5 cos 30) = cos 30 = 0.866 in r, g, b.
TEST(TexUnits, Dot3BumpLighting) {
    Vec3 got = centreWith([&](osg::StateSet* ss) {
        ss->setTextureAttributeAndModes(0, solid({0.5f, 0.5f, 1.f}).get());
        ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
        ss->setTextureAttributeAndModes(1, solid({0, 0, 0}).get());
        osg::ref_ptr<osg::TexEnvCombine> c = new osg::TexEnvCombine;
        c->setCombine_RGB(osg::TexEnvCombine::DOT3_RGB);
        c->setSource0_RGB(osg::TexEnvCombine::PREVIOUS);
        c->setSource1_RGB(osg::TexEnvCombine::CONSTANT);
        const float h = 0.5f;
        c->setConstantColor({0.5f, h + h * std::sin(float(M_PI) / 6), h + h * std::cos(float(M_PI) / 6), 1});
        ss->setTextureAttribute(1, c.get());
    });
    // The 8-bit texel 255 is 1.0, 128 is 0.50196: 4 ((.50196-.5)(.5-.5) ... ) within 0.01.
    expectRgb(got, Vec3(std::cos(float(M_PI) / 6)), 0.01f, "DOT3");
}

// A cube-mapped (REFLECTION_MAP) sphere of radius 0.5 seen directly and in a
// flat mirror: the lookup's footprint comes from the ray cone. At the
// sphere's centre the reflected vector points along a face's axis, where a
// turn by alpha moves s by alpha / 2: footprint = alpha * size / 2 texels,
// alpha = gamma + 2 kappa W, kappa = 1 / r = 2 (the vertex normals of a
// sphere turn by exactly 1/r per unit length), W = gamma * path length and
// gamma = 2 tan(fovy / 2) / height. Directly the path is 2.5; through the
// mirror 1 + 3.5 = 4.5, so the mirror's view is filtered coarser.
TEST(TexUnits, MirroredCubeMapGetsTheConeFootprint) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 0.5f, 96, 48).get());
    test::setUnlit(ball.get());
    osg::StateSet* ss = ball->getOrCreateStateSet();
    osg::ref_ptr<osg::TextureCubeMap> cube = faceCube();
    cube->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    ss->setTextureAttributeAndModes(0, cube.get());
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(osg::TexGen::REFLECTION_MAP);
    ss->setTextureAttributeAndModes(0, tg.get());
    root->addChild(ball.get());
    osg::ref_ptr<osg::Geode> mirror =
        test::geodeOf(test::makeQuad4({-2, -4, -2}, {2, -4, -2}, {2, -4, 2}, {-2, -4, 2}, {0, 1, 0}).get());
    mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
    root->addChild(mirror.get());
    const int n = 33;
    const float fovy = 20;
    const double gamma = 2 * std::tan(fovy / 2 * M_PI / 180) / n;
    auto lodAt = [&](Vec3 center, int rayIndex) {
        RenderSettings s;
        s.width = s.height = n;
        s.threads = 1;
        s.depth = 2;
        s.mip = MipMode::Trilinear;
        s.camera.eye = Vec3d(0, -3, 0);
        s.camera.center = Vec3d(center.x, center.y, center.z);
        s.camera.up = Vec3(0, 0, 1);
        s.camera.fovyDeg = fovy;
        test::TraceScene ts(root.get(), s);
        test::Recorder rec;
        ts.pixel(n / 2, n / 2, &rec);
        EXPECT_GT(int(rec.rays.size()), rayIndex);
        if (int(rec.rays.size()) <= rayIndex) return 0.f;
        EXPECT_TRUE(rec.rays[size_t(rayIndex)].local.textured);
        return rec.rays[size_t(rayIndex)].local.lod;
    };
    auto expected = [&](double path) { return std::log2((gamma + 2 * 2 * gamma * path) * 4 / 2); };
    const float direct = lodAt({0, 0, 0}, 0), mirrored = lodAt({0, -4, 0}, 1);
    EXPECT_NEAR(direct, expected(2.5), 0.05);
    EXPECT_NEAR(mirrored, expected(4.5), 0.05);
    EXPECT_GT(mirrored, direct + 0.5f);
}

// A sphere-mapped ball seen in a flat mirror shows what a camera at the
// mirror image of the eye (looking along the reflected view, with the
// reflected up) sees of it, flipped left to right: pixel (i, j) through the
// mirror is pixel (n - 1 - i, j) of that camera's own render. With the
// camera's frame instead, the reflected rays arrive looking back at the
// camera and the lookups fall on the map's rim.
TEST(TexUnits, SphereMapSeenInAMirrorIsTheMirrorImageCamerasView) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 0.5f, 64, 32).get());
    test::setUnlit(ball.get());
    osg::StateSet* ss = ball->getOrCreateStateSet();
    osg::ref_ptr<osg::Texture2D> ramp =
        new osg::Texture2D(image(64, 64, [](int x, int y) { return osg::Vec3(x / 63.f, y / 63.f, 0.5f); }));
    ramp->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR);
    ramp->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    ramp->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    ramp->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    ss->setTextureAttributeAndModes(0, ramp.get());
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(osg::TexGen::SPHERE_MAP);
    ss->setTextureAttributeAndModes(0, tg.get());
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    osg::ref_ptr<osg::Group> direct = new osg::Group;
    direct->addChild(ball.get());
    root->addChild(ball.get());
    // A black mirror in the plane y = 4 facing the camera: it adds nothing of its own.
    osg::ref_ptr<osg::Geode> mirror =
        test::geodeOf(test::makeQuad4({-6, 4, -6}, {-6, 4, 6}, {6, 4, 6}, {6, 4, -6}, {0, -1, 0}).get());
    mirror->getOrCreateStateSet()->setAttributeAndModes(test::makeMaterial({0, 0, 0, 1}, {0, 0, 0, 1}).get());
    mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
    root->addChild(mirror.get());
    const int n = 48;
    auto view = [&](Vec3 eye, Vec3 center, int depth) {
        RenderSettings s;
        s.width = s.height = n;
        s.threads = 1;
        s.depth = depth;
        s.mip = MipMode::Off;
        s.camera.eye = Vec3d(eye.x, eye.y, eye.z);
        s.camera.center = Vec3d(center.x, center.y, center.z);
        s.camera.up = Vec3(0, 0, 1);
        s.camera.fovyDeg = 20;
        return s;
    };
    // The eye at y = 1 looks at the mirror; its mirror image is at y = 7, looking back at the ball.
    test::TraceScene inMirror(root.get(), view({0, 1, 0}, {0, 4, 0}, 1));
    test::TraceScene virtualCamera(direct.get(), view({0, 7, 0}, {0, 0, 0}, 0));
    int onBall = 0, differ = 0;
    float worst = 0;
    const Vec3 bg = virtualCamera.scene().background;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const Vec3 want = virtualCamera.pixel(n - 1 - i, j), got = inMirror.pixel(i, j);
            if (length(want - bg) < 1e-6f) continue;
            ++onBall;
            const Vec3 e = got - want;
            const float d = std::max(std::fabs(e.x), std::max(std::fabs(e.y), std::fabs(e.z)));
            if (d > 0.02f) ++differ;
            worst = std::max(worst, d);
        }
    ASSERT_GT(onBall, n * n / 10) << "the ball should fill a good part of the view";
    EXPECT_LE(differ, onBall / 50) << differ << " of " << onBall << " ball pixels differ by more than 0.02 (worst "
                                   << worst << ")";
}
