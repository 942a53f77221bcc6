// GL's per-fragment state in the traced image (docs/rendering-model.md,
// "Transparency", "Alpha test", "Culling and flat shading", "Fog"): small
// generated scenes whose pixels are checked against values computed here by
// hand from GL 2.1's formulas (blend equations, alpha-test cut-outs and
// their shadows, fog factors, the provoking vertex's colour), never by
// calling the engine's own fragment code.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <osg/AlphaFunc>
#include <osg/BlendColor>
#include <osg/BlendEquation>
#include <osg/BlendFunc>
#include <osg/CullFace>
#include <osg/Fog>
#include <osg/FrontFace>
#include <osg/ShadeModel>
#include <osg/Texture2D>

#include "tests/fragment_test_util.h"
#include "tests/test_util.h"

using namespace specula;
using test::TraceScene;

using namespace test::fragment;

namespace {

struct BlendCase {
    const char* name;
    GLenum src, dst, eq;
    C3 want;
};

C3 add(C3 s, C3 fs, C3 d, C3 fd) {
    return {clamp1(s.r * fs.r + d.r * fd.r), clamp1(s.g * fs.g + d.g * fd.g), clamp1(s.b * fs.b + d.b * fd.b)};
}
C3 all(double v) {
    return {v, v, v};
}

}  // namespace

TEST(FragmentBlend, EquationsAndFactorsOverWhatLiesBehind) {
    const C3 bc{0.5, 0.25, 1.0};  // BlendColor rgb, alpha 0.5
    const BlendCase cases[] = {
        {"SRC_ALPHA/ONE_MINUS_SRC_ALPHA", GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_FUNC_ADD,
         add(kFront, all(kAlpha), kBack, all(1 - kAlpha))},
        {"ONE/ONE additive", GL_ONE, GL_ONE, GL_FUNC_ADD, add(kFront, all(1), kBack, all(1))},
        {"ONE/ONE SUBTRACT",
         GL_ONE,
         GL_ONE,
         GL_FUNC_SUBTRACT,
         {clamp1(kFront.r - kBack.r), clamp1(kFront.g - kBack.g), clamp1(kFront.b - kBack.b)}},
        {"ONE/ONE REVERSE_SUBTRACT",
         GL_ONE,
         GL_ONE,
         GL_FUNC_REVERSE_SUBTRACT,
         {clamp1(kBack.r - kFront.r), clamp1(kBack.g - kFront.g), clamp1(kBack.b - kFront.b)}},
        {"MIN (factors ignored)",
         GL_ZERO,
         GL_ZERO,
         GL_MIN,
         {std::min(kFront.r, kBack.r), std::min(kFront.g, kBack.g), std::min(kFront.b, kBack.b)}},
        {"MAX (factors ignored)",
         GL_ZERO,
         GL_ZERO,
         GL_MAX,
         {std::max(kFront.r, kBack.r), std::max(kFront.g, kBack.g), std::max(kFront.b, kBack.b)}},
        {"DST_COLOR/ZERO multiply", GL_DST_COLOR, GL_ZERO, GL_FUNC_ADD, add(kFront, kBack, kBack, all(0))},
        {"ONE_MINUS_DST_COLOR/SRC_COLOR", GL_ONE_MINUS_DST_COLOR, GL_SRC_COLOR, GL_FUNC_ADD,
         add(kFront, {1 - kBack.r, 1 - kBack.g, 1 - kBack.b}, kBack, kFront)},
        {"CONSTANT_COLOR/ONE_MINUS_CONSTANT_ALPHA", GL_CONSTANT_COLOR, GL_ONE_MINUS_CONSTANT_ALPHA, GL_FUNC_ADD,
         add(kFront, bc, kBack, all(0.5))},
        {"DST_ALPHA/ONE_MINUS_DST_ALPHA (no alpha channel: 1)", GL_DST_ALPHA, GL_ONE_MINUS_DST_ALPHA, GL_FUNC_ADD,
         kFront},
        {"SRC_ALPHA_SATURATE/ONE", GL_SRC_ALPHA_SATURATE, GL_ONE, GL_FUNC_ADD, kBack},
        {"ONE/ZERO (GL's default)", GL_ONE, GL_ZERO, GL_FUNC_ADD, kFront},
    };
    for (const BlendCase& c : cases) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(backPlane());
        osg::ref_ptr<osg::Geode> front =
            unlitQuad(-2, -2, 2, 2, 1, osg::Vec4(kFront.r, kFront.g, kFront.b, kAlpha), "front");
        setBlend(front->getOrCreateStateSet(), c.src, c.dst, c.eq);
        front->getOrCreateStateSet()->setAttribute(new osg::BlendColor(osg::Vec4(0.5f, 0.25f, 1.f, 0.5f)));
        root->addChild(front);
        TraceScene ts(root.get(), topView());
        ASSERT_TRUE(ts.scene().features.blending) << c.name;
        expectColor(ts.pixel(16, 16), c.want, c.name);
        // Outside the quad only the back plane.
        expectColor(ts.pixel(2, 2), kBack, std::string(c.name) + ", beside the quad");
    }
}

