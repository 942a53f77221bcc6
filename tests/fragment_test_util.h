#pragma once
/// Helpers of the fixed-function fragment-state tests
/// (tests/fragment_state_test.cpp, tests/fragment_more_test.cpp): expected
/// colours to 1/255, the camera looking straight down, unlit quads and the
/// back plane they are blended over, a cut-out texture.
#include <gtest/gtest.h>

#include <algorithm>
#include <osg/BlendEquation>
#include <osg/BlendFunc>
#include <osg/Texture2D>
#include <string>

#include "tests/test_util.h"

namespace specula::test::fragment {

constexpr double kTol = 1.0 / 255.0;

/// An expected colour, in double precision.
struct C3 {
    double r, g, b;
};
constexpr C3 operator+(C3 a, C3 b) {
    return {a.r + b.r, a.g + b.g, a.b + b.b};
}
constexpr C3 operator*(C3 a, double k) {
    return {a.r * k, a.g * k, a.b * k};
}
constexpr C3 operator*(C3 a, C3 b) {
    return {a.r * b.r, a.g * b.g, a.b * b.b};
}
inline C3 c3(Vec3 v) {
    return {v.x, v.y, v.z};
}
inline osg::Vec4 rgba(C3 c, double a = 1) {
    return osg::Vec4(float(c.r), float(c.g), float(c.b), float(a));
}

inline void expectColor(Vec3 got, C3 want, const std::string& what, double tol = kTol) {
    EXPECT_NEAR(got.x, want.r, tol) << what << ": red";
    EXPECT_NEAR(got.y, want.g, tol) << what << ": green";
    EXPECT_NEAR(got.z, want.b, tol) << what << ": blue";
}

inline double clamp1(double v) {
    return v < 0 ? 0 : (v > 1 ? 1 : v);
}

/// Looking straight down -Z from (0, 0, 10) onto the origin, 33x33 pixels:
/// pixel (16, 16) sees the origin along (0, 0, -1).
inline RenderSettings topView(int depth = 2) {
    RenderSettings s;
    s.width = 33;
    s.height = 33;
    s.threads = 1;
    s.depth = depth;
    s.headlight = false;
    s.camera.eye = Vec3d{0, 0, 10};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    return s;
}

/// `g` with one colour and lighting off, in a Geode named `name`.
inline osg::ref_ptr<osg::Geode> unlit(osg::ref_ptr<osg::Geometry> g, osg::Vec4 color, const std::string& name) {
    test::setOverallColor(g.get(), color);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), name);
    test::setUnlit(geode.get());
    return geode;
}

/// An unlit quad [x0,x1]x[y0,y1] at height z with one colour.
inline osg::ref_ptr<osg::Geode> unlitQuad(float x0, float y0, float x1, float y1, float z, osg::Vec4 color,
                                          const std::string& name) {
    return unlit(test::makeQuad(x0, y0, x1, y1, z), color, name);
}

inline void setBlend(osg::StateSet* ss, GLenum src, GLenum dst, GLenum eq = GL_FUNC_ADD) {
    ss->setAttributeAndModes(new osg::BlendFunc(src, dst), osg::StateAttribute::ON);
    ss->setAttribute(new osg::BlendEquation(osg::BlendEquation::Equation(eq)));
}

// The back plane's colour, and a front surface's colour and alpha.
constexpr C3 kBack{0.2, 0.6, 0.4};
constexpr C3 kFront{0.9, 0.3, 0.1};
constexpr double kAlpha = 0.25;

/// The unlit back plane [-5,5]^2 at z = 0, colour kBack.
inline osg::ref_ptr<osg::Geode> backPlane() {
    return unlitQuad(-5, -5, 5, 5, 0, rgba(kBack), "back");
}

/// A 2x1 RGBA texture: left texel alpha 0, right alpha 1 (both white),
/// NEAREST and clamped, so on a makeQuad quad the half x < (x0 + x1) / 2 is cut out.
inline osg::ref_ptr<osg::Texture2D> cutoutTexture() {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(2, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    const unsigned char px[8] = {255, 255, 255, 0, 255, 255, 255, 255};
    std::copy(px, px + 8, img->data());
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(img.get());
    t->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    t->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    t->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    t->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    return t;
}

}  // namespace specula::test::fragment
