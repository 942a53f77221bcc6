// `--mip gl` against OSG's own GL rendering: each texture minified with its
// own min filter, as the GL view does, where the other modes impose one
// filter on every texture (docs/rendering-model.md, "Mip-mapping"). A floor
// receding from the camera, its checker minified, unlit so that only the
// texture filtering can differ.
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/Image>
#include <osg/Texture2D>

#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

osg::ref_ptr<osg::Node> checkerFloor(osg::Texture::FilterMode minFilter, float maxAnisotropy = 1.f) {
    // 128 x 128 texels in squares of 8, repeated 12 times over a 6 x 40 floor.
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(128, 128, 1, GL_RGB, GL_UNSIGNED_BYTE);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
            unsigned char* p = img->data(x, y);
            const bool on = ((x / 8) + (y / 8)) % 2 == 0;
            p[0] = on ? 230 : 30, p[1] = on ? 200 : 60, p[2] = on ? 40 : 160;
        }
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img.get());
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::REPEAT);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::REPEAT);
    tex->setFilter(osg::Texture::MIN_FILTER, minFilter);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    tex->setMaxAnisotropy(maxAnisotropy);
    osg::ref_ptr<osg::Geometry> g = t::makeQuad(-3, -3, 3, 37, 0);
    osg::ref_ptr<osg::Vec2Array> uv = new osg::Vec2Array;
    for (const osg::Vec2& c : {osg::Vec2(0, 0), osg::Vec2(2, 0), osg::Vec2(2, 12), osg::Vec2(0, 12)}) uv->push_back(c);
    g->setTexCoordArray(0, uv.get(), osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> floor = t::geodeOf(g.get(), "floor");
    osg::StateSet* ss = floor->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, tex.get());
    ss->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(floor.get());
    return root;
}

/// 160 x 120 from 1.2 above the floor's near end, looking down its length.
RenderSettings floorView() {
    RenderSettings s;
    s.width = 160;
    s.height = 120;
    s.threads = 1;
    s.headlight = false;
    s.camera.eye = Vec3d(0, -6, 1.2);
    s.camera.center = Vec3d(0, 4, 0);
    s.camera.up = Vec3(0, 0, 1);
    return s;
}

TEST(GuiTextureFilterGl, EachTextureIsMinifiedWithItsOwnFilterUnderMipGl) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    RenderSettings s = floorView();
    struct Case {
        const char* name;
        osg::Texture::FilterMode filter;
        MipMode imposed;  // the one filter that is not the texture's
    };
    // Measured (Mesa llvmpipe): LINEAR under trilinear 33.2/255, under gl 0.04; NEAREST_MIPMAP_NEAREST under
    // trilinear 29.4, under gl 1.04; LINEAR_MIPMAP_LINEAR under off 31.2, under gl (trilinear) 2.01.
    const Case cases[] = {
        {"LINEAR", osg::Texture::LINEAR, MipMode::Trilinear},
        {"NEAREST_MIPMAP_NEAREST", osg::Texture::NEAREST_MIPMAP_NEAREST, MipMode::Trilinear},
        {"LINEAR_MIPMAP_LINEAR", osg::Texture::LINEAR_MIPMAP_LINEAR, MipMode::Off},
    };
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Node> root = checkerFloor(c.filter);
        s.mip = c.imposed;
        const test::TracedAgainstGl imposed = test::traceAgainstGl(root.get(), s);
        s.mip = MipMode::Gl;
        const test::TracedAgainstGl own = test::traceAgainstGl(root.get(), s);
        std::printf("[   info   ] min filter %s: --mip %s %.2f/255, --mip gl %.2f/255 over %d pixels\n", c.name,
                    toString(c.imposed), imposed.meanDiff, own.meanDiff, own.pixels);
        EXPECT_GT(own.pixels, 6000) << c.name;
        EXPECT_LT(own.meanDiff, 2.5) << c.name;
        EXPECT_GT(imposed.meanDiff, own.meanDiff + 2.0) << c.name;
    }
}

// A texture with a maximum anisotropy: GL filters its minification
// anisotropically (EXT_texture_filter_anisotropic), and so does --mip gl.
TEST(GuiTextureFilterGl, AnAnisotropicTextureIsFilteredAsTheGlViewFiltersIt) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    RenderSettings s = floorView();
    osg::ref_ptr<osg::Node> root = checkerFloor(osg::Texture::LINEAR_MIPMAP_LINEAR, 16.f);
    s.mip = MipMode::Trilinear;  // what --mip gl drew before it read the anisotropy
    const test::TracedAgainstGl trilinear = test::traceAgainstGl(root.get(), s);
    s.mip = MipMode::Gl;
    const test::TracedAgainstGl own = test::traceAgainstGl(root.get(), s);
    std::printf(
        "[   info   ] LINEAR_MIPMAP_LINEAR, max anisotropy 16: --mip trilinear %.2f/255, --mip gl %.2f/255 "
        "over %d pixels\n",
        trilinear.meanDiff, own.meanDiff, own.pixels);
    // Measured (Mesa llvmpipe): trilinear 6.34/255, gl 6.05/255 (a plain trilinear texture: 2.01).
    // GL does filter it otherwise; Specula's N-tap filter is closer to it than trilinear, not the
    // same: Mesa's anisotropic taps and weights are its own (docs/rendering-model.md, "Mip modes").
    EXPECT_GT(own.pixels, 6000);
    EXPECT_GT(trilinear.meanDiff, 4.0) << "GL filters the anisotropic texture otherwise than trilinearly";
    EXPECT_LT(own.meanDiff, trilinear.meanDiff);
}

}  // namespace
}  // namespace specula::gui