/// A 1x1 texture of RGBA bytes (NEAREST, so the texel is exact).
osg::ref_ptr<osg::Texture2D> solidRgba(unsigned char r, unsigned char g, unsigned char b, unsigned char a) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    unsigned char* p = img->data();
    p[0] = r;
    p[1] = g;
    p[2] = b;
    p[3] = a;
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(img.get());
    t->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    t->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    return t;
}

// Alpha from a second texture unit feeds blending and the alpha test as GL's
// fragment alpha does: unit 0 white (MODULATE), unit 1 alpha 64/255
// (MODULATE), so the fragment's alpha is 1 * 1 * 64/255.
TEST(FragmentBlend, AlphaOfEveryTextureUnit) {
    const double a = 64.0 / 255.0;
    for (int alphaTest = 0; alphaTest < 2; ++alphaTest) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(backPlane());
        osg::ref_ptr<osg::Geode> front =
            unlitQuad(-2, -2, 2, 2, 1, osg::Vec4(kFront.r, kFront.g, kFront.b, 1), "front");
        osg::StateSet* ss = front->getOrCreateStateSet();
        ss->setTextureAttributeAndModes(0, solidRgba(255, 255, 255, 255).get());
        ss->setTextureAttributeAndModes(1, solidRgba(255, 255, 255, 64).get());
        if (alphaTest)
            ss->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f), osg::StateAttribute::ON);
        else
            setBlend(ss, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        root->addChild(front);
        TraceScene ts(root.get(), topView());
        if (alphaTest) {
            ASSERT_TRUE(ts.scene().features.alphaTest);
            expectColor(ts.pixel(16, 16), kBack, "alpha test GREATER 0.5 on unit 1's alpha 0.25: cut out");
        } else {
            ASSERT_TRUE(ts.scene().features.blending);
            expectColor(ts.pixel(16, 16), add(kFront, all(a), kBack, all(1 - a)), "blended with unit 1's alpha");
        }
    }
}

TEST(FragmentBlend, StacksInDepthOrderWithoutSpendingDepth) {
    // Two alpha-blended quads over the plane, drawn in the wrong order in the
    // graph (near one first): the ray composites them per pixel by depth.
    const C3 s1{1.0, 0.0, 0.0}, s2{0.0, 0.0, 1.0};
    const double a1 = 0.5, a2 = 0.4;  // s1 at z = 1 (far), s2 at z = 2 (near)
    for (int depth : {0, 2}) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Geode> nearQ = unlitQuad(-2, -2, 2, 2, 2, osg::Vec4(s2.r, s2.g, s2.b, a2), "near");
        osg::ref_ptr<osg::Geode> farQ = unlitQuad(-2, -2, 2, 2, 1, osg::Vec4(s1.r, s1.g, s1.b, a1), "far");
        setBlend(nearQ->getOrCreateStateSet(), GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        setBlend(farQ->getOrCreateStateSet(), GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        root->addChild(nearQ);
        root->addChild(farQ);
        root->addChild(backPlane());
        TraceScene ts(root.get(), topView(depth));
        const C3 mid = add(s1, all(a1), kBack, all(1 - a1));
        const C3 want = add(s2, all(a2), mid, all(1 - a2));
        expectColor(ts.pixel(16, 16), want, "two alpha-blended layers, depth " + std::to_string(depth));
        EXPECT_EQ(ts.counts.transparent, 2u) << "one pass behind each blended layer";
        EXPECT_EQ(ts.counts.reflection + ts.counts.refraction, 0u);
    }
    // Additive stack over the background: ONE/ONE adds every layer.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (int i = 0; i < 3; ++i) {
        osg::ref_ptr<osg::Geode> q = unlitQuad(-2, -2, 2, 2, float(i), osg::Vec4(0.1f, 0.2f, 0.05f, 1), "add");
        setBlend(q->getOrCreateStateSet(), GL_ONE, GL_ONE);
        root->addChild(q);
    }
    RenderSettings s = topView();
    TraceScene ts(root.get(), s);
    const Vec3 bg = ts.scene().background;
    expectColor(ts.pixel(16, 16), {clamp1(bg.x + 0.3), clamp1(bg.y + 0.6), clamp1(bg.z + 0.15)},
                "three additive layers over the background");
}

