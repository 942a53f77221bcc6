// View-dependent texgen against OSG's own GL rendering: on coarse geometry,
// where GL's per-vertex sphere and reflection maps part from the true
// reflection the tracer evaluates at every hit, --texgen vertex draws what the
// GL view draws, the default measurably apart from it, and the warning names
// the drawable (docs/rendering-model.md, "Per hit, not per vertex").
#include <gtest/gtest.h>

#include <cstdio>
#include <osg/MatrixTransform>

#include "core/render/texgen_difference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

namespace t = ::specula::test;

TEST(GuiTexgenVertexGl, CoarseTexgenIsDrawnAsTheGlViewDrawsItUnderVertex) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    struct Named {
        const char* name;
        osg::TexGen::Mode mode;
        float scale;         // under a MatrixTransform scaling by this (1: none)
        double vertexBelow;  // --texgen vertex against GL, 8-bit steps
    };
    // Measured (Mesa llvmpipe): sphere map 9.10/255 per hit, 0.00/255 per vertex (figure
    // 11.9/255); cube map 8.42 and 0.45/255 (figure 21.2/255, the cube's filtering the rest).
    // Scaled by 0.5 with GL_NORMALIZE off (as the viewer leaves it), GL's eye-space normals
    // are twice unit length and its texgen uses them so: 20.03 per hit, 0.01 per vertex
    // (0.96 with unit normals at the vertices).
    const Named cases[] = {{"sphere-mapped ball of 8 x 4 cells", osg::TexGen::SPHERE_MAP, 1.f, 0.5},
                           {"cube-mapped ball (REFLECTION_MAP)", osg::TexGen::REFLECTION_MAP, 1.f, 1.5},
                           {"sphere-mapped ball scaled by 0.5", osg::TexGen::SPHERE_MAP, 0.5f, 0.5}};
    for (const Named& c : cases) {
        osg::ref_ptr<osg::Group> root = t::texgenBall(c.mode);
        if (c.scale != 1.f) {
            osg::ref_ptr<osg::MatrixTransform> xf =
                new osg::MatrixTransform(osg::Matrix::scale(c.scale, c.scale, c.scale));
            xf->addChild(root.get());
            root = new osg::Group;
            root->addChild(xf.get());
        }
        RenderSettings s = t::viewDownZ(128, 96);
        s.depth = 0;
        const test::TracedAgainstGl hit = test::traceAgainstGl(root.get(), s);
        s.texgen = TexgenAt::Vertex;
        const test::TracedAgainstGl vertex = test::traceAgainstGl(root.get(), s);
        const double figure = texgenDifference(hit.scene, hit.scene.drawables.at(0), s.mip, s.width, s.height);
        std::printf("[   info   ] %s: --texgen hit %.2f/255, vertex %.2f/255 over %d pixels; figure %.1f/255\n", c.name,
                    hit.meanDiff, vertex.meanDiff, vertex.pixels, figure * 255);
        EXPECT_GT(vertex.pixels, 2000) << c.name;
        EXPECT_LT(vertex.meanDiff, c.vertexBelow) << c.name;
        EXPECT_GT(hit.meanDiff, 4.0) << c.name;
        EXPECT_GT(figure, kTexgenWarnAbove) << c.name;
    }
}

}  // namespace
}  // namespace specula::gui
