// A texture's maximum anisotropy (osg::Texture::setMaxAnisotropy, GL's
// EXT_texture_filter_anisotropic) under --mip gl: a mip-mapped minification
// takes up to that many taps along the footprint, the aniso mode's filter
// with the texture's own min filter and limit (docs/rendering-model.md,
// "Mip modes"). The GL comparison is GuiTextureFilterGl in
// tests/gui/x_texture_filter_gl_test.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/Geometry>
#include <osg/Texture2D>

#include "core/render/mip_difference.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// The receding checker floor of the mip tests, its texture's maximum anisotropy `most`.
osg::ref_ptr<osg::Geode> floorWith(float most) {
    osg::ref_ptr<osg::Geode> g = test::floorGeode(-20, -2, 20, 60, 1, 1, test::checkerImage(64, 4).get());
    auto* tex =
        dynamic_cast<osg::Texture2D*>(g->getOrCreateStateSet()->getTextureAttribute(0, osg::StateAttribute::TEXTURE));
    tex->setMaxAnisotropy(most);
    return g;
}

std::vector<Vec3> render(float most, MipMode mode) {
    const RenderSettings s = test::viewFrom({0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, 48, mode);
    test::TraceScene ts(floorWith(most).get(), s);
    std::vector<Vec3> px;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) px.push_back(ts.pixel(x, y));
    return px;
}

int differing(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    int n = 0;
    for (size_t i = 0; i < a.size(); ++i) n += !(a[i] == b[i]);
    return n;
}

}  // namespace

TEST(MaxAnisotropy, GlFiltersWithTheTexturesOwnLimit) {
    // Limit 1 (GL's default): --mip gl is the texture's own trilinear filter, bit for bit.
    EXPECT_EQ(differing(render(1, MipMode::Gl), render(1, MipMode::Trilinear)), 0);
    // Limit 16 with LINEAR_MIPMAP_LINEAR: the aniso mode's filter, bit for bit.
    const std::vector<Vec3> sixteen = render(16, MipMode::Gl);
    EXPECT_EQ(differing(sixteen, render(16, MipMode::Aniso)), 0);
    const int apart = differing(sixteen, render(16, MipMode::Trilinear));
    EXPECT_GT(apart, 200) << "the floor recedes: many pixels have anisotropic footprints";
    // A limit beyond GL's (a file may say anything) is GL's 16.
    EXPECT_EQ(differing(render(1e30f, MipMode::Gl), sixteen), 0);
    // Limit 2: fewer taps than 16 where the footprint is longer, so between the two.
    const std::vector<Vec3> two = render(2, MipMode::Gl);
    EXPECT_GT(differing(two, sixteen), 0);
    EXPECT_GT(differing(two, render(2, MipMode::Trilinear)), 0);
}

/// floorWith's floor as a 24 x 24 grid of cells, so the warning's points
/// (16 per triangle) reach the distance where the texture is minified.
osg::ref_ptr<osg::Geode> gridFloorWith(float most) {
    osg::ref_ptr<osg::Geode> g = floorWith(most);
    osg::Geometry* geom = g->getDrawable(0)->asGeometry();
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    auto* uv = new osg::Vec2Array;
    constexpr int kCells = 24;
    for (int j = 0; j <= kCells; ++j)
        for (int i = 0; i <= kCells; ++i) {
            const float x = -20.f + 40.f * float(i) / kCells, y = -2.f + 62.f * float(j) / kCells;
            v->push_back({x, y, 0});
            n->push_back({0, 0, 1});
            uv->push_back({x, y});
        }
    auto* tris = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int j = 0; j < kCells; ++j)
        for (int i = 0; i < kCells; ++i) {
            const unsigned a = unsigned(j * (kCells + 1) + i), b = a + 1, c = a + kCells + 1, d = c + 1;
            for (unsigned k : {a, b, d, a, d, c}) tris->push_back(k);
        }
    geom->setVertexArray(v);
    geom->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    geom->setTexCoordArray(0, uv, osg::Array::BIND_PER_VERTEX);
    geom->removePrimitiveSet(0, geom->getNumPrimitiveSets());
    geom->addPrimitiveSet(tris);
    return g;
}

TEST(MaxAnisotropy, TheMipFilterWarningKnowsTheGlViewFiltersAnisotropically) {
    const RenderSettings s = test::viewFrom({0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, 64, MipMode::Trilinear);
    test::TraceScene plain(gridFloorWith(1).get(), s), aniso(gridFloorWith(16).get(), s);
    // Trilinear is a plain mip-mapped texture's own filter, not an anisotropic one's.
    EXPECT_EQ(mipFilterDifference(plain.scene(), plain.scene().drawables.at(0), MipMode::Trilinear, 64, 64), 0.0);
    const double figure = mipFilterDifference(aniso.scene(), aniso.scene().drawables.at(0), MipMode::Trilinear, 64, 64);
    EXPECT_GT(figure, 0.0);
    // Under --mip aniso the limit-16 texture is filtered as GL filters it: no figure.
    EXPECT_EQ(mipFilterDifference(aniso.scene(), aniso.scene().drawables.at(0), MipMode::Aniso, 64, 64), 0.0);
    std::printf("[   info   ] trilinear against GL's anisotropic filter: %.1f/255\n", figure * 255);
    if (figure > kMipFilterWarnAbove) {
        const std::vector<std::string> w = mipFilterWarnings(aniso.scene(), MipMode::Trilinear, 64, 64);
        ASSERT_EQ(w.size(), 1u);
        EXPECT_NE(w[0].find("anisotropic up to 16"), std::string::npos) << w[0];
    }
}