TEST(FragmentBlend, NearlyTransparentQuadShowsTheFigureBehind) {
    // The figure (a red quad) behind a nearly transparent white pane: GL shows
    // the figure through it; an opaque pane would hide it.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(unlitQuad(-1, -1, 1, 1, 0, osg::Vec4(1, 0, 0, 1), "figure"));
    osg::ref_ptr<osg::Geode> pane = unlitQuad(-4, -4, 4, 4, 3, osg::Vec4(1, 1, 1, 0.05f), "pane");
    setBlend(pane->getOrCreateStateSet(), GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    root->addChild(pane);
    TraceScene ts(root.get(), topView());
    expectColor(ts.pixel(16, 16), {0.05 + 0.95, 0.05, 0.05}, "the figure through the pane");
    // The inspector sees the pass behind the pane as a ray of its own.
    test::Recorder rec;
    ts.pixel(16, 16, &rec);
    bool sawPass = false;
    for (const auto& r : rec.rays) sawPass |= r.kind == RayKind::Transparent && r.parent == 0;
    EXPECT_TRUE(sawPass) << "the ray tree records the pass behind the blended surface";
}

namespace {

/// A lit floor (diffuse 1, no ambient) at z = 0 and, above it at z = 2, a
/// "leaf" quad over x in [-2, 2] whose left half is cut out by the alpha
/// test; a directional light straight down.
osg::ref_ptr<osg::Group> leafScene(bool alphaTest) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> floor = test::geodeOf(test::makeQuad(-6, -6, 6, 6, 0), "floor");
    floor->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    root->addChild(floor);
    osg::ref_ptr<osg::Geode> leaf = test::geodeOf(test::makeQuad(-2, -2, 2, 2, 2), "leaf");
    osg::StateSet* ss = leaf->getOrCreateStateSet();
    ss->setAttribute(test::makeMaterial({0, 0, 0, 1}, {0, 1, 0, 1}));
    ss->setTextureAttributeAndModes(0, cutoutTexture(), osg::StateAttribute::ON);
    if (alphaTest) ss->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f), osg::StateAttribute::ON);
    root->addChild(leaf);
    root->addChild(test::makeLight(1, osg::Vec4(0, 0, 1, 0), {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet()));
    return root;
}

RenderSettings obliqueView(AccelKind accel) {
    RenderSettings s = topView();
    s.accel = accel;
    s.width = 41;
    s.height = 41;
    s.camera.eye = Vec3d{0, -14, 9};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 0, 1};
    return s;
}

}  // namespace

TEST(FragmentAlphaTest, CutOutIsNoHitForCameraAndShadowRaysOnEveryAccelerator) {
    for (AccelKind accel : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
        const std::string where = std::string("accel ") + toString(accel);
        TraceScene ts(leafScene(true).get(), obliqueView(accel));
        ASSERT_TRUE(ts.scene().features.alphaTest) << where;
        // Camera rays: the cut-out half shows the lit floor under it; the
        // kept half is the leaf's colour (diffuse green x white texel, N.L = 1).
        expectColor(ts.towards({-1, 0, 2}), {1, 1, 1}, where + ": camera ray through the cut-out half");
        expectColor(ts.towards({1, 0, 2}), {0, 1, 0}, where + ": camera ray on the kept half");
        // Shadow rays: the floor under the cut-out half is lit, under the kept half dark.
        expectColor(ts.towards({-1, -0.5f, 0}), {1, 1, 1}, where + ": floor under the cut-out half, lit");
        expectColor(ts.towards({1, -0.5f, 0}), {0, 0, 0}, where + ": floor under the leaf, shadowed");
    }
    // Without the test the leaf is whole: its cut-out half hides the floor and shadows it.
    TraceScene whole(leafScene(false).get(), obliqueView(AccelKind::Embree));
    EXPECT_FALSE(whole.scene().features.alphaTest);
    expectColor(whole.towards({-1, -0.5f, 0}), {0, 0, 0}, "no alpha test: the floor is shadowed");
}

