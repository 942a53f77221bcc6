// Textures as GL 2.1 shows them (docs/rendering-model.md, section 6): wrap modes, filters,
// the texture environment per base format, and every image layout OSG loads.
// Expected values are worked out by hand in the comments, from the GL 2.1
// spec (sections 3.8.7-3.8.8, tables 3.15, 3.22, 3.23), not from the code.
#include <gtest/gtest.h>

#include <cstring>
#include <osg/TexEnv>
#include <osg/Texture2D>
#include <osgDB/ReadFile>
#include <osgDB/WriteFile>

#include "core/base/error.h"
#include "core/render/texture_sampling.h"
#include "core/texture/texture_convert.h"
#include "eval/report.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

osg::ref_ptr<osg::Image> floatImage(int w, int h, GLenum pf, const std::vector<float>& v, GLint internal) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(w, h, 1, pf, GL_FLOAT);
    std::memcpy(img->data(), v.data(), v.size() * sizeof(float));
    img->setInternalTextureFormat(internal);
    return img;
}

osg::ref_ptr<osg::Image> byteImage(int w, int h, GLenum pf, const std::vector<unsigned char>& v) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(w, h, 1, pf, GL_UNSIGNED_BYTE);
    std::memcpy(img->data(), v.data(), v.size());
    img->setInternalTextureFormat(GLint(pf));
    return img;
}

osg::ref_ptr<osg::Texture2D> makeTexture(osg::Image* img, osg::Texture::FilterMode min, osg::Texture::FilterMode mag) {
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(img);
    t->setFilter(osg::Texture::MIN_FILTER, min);
    t->setFilter(osg::Texture::MAG_FILTER, mag);
    t->setResizeNonPowerOfTwoHint(false);
    t->setWrap(osg::Texture::WRAP_S, osg::Texture::REPEAT);  // OSG's default is CLAMP
    t->setWrap(osg::Texture::WRAP_T, osg::Texture::REPEAT);
    return t;
}

/// A quad over [-1,1]^2 at z = 0 with texture coordinates (u0,v0)..(u1,v1).
osg::ref_ptr<osg::Geometry> uvQuad(float u0, float v0, float u1, float v1) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    auto* uv = new osg::Vec2Array;
    uv->push_back({u0, v0});
    uv->push_back({u1, v0});
    uv->push_back({u1, v1});
    uv->push_back({u0, v1});
    g->setTexCoordArray(0, uv);
    return g;
}

osg::ref_ptr<osg::Geode> texturedGeode(osg::Geometry* g, osg::Texture2D* tex, osg::TexEnv* env = nullptr) {
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g);
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, tex, osg::StateAttribute::ON);
    if (env) ss->setTextureAttribute(0, env);
    test::setUnlit(geode.get());
    return geode;
}

Texture convert(const osg::Texture2D& t) {
    return convertTexture(t, "test", size_t(1) << 26);
}

void expectTexel(const Vec4& got, Vec4 want, float tol, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tol) << what;
    EXPECT_NEAR(got.y, want.y, tol) << what;
    EXPECT_NEAR(got.z, want.z, tol) << what;
    EXPECT_NEAR(got.w, want.w, tol) << what;
}

// ---- wrap modes ---------------------------------------------------------------

