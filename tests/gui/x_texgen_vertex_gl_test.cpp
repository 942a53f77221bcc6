// View-dependent texgen against OSG's own GL rendering: on coarse geometry,
// where GL's per-vertex sphere and reflection maps part from the true
// reflection the tracer evaluates at every hit, --texgen vertex draws what the
// GL view draws, the default measurably apart from it, and the warning names
// the drawable (docs/rendering-model.md, "Per hit, not per vertex").
#include <gtest/gtest.h>

#include <cstdio>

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
    };
    // Measured (Mesa llvmpipe): sphere map 9.10/255 per hit, 0.00/255 per vertex (figure
    // 11.9/255); cube map 8.42 and 0.45/255 (figure 21.2/255). The limits leave room for
    // GL's rasterisation rules and 8-bit texel filtering.
    const Named cases[] = {{"sphere-mapped ball of 8 x 4 cells", osg::TexGen::SPHERE_MAP},
                           {"cube-mapped ball (REFLECTION_MAP)", osg::TexGen::REFLECTION_MAP}};
    for (const Named& c : cases) {
        osg::ref_ptr<osg::Group> root = t::texgenBall(c.mode);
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
    }
}

}  // namespace
}  // namespace specula::gui