TEST(FragmentAlphaTest, SameImageFromEveryAccelerator) {
    std::vector<Image> images;
    for (AccelKind accel : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
        RenderSettings s = obliqueView(accel);
        s.width = 40;  // no pixel centre on the texel seam at x = 0, where the barycentrics' last bit decides
        images.push_back(test::renderGraph(leafScene(true).get(), s));
    }
    for (size_t i = 1; i < images.size(); ++i) {
        double worst = 0;
        int wx = -1, wy = -1, differing = 0;
        for (int y = 0; y < images[0].height; ++y)
            for (int x = 0; x < images[0].width; ++x) {
                const Vec3 a = images[0].at(x, y), b = images[i].at(x, y);
                const double d = std::max(
                    {double(std::fabs(a.x - b.x)), double(std::fabs(a.y - b.y)), double(std::fabs(a.z - b.z))});
                differing += d >= 1.0 / 255.0;
                if (d > worst) {
                    worst = d;
                    wx = x;
                    wy = y;
                }
            }
        std::printf("accelerator %zu: %d pixels differ, worst %g at (%d, %d)\n", i, differing, worst, wx, wy);
        EXPECT_LT(worst, 1.0 / 255.0) << "accelerator " << i << " against Embree at (" << wx << ", " << wy << ")";
    }
}

TEST(FragmentAlphaTest, EveryCompareFunction) {
    // Unlit quad with alpha exactly 0.25 in front of the back plane; ref 0.25.
    struct Case {
        osg::AlphaFunc::ComparisonFunction f;
        bool passes;
    } cases[] = {{osg::AlphaFunc::NEVER, false}, {osg::AlphaFunc::LESS, false},    {osg::AlphaFunc::EQUAL, true},
                 {osg::AlphaFunc::LEQUAL, true}, {osg::AlphaFunc::GREATER, false}, {osg::AlphaFunc::NOTEQUAL, false},
                 {osg::AlphaFunc::GEQUAL, true}, {osg::AlphaFunc::ALWAYS, true}};
    for (const Case& c : cases) {
        for (float ref : {0.25f, 0.5f}) {
            osg::ref_ptr<osg::Group> root = new osg::Group;
            root->addChild(backPlane());
            osg::ref_ptr<osg::Geode> q =
                unlitQuad(-2, -2, 2, 2, 1, osg::Vec4(kFront.r, kFront.g, kFront.b, 0.25f), "tested");
            q->getOrCreateStateSet()->setAttributeAndModes(new osg::AlphaFunc(c.f, ref), osg::StateAttribute::ON);
            root->addChild(q);
            TraceScene ts(root.get(), topView());
            // 0.25 against 0.5: LESS, LEQUAL, NOTEQUAL pass; EQUAL, GREATER, GEQUAL fail.
            bool passes = c.passes;
            if (ref == 0.5f)
                passes = c.f == osg::AlphaFunc::LESS || c.f == osg::AlphaFunc::LEQUAL ||
                         c.f == osg::AlphaFunc::NOTEQUAL || c.f == osg::AlphaFunc::ALWAYS;
            const std::string what = "compare function " + std::to_string(int(c.f)) + " ref " + std::to_string(ref);
            expectColor(ts.pixel(16, 16), passes ? kFront : kBack, what);
            // A test that cannot fail costs nothing: no filter at all.
            EXPECT_EQ(ts.scene().features.alphaTest, !passes) << what;
        }
    }
}