// A 4x4 texture whose red channel depends on the column only and green on
// the row only: c = {0.1, 0.3, 0.6, 0.9}; border colour (0.05, 0.05, 0.25, 1).
// The quad carries s, t from -1 to 2; a 24x24 view puts pixel i's centre at
// s = (i + 0.5) / 8 - 1 (and row j at t = (23 - j + 0.5) / 8 - 1). The
// texture is magnified (half a texel per pixel), so the mag filter applies.
const float kCol[4] = {0.1f, 0.3f, 0.6f, 0.9f};
const int kCols[10] = {0, 3, 7, 8, 9, 14, 15, 16, 17, 23};
//                                 s = -.9375 -.5625 -.0625 .0625 .1875 .8125 .9375 1.0625 1.1875 1.9375
struct WrapCase {
    osg::Texture::WrapMode mode;
    osg::Texture::FilterMode filter;
    float expect[10];
};
const WrapCase kWrapCases[] = {
    // REPEAT: frac(s) * 4 = .25 1.75 3.75 .25 .75 3.25 3.75 .25 .75 3.75
    {osg::Texture::REPEAT, osg::Texture::NEAREST, {.1f, .3f, .9f, .1f, .1f, .9f, .9f, .1f, .1f, .9f}},
    // LINEAR at u - 1/2, indices mod 4: u=.25 -> .25*c3 + .75*c0 = .3; 1.75 -> .75*c1 + .25*c2 = .375;
    // 3.75 -> .75*c3 + .25*c0 = .7; .75 -> .15; 3.25 -> .25*c2 + .75*c3 = .825
    {osg::Texture::REPEAT, osg::Texture::LINEAR, {.3f, .375f, .7f, .3f, .15f, .825f, .7f, .3f, .15f, .7f}},
    // MIRROR: mirrored frac, clamped to [1/8, 7/8]: u = 3.5 2.25 .5 .5 .75 3.25 3.5 3.5 3.25 .5
    {osg::Texture::MIRROR, osg::Texture::NEAREST, {.9f, .6f, .1f, .1f, .1f, .9f, .9f, .9f, .9f, .1f}},
    // u - 1/2 = 3 1.75 0 0 .25 2.75 3 3 2.75 0 -> .9, .25*c1 + .75*c2 = .525, .1, .1, .15, .825, ...
    {osg::Texture::MIRROR, osg::Texture::LINEAR, {.9f, .525f, .1f, .1f, .15f, .825f, .9f, .9f, .825f, .1f}},
    // CLAMP to [0,1]: u = 0 0 0 .25 .75 3.25 3.75 4 4 4; NEAREST at s = 1 takes texel 3.
    {osg::Texture::CLAMP, osg::Texture::NEAREST, {.1f, .1f, .1f, .1f, .1f, .9f, .9f, .9f, .9f, .9f}},
    // LINEAR reaches into the border: u=0 -> .5*b + .5*c0 = .075; .25 -> .25*b + .75*c0 = .0875;
    // 3.75 -> .75*c3 + .25*b = .6875; 4 -> .5*c3 + .5*b = .475
    {osg::Texture::CLAMP,
     osg::Texture::LINEAR,
     {.075f, .075f, .075f, .0875f, .15f, .825f, .6875f, .475f, .475f, .475f}},
    // CLAMP_TO_EDGE to [1/8, 7/8]: u = .5 .5 .5 .5 .75 3.25 3.5 3.5 3.5 3.5
    {osg::Texture::CLAMP_TO_EDGE, osg::Texture::NEAREST, {.1f, .1f, .1f, .1f, .1f, .9f, .9f, .9f, .9f, .9f}},
    {osg::Texture::CLAMP_TO_EDGE, osg::Texture::LINEAR, {.1f, .1f, .1f, .1f, .15f, .825f, .9f, .9f, .9f, .9f}},
    // CLAMP_TO_BORDER to [-1/8, 9/8]: u = -.5 -.5 -.25 .25 .75 3.25 3.75 4.25 4.5 4.5
    {osg::Texture::CLAMP_TO_BORDER, osg::Texture::NEAREST, {.05f, .05f, .05f, .1f, .1f, .9f, .9f, .05f, .05f, .05f}},
    // u=-.5 -> border; -.25 -> .75*b + .25*c0 = .0625; .25 -> .0875; 3.75 -> .6875;
    // 4.25 -> .25*c3 + .75*b = .2625; 4.5 -> border
    {osg::Texture::CLAMP_TO_BORDER,
     osg::Texture::LINEAR,
     {.05f, .05f, .0625f, .0875f, .15f, .825f, .6875f, .2625f, .05f, .05f}},
};

osg::ref_ptr<osg::Image> wrapTestImage() {
    std::vector<float> v;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) v.insert(v.end(), {kCol[x], kCol[y], 0.5f});
    return floatImage(4, 4, GL_RGB, v, GL_RGB);
}

Image renderWrap(osg::Texture::WrapMode s, osg::Texture::WrapMode t, osg::Texture::FilterMode filter) {
    osg::ref_ptr<osg::Texture2D> tex = makeTexture(wrapTestImage().get(), filter, filter);
    tex->setWrap(osg::Texture::WRAP_S, s);
    tex->setWrap(osg::Texture::WRAP_T, t);
    tex->setBorderColor(osg::Vec4d(0.05, 0.05, 0.25, 1));
    osg::ref_ptr<osg::Geode> g = texturedGeode(uvQuad(-1, -1, 2, 2).get(), tex.get());
    return test::renderGraph(g.get(), test::topView(24));
}

const char* filterName(osg::Texture::FilterMode f) {
    return f == osg::Texture::NEAREST ? "NEAREST" : "LINEAR";
}

}  // namespace

TEST(TextureWrap, EachModeAlongSMatchesHandComputedPixels) {
    for (const WrapCase& c : kWrapCases) {
        Image img = renderWrap(c.mode, osg::Texture::REPEAT, c.filter);
        for (int k = 0; k < 10; ++k)
            EXPECT_NEAR(img.at(kCols[k], 11).x, c.expect[k], 1e-4f)
                << "wrap_s mode " << int(c.mode) << " " << filterName(c.filter) << " column " << kCols[k];
    }
}

TEST(TextureWrap, EachModeAlongTMatchesHandComputedPixels) {
    // Same table along t: row j has t = (23 - j + 0.5) / 8 - 1, so column i of the table is row 23 - i.
    for (const WrapCase& c : kWrapCases) {
        Image img = renderWrap(osg::Texture::REPEAT, c.mode, c.filter);
        for (int k = 0; k < 10; ++k)
            EXPECT_NEAR(img.at(11, 23 - kCols[k]).y, c.expect[k], 1e-4f)
                << "wrap_t mode " << int(c.mode) << " " << filterName(c.filter) << " row " << 23 - kCols[k];
    }
}

