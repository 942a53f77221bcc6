// The GL comparison's pixel classes (eval/gl_compare.h) without GL: the
// coverage is the depth GL would write (alpha-tested cut-outs none, blended
// surfaces theirs even where fully transparent), and a pixel is direct only
// if no surface the camera sees there, through blended layers too, is
// shadowed.
#include <gtest/gtest.h>

#include <osg/AlphaFunc>
#include <osg/BlendFunc>
#include <osg/Geode>
#include <osg/Group>
#include <osg/Material>

#include "core/base/thread_pool.h"
#include "eval/gl_compare.h"
#include "tests/test_util.h"

namespace specula {
namespace {

/// A quad in the plane y = `y` facing the camera at -y, from x0 to x1 and z -h to h.
osg::ref_ptr<osg::Geode> facingQuad(float x0, float x1, float y, const std::string& name, osg::Vec4 diffuse,
                                    float h = 1) {
    osg::ref_ptr<osg::Geode> g =
        test::geodeOf(test::makeQuad4({x0, y, -h}, {x1, y, -h}, {x1, y, h}, {x0, y, h}, {0, -1, 0}).get(), name);
    g->getOrCreateStateSet()->setAttribute(test::makeMaterial({0.2f, 0.2f, 0.2f, diffuse.a()}, diffuse).get());
    return g;
}

RenderSettings smallView() {
    RenderSettings s;
    s.width = 64;
    s.height = 48;
    s.threads = 2;
    s.headlight = false;
    s.camera.eye = Vec3d{0, -5, 0};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 0, 1};
    return s;
}

/// The drawable an unfiltered camera ray through each pixel meets first (-1: none).
std::vector<int> firstDrawable(const test::TraceScene& ts) {
    const RenderSettings& s = ts.settings();
    std::vector<int> d(size_t(s.width) * size_t(s.height), -1);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            Hit h;
            if (ts.accel().intersect(ts.tracer().primaryRay(x, y), h))
                d[size_t(y) * size_t(s.width) + size_t(x)] = int(ts.scene().triangleSource[h.prim].drawable);
        }
    return d;
}

int drawableNamed(const RenderScene& s, const std::string& name) {
    for (size_t i = 0; i < s.drawables.size(); ++i)
        if (s.drawables[i].pathString().find(name) != std::string::npos) return int(i);
    return -1;
}

TEST(GlPixelClasses, CutOutIsNotCoveredAndTransparentBlendIs) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    // Alpha 0.2 under GREATER 0.5: every fragment fails, GL writes no depth.
    osg::ref_ptr<osg::Geode> cut = facingQuad(-2, -0.2f, 0, "cut", {0.8f, 0.2f, 0.2f, 0.2f});
    cut->getOrCreateStateSet()->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f));
    // Alpha 0 blended: invisible, but GL writes its depth.
    osg::ref_ptr<osg::Geode> clear = facingQuad(0.2f, 2, 0, "clear", {0.2f, 0.8f, 0.2f, 0.f});
    clear->getOrCreateStateSet()->setAttributeAndModes(new osg::BlendFunc);
    root->addChild(cut);
    root->addChild(clear);
    RenderSettings s = smallView();
    s.headlight = true;
    test::TraceScene ts(root.get(), s);
    ThreadPool pool(2);
    const TracedPixelClasses c = classifyTracedPixels(ts.scene(), ts.accel(), ts.settings(), pool);
    const std::vector<int> first = firstDrawable(ts);
    const int cutId = drawableNamed(ts.scene(), "cut"), clearId = drawableNamed(ts.scene(), "clear");
    ASSERT_GE(cutId, 0);
    ASSERT_GE(clearId, 0);
    int onCut = 0, onClear = 0, cutCovered = 0, clearCovered = 0;
    for (size_t i = 0; i < first.size(); ++i) {
        if (first[i] == cutId) ++onCut, cutCovered += c.coverage[i];
        if (first[i] == clearId) ++onClear, clearCovered += c.coverage[i];
        if (first[i] < 0) EXPECT_EQ(c.coverage[i], 0) << i;
    }
    ASSERT_GT(onCut, 100);
    ASSERT_GT(onClear, 100);
    EXPECT_EQ(cutCovered, 0) << "the alpha-tested cut-out counts as covered";
    EXPECT_EQ(clearCovered, onClear) << "a fully transparent blended surface writes depth in GL";
}

TEST(GlPixelClasses, ShadowSeenThroughABlendedLayerIsNotDirect) {
    // A lit backdrop, and in front of it a half-transparent blended quad
    // that shadows it from a point light at the eye: the backdrop seen
    // through the quad is in shadow, the rest of it is not.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(facingQuad(-3, 3, 1, "backdrop", {0.7f, 0.7f, 0.7f, 1}, 3));
    osg::ref_ptr<osg::Geode> veil = facingQuad(-0.6f, 0.6f, 0, "veil", {0.2f, 0.3f, 0.9f, 0.5f});
    veil->getOrCreateStateSet()->setAttributeAndModes(new osg::BlendFunc);
    root->addChild(veil);
    root->addChild(
        test::makeLight(0, {0, -5, 0, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet()));
    test::TraceScene ts(root.get(), smallView());
    ThreadPool pool(2);
    const TracedPixelClasses c = classifyTracedPixels(ts.scene(), ts.accel(), ts.settings(), pool);
    const std::vector<int> first = firstDrawable(ts);
    const int veilId = drawableNamed(ts.scene(), "veil"), backId = drawableNamed(ts.scene(), "backdrop");
    ASSERT_GE(veilId, 0);
    ASSERT_GE(backId, 0);
    int onVeil = 0, veilDirect = 0, onBack = 0, backDirect = 0;
    for (size_t i = 0; i < first.size(); ++i) {
        if (first[i] == veilId) ++onVeil, veilDirect += c.direct[i];
        if (first[i] == backId) ++onBack, backDirect += c.direct[i];
    }
    ASSERT_GT(onVeil, 50);
    ASSERT_GT(onBack, 500);
    EXPECT_LE(veilDirect, onVeil / 20) << "pixels whose backdrop is shadowed behind the blended layer count as direct";
    EXPECT_GE(backDirect, onBack - onBack / 20) << "the unshadowed backdrop is direct";
}

}  // namespace
}  // namespace specula
