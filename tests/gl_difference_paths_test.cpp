// The GL-difference warnings read every drawable the tracer draws, whatever
// path it is traced on: an instanced drawable gets the figures of its
// flattened copy (`--instancing off`), and a texture on the multi-unit path
// (a second unit, texgen, TexMat) is estimated unit by unit, as the one-unit
// path is (core/render/gl_lighting_difference.h, mip_difference.h).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <osg/Group>
#include <osg/MatrixTransform>
#include <osg/TexEnv>
#include <osg/Texture2D>

#include "core/render/gl_lighting_difference.h"
#include "core/render/mip_difference.h"
#include "core/render/renderer.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// The receding floor of the mip tests (test::floorGeode, uv = (x, y), a
/// mip-mapped checker on unit 0) over [-20, 20] x [-2, 60] and, if
/// `secondUnit`, the same texture and coordinates on unit 1 (MODULATE: the
/// multi-unit path).
osg::ref_ptr<osg::Geode> floor(bool secondUnit) {
    osg::ref_ptr<osg::Geode> geode = test::floorGeode(-20, -2, 20, 60, 1, 1, test::checkerImage(64, 4).get());
    if (secondUnit) {
        osg::Geometry* g = geode->getDrawable(0)->asGeometry();
        g->setTexCoordArray(1, g->getTexCoordArray(0));
        osg::StateSet* ss = geode->getStateSet();
        ss->setTextureAttributeAndModes(1, ss->getTextureAttribute(0, osg::StateAttribute::TEXTURE),
                                        osg::StateAttribute::ON);
        ss->setTextureAttribute(1, new osg::TexEnv(osg::TexEnv::MODULATE));
    }
    return geode;
}

RenderSettings receding(InstancingMode instancing) {
    RenderSettings s = test::viewFrom({0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, 64, MipMode::Off);
    s.instancing = instancing;
    return s;
}

/// `child` under two translations, "left" (x = -off) and "right" (+off), and a light.
osg::ref_ptr<osg::Group> twoCopies(osg::Node* child, float off) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    for (float x : {-off, off}) {
        osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(osg::Matrix::translate(x, 0, 0));
        t->setName(x < 0 ? "left" : "right");
        t->addChild(child);
        root->addChild(t.get());
    }
    root->addChild(test::makeLight(0, {0.f, 1.5f, 3.f, 1}, {0.9f, 0.9f, 0.9f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1},
                                   root->getOrCreateStateSet())
                       .get());
    return root;
}

std::map<std::string, const DrawableRecord*> byPath(const RenderScene& s) {
    std::map<std::string, const DrawableRecord*> out;
    for (const DrawableRecord& d : s.drawables)
        if (d.triangleCount > 0 || d.instance != DrawableRecord::kNotInstanced) out[d.pathString()] = &d;
    return out;
}

}  // namespace