TEST(TextureWrap, BorderColourFillsTheCornerOutsideBothAxes) {
    Image img = renderWrap(osg::Texture::CLAMP_TO_BORDER, osg::Texture::CLAMP_TO_BORDER, osg::Texture::LINEAR);
    // Pixel (0,0): s = -0.9375, t = 1.9375: outside on both axes.
    EXPECT_NEAR(img.at(0, 0).x, 0.05f, 1e-5f);
    EXPECT_NEAR(img.at(0, 0).y, 0.05f, 1e-5f);
    EXPECT_NEAR(img.at(0, 0).z, 0.25f, 1e-5f);
    // Inside, blue is the texel's 0.5.
    EXPECT_NEAR(img.at(12, 12).z, 0.5f, 1e-5f);
}

TEST(TextureWrap, WrapCoordAndTexelFollowGl) {
    EXPECT_FLOAT_EQ(wrapCoord(2.25f, Wrap::Repeat, 4), 0.25f);
    EXPECT_FLOAT_EQ(wrapCoord(-0.25f, Wrap::Repeat, 4), 0.75f);
    EXPECT_FLOAT_EQ(wrapCoord(-0.25f, Wrap::Mirror, 4), 0.25f);  // floor -1 odd: 1 - 0.75
    EXPECT_FLOAT_EQ(wrapCoord(1.25f, Wrap::Mirror, 4), 0.75f);
    EXPECT_FLOAT_EQ(wrapCoord(2.25f, Wrap::Mirror, 4), 0.25f);
    EXPECT_FLOAT_EQ(wrapCoord(1.5f, Wrap::Clamp, 4), 1.f);
    EXPECT_FLOAT_EQ(wrapCoord(1.5f, Wrap::ClampToEdge, 4), 0.875f);
    EXPECT_FLOAT_EQ(wrapCoord(-1.f, Wrap::ClampToBorder, 4), -0.125f);
    EXPECT_EQ(wrapTexel(-1, 4, Wrap::Repeat), 3);
    EXPECT_EQ(wrapTexel(4, 4, Wrap::ClampToEdge), 3);
    EXPECT_EQ(wrapTexel(4, 4, Wrap::Clamp), -1);
    EXPECT_EQ(wrapTexel(-1, 4, Wrap::ClampToBorder), -1);
    // Huge repeat coordinates stay finite and periodic.
    EXPECT_GE(wrapCoord(3.0e9f, Wrap::Repeat, 4), 0.f);
    EXPECT_LT(wrapCoord(3.0e9f, Wrap::Repeat, 4), 1.f);
}

// ---- texture environment ----------------------------------------------------

namespace {

// Fragment Cf = (0.5, 0.3, 0.2), Af = 0.5 (unlit, OVERALL colour);
// env colour Cc = (0.1, 0.7, 0.4), Ac = 0.6. Textures (1x1, float):
// RGB (0.2, 0.5, 0.9); RGBA the same with At = 0.25; L 0.3; LA 0.3 with
// At = 0.25; A 0.25; I 0.3 (a LUMINANCE image with internal format INTENSITY).
struct EnvFormat {
    const char* name;
    GLenum pixelFormat;
    GLint internal;
    std::vector<float> data;
    BaseFormat base;
};
const EnvFormat kEnvFormats[] = {
    {"RGB", GL_RGB, GL_RGB, {0.2f, 0.5f, 0.9f}, BaseFormat::RGB},
    {"RGBA", GL_RGBA, GL_RGBA, {0.2f, 0.5f, 0.9f, 0.25f}, BaseFormat::RGBA},
    {"L", GL_LUMINANCE, GL_LUMINANCE, {0.3f}, BaseFormat::Luminance},
    {"LA", GL_LUMINANCE_ALPHA, GL_LUMINANCE_ALPHA, {0.3f, 0.25f}, BaseFormat::LuminanceAlpha},
    {"A", GL_ALPHA, GL_ALPHA, {0.25f}, BaseFormat::Alpha},
    {"I", GL_LUMINANCE, GL_INTENSITY, {0.3f}, BaseFormat::Intensity},
};
const osg::TexEnv::Mode kEnvModes[] = {osg::TexEnv::REPLACE, osg::TexEnv::MODULATE, osg::TexEnv::DECAL,
                                       osg::TexEnv::BLEND, osg::TexEnv::ADD};
const char* kEnvModeNames[] = {"REPLACE", "MODULATE", "DECAL", "BLEND", "ADD"};
// Expected Cv [format][mode], from GL 2.1 tables 3.22/3.23:
const Vec3 kEnvRgb[6][5] = {
    // RGB: Ct; Cf*Ct; Ct; Cf(1-Ct) + Cc*Ct = (.5*.8+.1*.2, .3*.5+.7*.5, .2*.1+.4*.9); Cf+Ct clamped
    {{.2f, .5f, .9f}, {.1f, .15f, .18f}, {.2f, .5f, .9f}, {.42f, .5f, .38f}, {.7f, .8f, 1.f}},
    // RGBA: as RGB except DECAL = Cf(1-At) + Ct*At = (.375+.05, .225+.125, .15+.225)
    {{.2f, .5f, .9f}, {.1f, .15f, .18f}, {.425f, .35f, .375f}, {.42f, .5f, .38f}, {.7f, .8f, 1.f}},
    // L: Lt; Cf*Lt; (undefined: Mesa keeps Cf); Cf(1-Lt) + Cc*Lt = (.35+.03, .21+.21, .14+.12); Cf+Lt
    {{.3f, .3f, .3f}, {.15f, .09f, .06f}, {.5f, .3f, .2f}, {.38f, .42f, .26f}, {.8f, .6f, .5f}},
    // LA: colour as L
    {{.3f, .3f, .3f}, {.15f, .09f, .06f}, {.5f, .3f, .2f}, {.38f, .42f, .26f}, {.8f, .6f, .5f}},
    // A: the colour is always Cf
    {{.5f, .3f, .2f}, {.5f, .3f, .2f}, {.5f, .3f, .2f}, {.5f, .3f, .2f}, {.5f, .3f, .2f}},
    // I: as L
    {{.3f, .3f, .3f}, {.15f, .09f, .06f}, {.5f, .3f, .2f}, {.38f, .42f, .26f}, {.8f, .6f, .5f}},
};
// Expected Av [format][mode]:
const float kEnvAlpha[6][5] = {
    {.5f, .5f, .5f, .5f, .5f},         // RGB: Af everywhere
    {.25f, .125f, .5f, .125f, .125f},  // RGBA: At; Af*At; Af; Af*At; Af*At
    {.5f, .5f, .5f, .5f, .5f},         // L: Af
    {.25f, .125f, .5f, .125f, .125f},  // LA: At; Af*At; Af; Af*At; Af*At
    {.25f, .125f, .5f, .125f, .125f},  // A: At; Af*At; (undefined: Af); Af*At; Af*At
    {.3f, .15f, .5f, .53f, .8f},       // I: It; Af*It; Af; Af(1-It) + Ac*It = .35 + .18; Af + It
};
const Vec4 kFragment{0.5f, 0.3f, 0.2f, 0.5f};
const Vec4 kEnvColor{0.1f, 0.7f, 0.4f, 0.6f};

}  // namespace