TEST(FragmentShadows, ThroughBlendedSurfacesOpaqueOrTransmit) {
    // A blended quad (alpha 0.25) between a lit floor and a light at 45°:
    // transmit scales the floor's diffuse term by 1 - 0.25, opaque blocks it.
    auto scene = [] {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Geode> floor = test::geodeOf(test::makeQuad(-8, -8, 8, 8, 0), "floor");
        floor->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
        root->addChild(floor);
        osg::ref_ptr<osg::Geode> pane = unlitQuad(0, -2, 2, 2, 2, osg::Vec4(1, 1, 1, 0.25f), "pane");
        setBlend(pane->getOrCreateStateSet(), GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        root->addChild(pane);
        root->addChild(test::makeLight(1, osg::Vec4(-1, 0, 1, 0), {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                       root->getOrCreateStateSet()));
        return root;
    };
    const double ndotl = std::sqrt(0.5);
    for (AlphaShadows mode : {AlphaShadows::Transmit, AlphaShadows::Opaque}) {
        RenderSettings s = topView();
        s.alphaShadows = mode;
        TraceScene ts(scene().get(), s);
        // (3, 0, 0) looks at the light through the pane (x = 1 at z = 2); the
        // camera ray to it passes beside the pane.
        const double want = mode == AlphaShadows::Transmit ? ndotl * 0.75 : 0.0;
        expectColor(ts.towards({3, 0, 0}), all(want), std::string("shadow through alpha: ") + toString(mode));
        expectColor(ts.towards({-3, 0, 0}), all(ndotl), "beside the pane's shadow");
    }
}

TEST(FragmentCulling, CameraRaysSkipCulledFacesShadowRaysDoNot) {
    // A quad at z = 2 facing up (+Z, CCW seen from above) over a lit floor,
    // light straight down; the camera looks from above or from below.
    auto scene = [](osg::CullFace::Mode mode, bool cw) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Geode> floor = test::geodeOf(test::makeQuad(-8, -8, 8, 8, 0), "floor");
        floor->getOrCreateStateSet()->setAttribute(test::makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
        root->addChild(floor);
        osg::ref_ptr<osg::Geode> q = unlitQuad(-1.5f, -1.5f, 1.5f, 1.5f, 2, osg::Vec4(1, 0, 0, 1), "culled");
        q->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(mode), osg::StateAttribute::ON);
        if (cw) q->getOrCreateStateSet()->setAttribute(new osg::FrontFace(osg::FrontFace::CLOCKWISE));
        root->addChild(q);
        root->addChild(test::makeLight(1, osg::Vec4(0, 0, 1, 0), {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                       root->getOrCreateStateSet()));
        return root;
    };
    struct Case {
        osg::CullFace::Mode mode;
        bool cw;
        bool visibleFromAbove;
    } cases[] = {{osg::CullFace::BACK, false, true},
                 {osg::CullFace::FRONT, false, false},
                 {osg::CullFace::BACK, true, false},
                 {osg::CullFace::FRONT_AND_BACK, false, false}};
    for (const Case& c : cases) {
        const std::string what = "cull mode " + std::to_string(int(c.mode)) + (c.cw ? " CW" : " CCW");
        TraceScene ts(scene(c.mode, c.cw).get(), topView());
        EXPECT_TRUE(ts.scene().features.faceCulling) << what;
        // Culled: the floor under the quad, still in the quad's shadow
        // (shadow rays see every face).
        expectColor(ts.pixel(16, 16), c.visibleFromAbove ? C3{1, 0, 0} : C3{0, 0, 0}, what + ", from above");
        expectColor(ts.pixel(1, 1), {1, 1, 1}, what + ", the lit floor beside it");
    }
    // From below (the camera under the floor would see its back: look at the
    // quad from beneath with the floor removed by a back-culled floor).
    RenderSettings below = topView();
    below.camera.eye = Vec3d{0, 0, -10};
    TraceScene ts(scene(osg::CullFace::BACK, false).get(), below);
    // The floor's back faces the camera and is not culled (no CullFace on it);
    // it is lit one-sidedly from its front, so its back is dark.
    expectColor(ts.pixel(16, 16), {0, 0, 0}, "from below: the floor's unlit back");
}

namespace {

osg::ref_ptr<osg::Geode> flatGeometry(GLenum mode, const std::vector<osg::Vec3>& pos,
                                      const std::vector<osg::Vec4>& colors, bool flat) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array(pos.begin(), pos.end());
    auto* c = new osg::Vec4Array(colors.begin(), colors.end());
    auto* n = new osg::Vec3Array;
    n->push_back({0, 0, 1});
    g->setVertexArray(v);
    g->setColorArray(c, osg::Array::BIND_PER_VERTEX);
    g->setNormalArray(n, osg::Array::BIND_OVERALL);
    g->addPrimitiveSet(new osg::DrawArrays(mode, 0, GLsizei(pos.size())));
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "flat");
    test::setUnlit(geode.get());
    if (flat) geode->getOrCreateStateSet()->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
    return geode;
}

}  // namespace