TEST(GlDifferencePaths, AnInstancedDrawableGetsTheFiguresOfItsFlattenedCopy) {
    // A coarse shiny ball (per-pixel lighting, local viewer) and the receding
    // floor (mip filter), each drawn twice through one shared geode: traced
    // as two instances, or flattened. Each copy's figures, and the warnings,
    // are the same either way, and the copies are named.
    osg::ref_ptr<osg::Geode> ball = test::geodeOf(test::makeSphere({0, 0, 0}, 1.2f, 8, 4).get(), "ball");
    ball->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.3f, 0.4f, 0.8f, 1}, {0.7f, 0.7f, 0.7f, 1}, 12).get());
    osg::ref_ptr<osg::Group> balls = twoCopies(ball.get(), 1.5f);
    osg::ref_ptr<osg::Geode> floorGeode = floor(false);
    osg::ref_ptr<osg::Group> floors = twoCopies(floorGeode.get(), 0.5f);

    auto prepare = [](osg::Node* root, RenderSettings s) {
        s.headlight = false;
        return prepareSceneGraph(root, "copies", s).scene;
    };
    RenderSettings ballView = test::viewDownZ(64, 48, 6);
    ballView.instancing = InstancingMode::Auto;
    const RenderScene ballsInstanced = prepare(balls.get(), ballView);
    ballView.instancing = InstancingMode::Off;
    const RenderScene ballsFlat = prepare(balls.get(), ballView);
    const RenderScene floorsInstanced = prepare(floors.get(), receding(InstancingMode::Auto));
    const RenderScene floorsFlat = prepare(floors.get(), receding(InstancingMode::Off));
    ASSERT_EQ(ballsInstanced.instances.size(), 2u);
    ASSERT_EQ(floorsInstanced.instances.size(), 2u);
    ASSERT_TRUE(ballsFlat.instances.empty());
    ASSERT_TRUE(floorsFlat.instances.empty());

    const auto bi = byPath(ballsInstanced), bf = byPath(ballsFlat);
    ASSERT_EQ(bi.size(), 2u);
    ASSERT_EQ(bf.size(), 2u);
    for (const auto& [path, d] : bi) {
        ASSERT_EQ(d->instance == DrawableRecord::kNotInstanced, false) << path;
        ASSERT_TRUE(bf.count(path)) << path;
        const GlLightingDifference a = glLightingDifference(ballsInstanced, *d);
        const GlLightingDifference b = glLightingDifference(ballsFlat, *bf.at(path));
        std::printf("[   info   ] %s: per-vertex %.2f/255 instanced, %.2f flat; viewer %.2f, %.2f\n", path.c_str(),
                    a.perVertex * 255, b.perVertex * 255, a.viewer * 255, b.viewer * 255);
        EXPECT_EQ(a.samples, b.samples) << path;
        EXPECT_GT(a.perVertex, kPerVertexWarnAbove) << path;
        EXPECT_NEAR(a.perVertex, b.perVertex, 1e-6) << path;
        EXPECT_NEAR(a.viewer, b.viewer, 1e-6) << path;
    }
    const std::vector<std::string> wi = glLightingWarnings(ballsInstanced, LightingAt::Pixel, ViewerModel::Local);
    EXPECT_EQ(wi, glLightingWarnings(ballsFlat, LightingAt::Pixel, ViewerModel::Local));
    ASSERT_FALSE(wi.empty());
    EXPECT_NE(wi[0].find("per-pixel-lighting): 2 drawables"), std::string::npos) << wi[0];

    const auto fi = byPath(floorsInstanced), ff = byPath(floorsFlat);
    ASSERT_EQ(fi.size(), 2u);
    for (const auto& [path, d] : fi) {
        ASSERT_TRUE(ff.count(path)) << path;
        const double a = mipFilterDifference(floorsInstanced, *d, MipMode::Off, 64, 64);
        const double b = mipFilterDifference(floorsFlat, *ff.at(path), MipMode::Off, 64, 64);
        std::printf("[   info   ] %s: mip filter %.2f/255 instanced, %.2f flat\n", path.c_str(), a * 255, b * 255);
        EXPECT_GT(a, kMipFilterWarnAbove) << path;
        EXPECT_NEAR(a, b, 1e-6) << path;
        EXPECT_EQ(mipFilterDifference(floorsInstanced, *d, MipMode::Trilinear, 64, 64), 0.0) << path;
    }
    const std::vector<std::string> mi = mipFilterWarnings(floorsInstanced, MipMode::Off, 64, 64);
    EXPECT_EQ(mi, mipFilterWarnings(floorsFlat, MipMode::Off, 64, 64));
    ASSERT_EQ(mi.size(), 1u);
    EXPECT_NE(mi[0].find("mip-filter): 2 drawables"), std::string::npos) << mi[0];
    // The stride counts an instance's triangles as its prototype's.
    EXPECT_EQ(sceneSampleStride(ballsInstanced), sceneSampleStride(ballsFlat));
}

TEST(GlDifferencePaths, ATextureOnTheMultiUnitPathIsEstimatedAsOnTheOneUnitPath) {
    // The floor with the same texture and coordinates on a second unit is on
    // the multi-unit path; each unit's texel differs as the one unit's does,
    // so the figure (their largest) is the one-unit floor's. Under trilinear,
    // both units' own filter, nothing is named.
    osg::ref_ptr<osg::Geode> one = floor(false), two = floor(true);
    const RenderScene a = prepareSceneGraph(one.get(), "floor", receding(InstancingMode::Auto)).scene;
    const RenderScene b = prepareSceneGraph(two.get(), "floor", receding(InstancingMode::Auto)).scene;
    ASSERT_EQ(a.materials.at(a.drawables.at(0).material).unitCount, 0);
    ASSERT_EQ(b.materials.at(b.drawables.at(0).material).unitCount, 2);
    const double fa = mipFilterDifference(a, a.drawables.at(0), MipMode::Off, 64, 64);
    const double fb = mipFilterDifference(b, b.drawables.at(0), MipMode::Off, 64, 64);
    std::printf("[   info   ] receding floor under off: one unit %.2f/255, two units %.2f/255\n", fa * 255, fb * 255);
    EXPECT_GT(fb, kMipFilterWarnAbove);
    EXPECT_NEAR(fa, fb, 1e-6);
    EXPECT_EQ(mipFilterDifference(b, b.drawables.at(0), MipMode::Trilinear, 64, 64), 0.0);
    const std::vector<std::string> w = mipFilterWarnings(b, MipMode::Off, 64, 64);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("LINEAR_MIPMAP_LINEAR"), std::string::npos) << w[0];
    EXPECT_TRUE(mipFilterWarnings(b, MipMode::Gl, 64, 64).empty());
    EXPECT_TRUE(mipFilterWarnings(b, MipMode::Trilinear, 64, 64).empty());
}

TEST(GlDifferencePaths, TheBundledTextureUnitsSceneIsNamedUnderOff) {
    // Its floor, walls and sphere are textured through texgen, TexMat, cube
    // maps and combiners (the multi-unit path), mip-mapped and minified: the
    // GL view filters them trilinearly, so off is named and gl is not.
    RenderSettings s;
    s.width = 160;
    s.height = 120;
    s.mip = MipMode::Off;
    const PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/texture-units.osgt"), s);
    const std::vector<std::string> off = mipFilterWarnings(ps.scene, MipMode::Off, s.width, s.height);
    ASSERT_EQ(off.size(), 1u);
    EXPECT_NE(off[0].find("differs from GL (mip-filter)"), std::string::npos) << off[0];
    EXPECT_TRUE(mipFilterWarnings(ps.scene, MipMode::Gl, s.width, s.height).empty());
}
