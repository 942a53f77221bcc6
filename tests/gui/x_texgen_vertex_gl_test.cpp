// View-dependent texgen against OSG's own GL rendering: on coarse geometry,
// where GL's per-vertex sphere and reflection maps part from the true
// reflection the tracer evaluates at every hit, --texgen vertex draws what the
// GL view draws, the default measurably apart from it, and the warning names
// the drawable (docs/rendering-model.md, "Per hit, not per vertex").
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/TexEnv>
#include <osg/TexGen>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>

#include "core/render/texgen_difference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

/// A smooth RGB image: red along s, green along t, so a shift of the
/// coordinates shows as a change of colour everywhere, not only at edges.
osg::ref_ptr<osg::Image> ramp(int size, float blue) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_RGB, GL_UNSIGNED_BYTE);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            unsigned char* p = img->data(unsigned(x), unsigned(y));
            p[0] = (unsigned char)(255 * x / (size - 1));
            p[1] = (unsigned char)(255 * y / (size - 1));
            p[2] = (unsigned char)(255 * blue);
        }
    return img;
}

void linearFilters(osg::Texture* tex) {
    // No mip maps: --mip off (the default) filters as GL does, only texgen differs.
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    tex->setWrap(osg::Texture::WRAP_R, osg::Texture::CLAMP_TO_EDGE);
}

/// A ball of 8 x 4 cells, unlit, its texture replacing the colour, its
/// coordinates generated in `mode`, read from `tex`.
osg::ref_ptr<osg::Node> coarseBall(osg::TexGen::Mode mode, osg::Texture* tex) {
    osg::ref_ptr<osg::Geometry> g = t::makeSphere({0, 0, 0}, 1.2f, 8, 4);
    g->setTexCoordArray(0, nullptr);
    osg::ref_ptr<osg::Geode> ball = t::geodeOf(g.get(), "ball");
    t::setUnlit(ball.get());
    osg::StateSet* ss = ball->getOrCreateStateSet();
    ss->setTextureAttributeAndModes(0, tex);
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(mode);
    ss->setTextureAttributeAndModes(0, tg.get());
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(ball.get());
    return root;
}

osg::ref_ptr<osg::Node> sphereMappedBall() {
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(ramp(64, 0.5f).get());
    linearFilters(tex.get());
    return coarseBall(osg::TexGen::SPHERE_MAP, tex.get());
}

osg::ref_ptr<osg::Node> cubeMappedBall() {
    osg::ref_ptr<osg::TextureCubeMap> cube = new osg::TextureCubeMap;
    for (unsigned f = 0; f < 6; ++f) cube->setImage(f, ramp(32, float(f) / 5.f).get());
    linearFilters(cube.get());
    return coarseBall(osg::TexGen::REFLECTION_MAP, cube.get());
}

TEST(GuiTexgenVertexGl, CoarseTexgenIsDrawnAsTheGlViewDrawsItUnderVertex) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    struct Named {
        const char* name;
        std::function<osg::ref_ptr<osg::Node>()> make;
    };
    // Measured (Mesa llvmpipe): see the printed lines; the limits leave room for GL's
    // rasterisation rules and 8-bit texel filtering.
    const Named cases[] = {{"sphere-mapped ball of 8 x 4 cells", sphereMappedBall},
                           {"cube-mapped ball (REFLECTION_MAP)", cubeMappedBall}};
    for (const Named& c : cases) {
        osg::ref_ptr<osg::Node> root = c.make();
        RenderSettings s = t::viewDownZ(128, 96);
        s.depth = 0;
        const test::TracedAgainstGl hit = test::traceAgainstGl(root.get(), s);
        s.texgen = TexgenAt::Vertex;
        const test::TracedAgainstGl vertex = test::traceAgainstGl(root.get(), s);
        const double figure = texgenDifference(hit.scene, hit.scene.drawables.at(0), s.mip, s.width, s.height);
        std::printf("[   info   ] %s: --texgen hit %.2f/255, vertex %.2f/255 over %d pixels; figure %.1f/255\n", c.name,
                    hit.meanDiff, vertex.meanDiff, vertex.pixels, figure * 255);
        EXPECT_GT(vertex.pixels, 2000) << c.name;
        EXPECT_LT(vertex.meanDiff, 1.5) << c.name;
        EXPECT_GT(hit.meanDiff, 4.0) << c.name;
        EXPECT_GT(figure, kTexgenWarnAbove) << c.name;
        EXPECT_EQ(texgenWarnings(hit.scene, TexgenAt::Hit, s.mip, s.width, s.height).size(), 1u) << c.name;
        EXPECT_TRUE(texgenWarnings(hit.scene, TexgenAt::Vertex, s.mip, s.width, s.height).empty()) << c.name;
    }
}

}  // namespace
}  // namespace specula::gui