TEST(FragmentFlat, ProvokingVertexColourAsGL) {
    const osg::Vec4 c0(1, 0, 0, 1), c1(0, 1, 0, 1), c2(0, 0, 1, 1), c3(1, 1, 0, 1);
    const std::vector<osg::Vec3> quad = {{-4, -4, 0}, {4, -4, 0}, {4, 4, 0}, {-4, 4, 0}};
    auto colour = [](const osg::Vec4& c) { return C3{c.r(), c.g(), c.b()}; };
    // GL_QUADS: the fourth vertex, also for the triangle that does not contain it.
    {
        TraceScene ts(flatGeometry(GL_QUADS, quad, {c0, c1, c2, c3}, true).get(), topView());
        EXPECT_TRUE(ts.scene().features.flatShading);
        expectColor(ts.pixel(24, 24), colour(c3), "quad, upper right triangle");
        expectColor(ts.pixel(24, 8), colour(c3), "quad, lower right (the triangle 0,1,2)");
    }
    // GL_POLYGON: the first vertex.
    {
        TraceScene ts(flatGeometry(GL_POLYGON, quad, {c0, c1, c2, c3}, true).get(), topView());
        expectColor(ts.pixel(24, 8), colour(c0), "polygon");
        expectColor(ts.pixel(8, 24), colour(c0), "polygon");
    }
    // GL_TRIANGLE_STRIP 0 1 3 2: triangle (0,1,3) takes vertex 3's colour, (1,3,2) vertex 2's.
    {
        const std::vector<osg::Vec3> strip = {quad[0], quad[1], quad[3], quad[2]};
        TraceScene ts(flatGeometry(GL_TRIANGLE_STRIP, strip, {c0, c1, c3, c2}, true).get(), topView());
        expectColor(ts.pixel(6, 20), colour(c3), "strip triangle 0 (its last vertex)");
        expectColor(ts.pixel(27, 12), colour(c2), "strip triangle 1 (its last vertex)");
    }
    // GL_TRIANGLES: the last vertex; smooth shading interpolates instead.
    {
        const std::vector<osg::Vec3> tri = {quad[0], quad[1], quad[2]};
        TraceScene flat(flatGeometry(GL_TRIANGLES, tri, {c0, c1, c2}, true).get(), topView());
        expectColor(flat.pixel(24, 20), colour(c2), "triangle, flat");
        TraceScene smooth(flatGeometry(GL_TRIANGLES, tri, {c0, c1, c2}, false).get(), topView());
        EXPECT_FALSE(smooth.scene().features.flatShading);
        const Vec3 s = smooth.pixel(24, 20);
        EXPECT_GT(s.x + s.y, 0.1f) << "smooth shading mixes the vertex colours";
    }
}

namespace {

/// Two lit GL_TRIANGLES covering [-4,4]^2 at z = 0, each vertex with its own
/// unit normal (all facing up), diffuse-only material; flat or smooth.
osg::ref_ptr<osg::Group> litTriangles(const osg::Vec3 (&normals)[6], osg::Vec4 diffuse, osg::Vec3 towardsLight,
                                      bool flat) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    // Triangle A, below the diagonal y = x; triangle B above it. Both CCW from above.
    for (osg::Vec3 p : {osg::Vec3(-4, -4, 0), osg::Vec3(4, -4, 0), osg::Vec3(4, 4, 0), osg::Vec3(4, 4, 0),
                        osg::Vec3(-4, 4, 0), osg::Vec3(-4, -4, 0)})
        v->push_back(p);
    g->setVertexArray(v);
    g->setNormalArray(new osg::Vec3Array(std::begin(normals), std::end(normals)), osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 6));
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "lit flat");
    osg::StateSet* ss = geode->getOrCreateStateSet();
    ss->setAttribute(test::makeMaterial({0, 0, 0, 1}, diffuse));
    if (flat) ss->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(geode);
    root->addChild(test::makeLight(1, osg::Vec4(towardsLight, 0), {1, 1, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet()));
    return root;
}

}  // namespace