TEST(TextureEnv, EveryModeAndBaseFormatRendersTheGlTable) {
    for (int f = 0; f < 6; ++f)
        for (int m = 0; m < 5; ++m) {
            const EnvFormat& ef = kEnvFormats[f];
            osg::ref_ptr<osg::Image> img = floatImage(1, 1, ef.pixelFormat, ef.data, ef.internal);
            osg::ref_ptr<osg::Texture2D> tex = makeTexture(img.get(), osg::Texture::LINEAR, osg::Texture::LINEAR);
            osg::ref_ptr<osg::TexEnv> env = new osg::TexEnv(kEnvModes[m]);
            env->setColor(osg::Vec4(kEnvColor.x, kEnvColor.y, kEnvColor.z, kEnvColor.w));
            osg::ref_ptr<osg::Geometry> quad = uvQuad(0, 0, 1, 1);
            test::setOverallColor(quad.get(), osg::Vec4(kFragment.x, kFragment.y, kFragment.z, kFragment.w));
            osg::ref_ptr<osg::Geode> g = texturedGeode(quad.get(), tex.get(), env.get());
            test::TraceScene ts(g.get(), test::topView(4));
            ASSERT_EQ(ts.scene().textures.size(), 1u);
            EXPECT_EQ(ts.scene().textures[0].baseFormat, ef.base) << ef.name;
            Vec3 c = ts.pixel(2, 2);
            const Vec3 want = kEnvRgb[f][m];
            const std::string what = std::string(ef.name) + " " + kEnvModeNames[m];
            EXPECT_NEAR(c.x, want.x, 1e-5f) << what;
            EXPECT_NEAR(c.y, want.y, 1e-5f) << what;
            EXPECT_NEAR(c.z, want.z, 1e-5f) << what;
        }
}

TEST(TextureEnv, AlphaFollowsTheGlTable) {
    const TexEnvMode modes[5] = {TexEnvMode::Replace, TexEnvMode::Modulate, TexEnvMode::Decal, TexEnvMode::Blend,
                                 TexEnvMode::Add};
    for (int f = 0; f < 6; ++f) {
        // The texel in texel form: what convertTexture stores for this format.
        const EnvFormat& ef = kEnvFormats[f];
        osg::ref_ptr<osg::Image> img = floatImage(1, 1, ef.pixelFormat, ef.data, ef.internal);
        osg::ref_ptr<osg::Texture2D> tex = makeTexture(img.get(), osg::Texture::LINEAR, osg::Texture::LINEAR);
        Texture t = convert(*tex);
        for (int m = 0; m < 5; ++m) {
            Vec4 r = applyTexEnv(modes[m], t.baseFormat, kFragment, t.level(0).at(0, 0), kEnvColor);
            EXPECT_NEAR(r.w, kEnvAlpha[f][m], 1e-6f) << ef.name << " " << kEnvModeNames[m];
            EXPECT_NEAR(r.x, kEnvRgb[f][m].x, 1e-6f) << ef.name << " " << kEnvModeNames[m];
        }
    }
}

// ---- image layouts ----------------------------------------------------------

TEST(TextureFormats, TexelFormOfEachBaseFormat) {
    // 8-bit LA and A, converted through GL's pixel transfer and table 3.15.
    Texture la = convert(*makeTexture(byteImage(2, 1, GL_LUMINANCE_ALPHA, {51, 204, 255, 0}).get(),
                                      osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(la.baseFormat, BaseFormat::LuminanceAlpha);
    EXPECT_EQ(la.format, "LA8");
    expectTexel(la.level(0).at(0, 0), {0.2f, 0.2f, 0.2f, 0.8f}, 1e-6f, "LA8 texel 0");
    expectTexel(la.level(0).at(1, 0), {1, 1, 1, 0}, 1e-6f, "LA8 texel 1");
    Texture a =
        convert(*makeTexture(byteImage(1, 1, GL_ALPHA, {102}).get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(a.baseFormat, BaseFormat::Alpha);
    expectTexel(a.level(0).at(0, 0), {0, 0, 0, 0.4f}, 1e-6f, "A8");  // (0,0,0,A), not OSG getColor's (1,1,1,A)
    // BGR swaps into RGB.
    Texture bgr = convert(
        *makeTexture(byteImage(1, 1, GL_BGR, {255, 0, 51}).get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    expectTexel(bgr.level(0).at(0, 0), {0.2f, 0, 1, 1}, 1e-6f, "BGR8");
    // An RGB image under a LUMINANCE internal format keeps R only.
    osg::ref_ptr<osg::Image> rgb = byteImage(1, 1, GL_RGB, {51, 255, 255});
    rgb->setInternalTextureFormat(GL_LUMINANCE8);
    Texture l = convert(*makeTexture(rgb.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(l.baseFormat, BaseFormat::Luminance);
    expectTexel(l.level(0).at(0, 0), {0.2f, 0.2f, 0.2f, 1}, 1e-6f, "RGB8 as LUMINANCE8");
    // The border colour is converted like a texel: LUMINANCE keeps its red.
    osg::ref_ptr<osg::Texture2D> lt = makeTexture(rgb.get(), osg::Texture::NEAREST, osg::Texture::NEAREST);
    lt->setBorderColor(osg::Vec4d(0.3, 0.9, 0.9, 0.5));
    expectTexel(convert(*lt).borderColor, {0.3f, 0.3f, 0.3f, 1}, 1e-6f, "LUMINANCE border");
}

TEST(TextureFormats, SixteenBitAndFloatAndPacked) {
    osg::ref_ptr<osg::Image> img16 = new osg::Image;
    img16->allocateImage(2, 1, 1, GL_RGB, GL_UNSIGNED_SHORT);
    const uint16_t v16[6] = {65535, 13107, 0, 1, 32768, 65534};
    std::memcpy(img16->data(), v16, sizeof v16);
    img16->setInternalTextureFormat(GL_RGB16);
    Texture t16 = convert(*makeTexture(img16.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(t16.format, "RGB16");
    expectTexel(t16.level(0).at(0, 0), {1, 0.2f, 0, 1}, 1e-6f, "RGB16 texel 0");
    expectTexel(t16.level(0).at(1, 0), {1.f / 65535, 32768.f / 65535, 65534.f / 65535, 1}, 1e-7f, "RGB16 texel 1");

    // Float texels: clamped under an unsized internal format, kept under RGBA32F.
    osg::ref_ptr<osg::Image> f = floatImage(1, 1, GL_RGBA, {2.5f, -1.f, 0.5f, 1.f}, GL_RGBA);
    expectTexel(convert(*makeTexture(f.get(), osg::Texture::NEAREST, osg::Texture::NEAREST)).level(0).at(0, 0),
                {1, 0, 0.5f, 1}, 1e-6f, "RGBA float, RGBA internal");
    f->setInternalTextureFormat(GL_RGBA32F_ARB);
    Texture tf = convert(*makeTexture(f.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(tf.format, "RGBA32F");
    expectTexel(tf.level(0).at(0, 0), {2.5f, -1.f, 0.5f, 1}, 1e-6f, "RGBA32F");

    // 565: red in the top five bits.
    osg::ref_ptr<osg::Image> p = new osg::Image;
    p->allocateImage(1, 1, 1, GL_RGB, GL_UNSIGNED_SHORT_5_6_5);
    const uint16_t px = 0xF800 | (21 << 5) | 0;
    std::memcpy(p->data(), &px, 2);
    p->setInternalTextureFormat(GL_RGB);
    expectTexel(convert(*makeTexture(p.get(), osg::Texture::NEAREST, osg::Texture::NEAREST)).level(0).at(0, 0),
                {1, 21.f / 63, 0, 1}, 1e-6f, "RGB565");
}

TEST(TextureFormats, LuminanceSixteenBitPngLoadsThroughOsgDbAndSamples) {
    test::TempDir dir;
    osg::ref_ptr<osg::Image> src = new osg::Image;
    src->allocateImage(5, 3, 1, GL_LUMINANCE, GL_UNSIGNED_SHORT);  // NPOT too
    auto* d = reinterpret_cast<uint16_t*>(src->data());
    for (int i = 0; i < 15; ++i) d[i] = uint16_t(i * 4000 + 7);
    const std::string path = dir.file("l16.png");
    ASSERT_TRUE(osgDB::writeImageFile(*src, path));
    osg::ref_ptr<osg::Image> img = osgDB::readImageFile(path);
    ASSERT_TRUE(img.valid());
    ASSERT_EQ(img->getDataType(), GLenum(GL_UNSIGNED_SHORT));
    Texture t = convert(*makeTexture(img.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(t.format, "L16");
    EXPECT_EQ(t.baseFormat, BaseFormat::Luminance);
    ASSERT_EQ(t.width(), 5);
    ASSERT_EQ(t.height(), 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            const float want = float(((y * 5 + x) * 4000 + 7)) / 65535.f;
            // Sampled with NEAREST at the texel's centre, level 0.
            Vec4 s = t.sampleLevel(0, {(x + 0.5f) / 5.f, (y + 0.5f) / 3.f}, Filter::Nearest);
            expectTexel(s, {want, want, want, 1}, 1e-6f, "L16 texel " + std::to_string(x) + "," + std::to_string(y));
        }
}

TEST(TextureFormats, NonPowerOfTwoKeepsItsSizeAndMipsAsMesaDoes) {
    // 5x3 RGB8, R = 50 * x, G = 80 * y; ResizeNonPowerOfTwoHint off.
    std::vector<unsigned char> v;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) v.insert(v.end(), {(unsigned char)(50 * x), (unsigned char)(80 * y), 0});
    Texture t = convert(
        *makeTexture(byteImage(5, 3, GL_RGB, v).get(), osg::Texture::LINEAR_MIPMAP_LINEAR, osg::Texture::LINEAR));
    ASSERT_EQ(t.levelCount(), 3);  // 5x3, 2x1, 1x1
    EXPECT_EQ(t.level(1).width, 2);
    EXPECT_EQ(t.level(1).height, 1);
    // Level 1 texel 0: bilinear at source (1.25, 1.5): x 0..1 with weights .25/.75, row 1 only
    // -> R = .75 * 50 / 255, G = 80 / 255. Texel 1: source (3.75, 1.5) -> .75 * 150 + .25 * 200.
    expectTexel(t.level(1).at(0, 0), {37.5f / 255, 80.f / 255, 0, 1}, 1e-6f, "level 1 texel 0");
    expectTexel(t.level(1).at(1, 0), {162.5f / 255, 80.f / 255, 0, 1}, 1e-6f, "level 1 texel 1");
    expectTexel(t.level(2).at(0, 0), {100.f / 255, 80.f / 255, 0, 1}, 1e-6f, "level 2");
    for (int x = 0; x < 5; ++x)
        EXPECT_NEAR(t.sampleLevel(0, {(x + 0.5f) / 5.f, 0.5f}, Filter::Nearest).x, 50.f * x / 255.f, 1e-6f);
}

TEST(TextureFormats, EightBitRgbAndRgbaTakeTheShortPathToTheSameTexels) {
    // RGB8 and RGBA8 images skip the per-component reader; BGR8 and BGRA8
    // (the same bytes swapped) still go through it. Every texel of every
    // level must agree bit for bit, under RGB and RGBA internal formats.
    const int w = 6, h = 4;
    std::vector<unsigned char> rgba, bgra, rgb, bgr;
    for (int i = 0; i < w * h; ++i) {
        const unsigned char c[4] = {(unsigned char)(37 * i + 11), (unsigned char)(91 * i + 3),
                                    (unsigned char)(255 - 13 * i), (unsigned char)(i % 2 ? 255 : 17 * i)};
        rgba.insert(rgba.end(), {c[0], c[1], c[2], c[3]});
        bgra.insert(bgra.end(), {c[2], c[1], c[0], c[3]});
        rgb.insert(rgb.end(), {c[0], c[1], c[2]});
        bgr.insert(bgr.end(), {c[2], c[1], c[0]});
    }
    auto levels = [&](GLenum pf, const std::vector<unsigned char>& bytes, GLint internal) {
        osg::ref_ptr<osg::Image> img = byteImage(w, h, pf, bytes);
        img->setInternalTextureFormat(internal);
        return convert(*makeTexture(img.get(), osg::Texture::LINEAR_MIPMAP_LINEAR, osg::Texture::LINEAR));
    };
    struct Case {
        const char* name;
        Texture fast, general;
    } cases[] = {{"RGB8 as RGB", levels(GL_RGB, rgb, GL_RGB8), levels(GL_BGR, bgr, GL_RGB8)},
                 {"RGBA8 as RGBA", levels(GL_RGBA, rgba, GL_RGBA8), levels(GL_BGRA, bgra, GL_RGBA8)},
                 {"RGBA8 as RGB", levels(GL_RGBA, rgba, GL_RGB8), levels(GL_BGRA, bgra, GL_RGB8)}};
    for (const Case& c : cases) {
        ASSERT_EQ(c.fast.levelCount(), c.general.levelCount()) << c.name;
        for (int l = 0; l < c.fast.levelCount(); ++l) {
            const TextureLevel &a = c.fast.level(l), &b = c.general.level(l);
            ASSERT_EQ(a.texels.size(), b.texels.size()) << c.name;
            for (size_t i = 0; i < a.texels.size(); ++i)
                EXPECT_TRUE(a.texels[i] == b.texels[i]) << c.name << " level " << l << " texel " << i;
        }
    }
    // The texels themselves: byte / 255, alpha 1 where the format drops it.
    expectTexel(cases[1].fast.level(0).at(1, 0), {48.f / 255, 94.f / 255, 242.f / 255, 1}, 1e-6f, "RGBA8 texel 1");
    expectTexel(cases[2].fast.level(0).at(0, 0), {11.f / 255, 3.f / 255, 1, 1}, 1e-6f, "RGBA8 as RGB texel 0");
    // Level 1 of an even level is the mean of each 2x2 block.
    const TextureLevel& l0 = cases[0].fast.level(0);
    const TextureLevel& l1 = cases[0].fast.level(1);
    ASSERT_EQ(l1.width, 3);
    ASSERT_EQ(l1.height, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            Vec4 mean = l0.at(2 * x, 2 * y) * 0.25f + l0.at(2 * x + 1, 2 * y) * 0.25f +
                        l0.at(2 * x, 2 * y + 1) * 0.25f + l0.at(2 * x + 1, 2 * y + 1) * 0.25f;
            EXPECT_TRUE(l1.at(x, y) == mean) << x << "," << y;
        }
}

TEST(TextureFormats, NonPowerOfTwoIsResizedLikeOsgByDefault) {
    // OSG's default ResizeNonPowerOfTwoHint: 3x1 -> 4x1 through gluScaleImage. Enlarging, each
    // output texel averages a one-texel box around x = .75 (j + .5), wrapping around:
    // j0 [-.125,.875]: .125*c2 + .875*c0; j1 [.625,1.625]: .375*c0 + .625*c1;
    // j2 [1.375,2.375]: .625*c1 + .375*c2; j3 [2.125,3.125]: .875*c2 + .125*c0. c = 0, .5, 1.
    osg::ref_ptr<osg::Image> img = floatImage(3, 1, GL_LUMINANCE, {0.f, 0.5f, 1.f}, GL_LUMINANCE);
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img.get());
    ASSERT_TRUE(tex->getResizeNonPowerOfTwoHint());
    Texture t = convert(*tex);
    ASSERT_EQ(t.width(), 4);
    ASSERT_EQ(t.height(), 1);
    EXPECT_EQ(t.imageWidth, 3);
    const float want[4] = {0.125f, 0.3125f, 0.6875f, 0.875f};
    for (int x = 0; x < 4; ++x) EXPECT_NEAR(t.level(0).at(x, 0).x, want[x], 1e-6f) << x;
}

TEST(TextureFormats, DdsMipLevelsAreUsedAsGiven) {
    // 4x4 red, level 1 green, level 2 blue: not what averaging red would give.
    const int total = 4 * 4 * 4 + 2 * 2 * 4 + 4;
    auto* data = new unsigned char[total];
    std::memset(data, 0, total);
    for (int i = 0; i < 16; ++i) data[i * 4] = 255, data[i * 4 + 3] = 255;
    for (int i = 0; i < 4; ++i) data[64 + i * 4 + 1] = 255, data[64 + i * 4 + 3] = 255;
    data[80 + 2] = 255, data[80 + 3] = 255;
    osg::ref_ptr<osg::Image> src = new osg::Image;
    src->setImage(4, 4, 1, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, data, osg::Image::USE_NEW_DELETE);
    src->setMipmapLevels({64, 80});
    test::TempDir dir;
    ASSERT_TRUE(osgDB::writeImageFile(*src, dir.file("mips.dds")));
    osg::ref_ptr<osg::Image> img = osgDB::readImageFile(dir.file("mips.dds"));
    ASSERT_TRUE(img.valid());
    ASSERT_EQ(img->getNumMipmapLevels(), 3u);
    Texture t = convert(*makeTexture(img.get(), osg::Texture::LINEAR_MIPMAP_LINEAR, osg::Texture::LINEAR));
    ASSERT_EQ(t.levelCount(), 3);
    EXPECT_TRUE(t.pyramid->levelsFromImage);
    expectTexel(t.level(1).at(1, 1), {0, 1, 0, 1}, 1e-6f, "DDS level 1");
    expectTexel(t.level(2).at(0, 0), {0, 0, 1, 1}, 1e-6f, "DDS level 2");
    // Trilinear at lambda 1.5: half level 1, half level 2.
    expectTexel(t.sample({0.5f, 0.5f}, 1.5f, Filter::Linear, MipFilter::Linear), {0, 0.5f, 0.5f, 1}, 1e-6f,
                "lambda 1.5");
}

TEST(TextureFormats, Dxt1And5DecodeAsMesa) {
    // One DXT1 block: color0 red (0xF800) > color1 blue (0x001F): four-colour mode.
    // Rows: all code 1 (blue), all 0 (red), all 2 ((2*255 + 0) / 3 = 170 red, 85 blue), all 3.
    auto* d1 = new unsigned char[8]{0x00, 0xF8, 0x1F, 0x00, 0x55, 0x00, 0xAA, 0xFF};
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->setImage(4, 4, 1, GL_COMPRESSED_RGB_S3TC_DXT1_EXT, GL_COMPRESSED_RGB_S3TC_DXT1_EXT, GL_UNSIGNED_BYTE, d1,
                  osg::Image::USE_NEW_DELETE);
    Texture t = convert(*makeTexture(img.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    EXPECT_EQ(t.format, "DXT1");
    EXPECT_EQ(t.baseFormat, BaseFormat::RGB);
    expectTexel(t.level(0).at(2, 0), {0, 0, 1, 1}, 1e-6f, "row 0");
    expectTexel(t.level(0).at(2, 1), {1, 0, 0, 1}, 1e-6f, "row 1");
    expectTexel(t.level(0).at(2, 2), {170.f / 255, 0, 85.f / 255, 1}, 1e-6f, "row 2");
    expectTexel(t.level(0).at(2, 3), {85.f / 255, 0, 170.f / 255, 1}, 1e-6f, "row 3");
    // DXT1 RGBA with color0 <= color1: code 3 is transparent black.
    auto* d2 = new unsigned char[8]{0x1F, 0x00, 0x00, 0xF8, 0xFF, 0xFF, 0xFF, 0xFF};
    osg::ref_ptr<osg::Image> img2 = new osg::Image;
    img2->setImage(4, 4, 1, GL_COMPRESSED_RGBA_S3TC_DXT1_EXT, GL_COMPRESSED_RGBA_S3TC_DXT1_EXT, GL_UNSIGNED_BYTE, d2,
                   osg::Image::USE_NEW_DELETE);
    expectTexel(convert(*makeTexture(img2.get(), osg::Texture::NEAREST, osg::Texture::NEAREST)).level(0).at(1, 1),
                {0, 0, 0, 0}, 1e-6f, "DXT1A code 3");
    // DXT5 alpha: a0 = 200 > a1 = 100, every index 2 -> (200 * 6 + 100 * 1) / 7 = 185; colour code 0 (red).
    // Twelve bytes of 3-bit index 2 = bit pattern 010 repeated: 0x92 0x24 0x49 per three bytes.
    auto* d5 = new unsigned char[16]{200,  100,  0x92, 0x24, 0x49, 0x92, 0x24, 0x49,
                                     0x00, 0xF8, 0x1F, 0x00, 0x00, 0x00, 0x00, 0x00};
    osg::ref_ptr<osg::Image> img5 = new osg::Image;
    img5->setImage(4, 4, 1, GL_COMPRESSED_RGBA_S3TC_DXT5_EXT, GL_COMPRESSED_RGBA_S3TC_DXT5_EXT, GL_UNSIGNED_BYTE, d5,
                   osg::Image::USE_NEW_DELETE);
    Texture t5 = convert(*makeTexture(img5.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) expectTexel(t5.level(0).at(x, y), {1, 0, 0, 185.f / 255}, 1e-6f, "DXT5");
}

TEST(TextureFormats, UnreadableLayoutIsAClearError) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(2, 2, 1, 0x8D99 /* GL_RGBA_INTEGER */, GL_UNSIGNED_BYTE);
    img->setInternalTextureFormat(0x8D7C /* GL_RGBA8UI: not sampleable by fixed function */);
    try {
        convert(*makeTexture(img.get(), osg::Texture::NEAREST, osg::Texture::NEAREST));
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("test: texture image '<embedded>'"), std::string::npos) << e.what();
    }
}

// ---- sharing and info ----------------------------------------------------------

TEST(TextureShare, ImageUsedByTwoTexturesIsConvertedOnce) {
    osg::ref_ptr<osg::Image> img = wrapTestImage();
    osg::ref_ptr<osg::Texture2D> a = makeTexture(img.get(), osg::Texture::LINEAR, osg::Texture::LINEAR);
    osg::ref_ptr<osg::Texture2D> b = makeTexture(img.get(), osg::Texture::NEAREST, osg::Texture::NEAREST);
    b->setWrap(osg::Texture::WRAP_S, osg::Texture::MIRROR);
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(texturedGeode(uvQuad(0, 0, 1, 1).get(), a.get()));
    osg::ref_ptr<osg::Geometry> q2 = test::makeQuad(2, 2, 3, 3, 0);
    root->addChild(texturedGeode(q2.get(), b.get()));
    test::TraceScene ts(root.get(), test::topView(8));
    ASSERT_EQ(ts.scene().textures.size(), 2u);
    EXPECT_EQ(ts.scene().textures[0].pyramid.get(), ts.scene().textures[1].pyramid.get());
    EXPECT_EQ(ts.scene().textures[1].wrapS, Wrap::Mirror);
}

TEST(TextureInfo, DefaultSceneListsSizeFormatWrapFilterAndLevels) {
    // Read in process with osgDB (the image paths resolve against the scene's folder).
    osg::ref_ptr<osg::Node> root = osgDB::readNodeFile(test::sourcePath("scenes/mirror-lights.osgt"));
    ASSERT_TRUE(root.valid());
    PreparedScene ps = prepareSceneGraph(root.get(), "mirror-lights", RenderSettings{});
    nlohmann::json j = sceneInfoJson(ps.scene);
    ASSERT_EQ(j["textures"].size(), 3u);
    const auto& t = j["textures"][0];
    EXPECT_EQ(t["width"], 512);
    EXPECT_EQ(t["height"], 512);
    EXPECT_EQ(t["format"], "RGB8");
    EXPECT_EQ(t["base_format"], "RGB");
    EXPECT_EQ(t["wrap_s"], "REPEAT");
    EXPECT_EQ(t["min_filter"], "LINEAR_MIPMAP_LINEAR");
    EXPECT_EQ(t["mag_filter"], "LINEAR");
    EXPECT_EQ(t["levels"], 10);
    EXPECT_FALSE(t["levels_from_image"].get<bool>());
}