// GL lights a flat-shaded triangle with its provoking vertex's normal, for
// GL_TRIANGLES the last one (GL 2.1 table 2.12). A directional light of
// diffuse 1 towards L = (0, 0.6, 0.8), material diffuse D = (0.9, 0.7, 0.5),
// no ambient, emission or specular: the colour is D * N.L, constant over the
// face. Triangle A's normals give N.L = 0.8, 0.96 and 0.64 (its provoking
// vertex), triangle B's 0.48, 0.28 and 0.936.
TEST(FragmentFlat, LitTriangleUsesTheProvokingVertexNormal) {
    const osg::Vec3 normals[6] = {{0, 0, 1},       {0, 0.8f, 0.6f},  {0.6f, 0, 0.8f},
                                  {0.8f, 0, 0.6f}, {0, -0.6f, 0.8f}, {0, 0.28f, 0.96f}};
    const C3 D{0.9, 0.7, 0.5};
    const double ndotlA[3] = {0.8, 0.96, 0.64}, ndotlB[3] = {0.48, 0.28, 0.936};
    const osg::Vec3 L(0, 0.6f, 0.8f);
    for (int i = 0; i < 3; ++i) {
        ASSERT_NEAR(normals[i] * L, ndotlA[i], 1e-6);
        ASSERT_NEAR(normals[3 + i] * L, ndotlB[i], 1e-6);
    }
    TraceScene ts(litTriangles(normals, rgba(D), L, true).get(), topView());
    ASSERT_TRUE(ts.scene().features.flatShading);
    int samplesA = 0, samplesB = 0;
    for (float y = -3.75f; y <= 3.75f; y += 0.5f)
        for (float x = -3.75f; x <= 3.75f; x += 0.5f) {
            if (std::fabs(x - y) < 0.3f) continue;  // the shared edge
            const bool a = y < x;
            const Vec3 got = ts.towards({x, y, 0});
            expectColor(got, D * (a ? ndotlA[2] : ndotlB[2]),
                        std::string(a ? "triangle A" : "triangle B") + " at (" + std::to_string(x) + ", " +
                            std::to_string(y) + ")");
            // Not what the other vertices' normals give.
            for (int k = 0; k < 2; ++k)
                EXPECT_GT(std::fabs(got.x - D.r * (a ? ndotlA[k] : ndotlB[k])), 0.1) << "vertex " << k;
            (a ? samplesA : samplesB)++;
        }
    EXPECT_GT(samplesA, 50);
    EXPECT_GT(samplesB, 50);
    // Smooth shading, the same scene: the interpolated normal's N.L varies over the face.
    TraceScene smooth(litTriangles(normals, rgba(D), L, false).get(), topView());
    EXPECT_FALSE(smooth.scene().features.flatShading);
    EXPECT_GT(std::fabs(smooth.towards({3, -3, 0}).x - smooth.towards({-3, -3.5f, 0}).x), 0.05)
        << "smooth shading is constant over triangle A: the scene cannot tell the normals apart";
}

TEST(FragmentFog, FactorsForEveryModeByEyeDepth) {
    // An unlit plane at z = 0 seen from z = 10: |z_eye| = 10 at every pixel
    // (the plane faces the camera), farther by distance off-centre.
    const C3 c{0.8, 0.4, 0.2}, fogColor{0.5, 0.5, 1.0};
    struct Case {
        osg::Fog::Mode mode;
        double f;
    } cases[] = {{osg::Fog::LINEAR, (25.0 - 10.0) / (25.0 - 5.0)},
                 {osg::Fog::EXP, std::exp(-0.05 * 10.0)},
                 {osg::Fog::EXP2, std::exp(-(0.05 * 10.0) * (0.05 * 10.0))}};
    for (const Case& k : cases) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        osg::ref_ptr<osg::Geode> plane = unlitQuad(-20, -20, 20, 20, 0, osg::Vec4(c.r, c.g, c.b, 1), "fogged");
        osg::ref_ptr<osg::Fog> fog = new osg::Fog;
        fog->setMode(k.mode);
        fog->setStart(5);
        fog->setEnd(25);
        fog->setDensity(0.05f);
        fog->setColor(osg::Vec4(fogColor.r, fogColor.g, fogColor.b, 1));
        root->getOrCreateStateSet()->setAttributeAndModes(fog.get(), osg::StateAttribute::ON);
        root->addChild(plane);
        TraceScene ts(root.get(), topView());
        EXPECT_TRUE(ts.scene().features.fog);
        const C3 want{k.f * c.r + (1 - k.f) * fogColor.r, k.f * c.g + (1 - k.f) * fogColor.g,
                      k.f * c.b + (1 - k.f) * fogColor.b};
        const std::string what = "fog mode " + std::to_string(int(k.mode));
        expectColor(ts.pixel(16, 16), want, what + ", centre");
        expectColor(ts.pixel(0, 0), want, what + ", corner (same eye-space depth)");
        // The background is not fogged, as GL's clear colour is not.
        root->removeChild(plane.get());
    }
}
