// The normal-length cases (tests/normal_length_cases.h) against OSG's own GL
// rendering of the same graphs: GL_NORMALIZE off by default, so a scaled
// transform or non-unit and zero normals light at that length in the GL view,
// and the tracer draws the quad's centre as GL does.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/accel/accelerator.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "glview/gl_reference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/normal_length_cases.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

TEST(GuiNormalLengthsGl, TheTracerLightsEachCaseAsTheGlViewDoes) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    const RenderSettings s = ::specula::test::viewDownZ(64, 48);
    int checked = 0;
    for (const auto& c : ::specula::test::normalLengthCases()) {
        osg::ref_ptr<osg::Node> root = c.make();
        std::vector<std::string> warnings;
        RenderScene scene = extractScene(root.get(), "t", extractOptionsFor(s), warnings);
        std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, scene);
        Tracer tracer(scene, *accel, s);
        const glview::GlReference ref = glview::renderGlReference(root.get(), scene, s, 0.0);
        // The 3 x 3 pixels around the centre: covered by the quad, or by the point at its centre.
        int worst = 0;
        for (int y = s.height / 2 - 1; y <= s.height / 2 + 1; ++y)
            for (int x = s.width / 2 - 1; x <= s.width / 2 + 1; ++x) {
                const size_t i = size_t(y * s.width + x);
                ASSERT_TRUE(ref.coverage[i]) << c.name << ": GL drew nothing at " << x << ", " << y;
                RayCounts rc;
                const Vec3 traced = tracer.tracePixel(x, y, rc);
                worst = std::max(worst, std::abs(::specula::test::byteOf(traced.x) - int(ref.rgb[3 * i])));
            }
        std::printf("[   info   ] %s: GL %d/255, traced and GL differ by up to %d/255\n", c.name.c_str(),
                    int(ref.rgb[3 * size_t(s.height / 2 * s.width + s.width / 2)]), worst);
        // GL lights the quad's vertices, the tracer each pixel: the same value on a flat quad.
        EXPECT_LE(worst, 2) << c.name;
        ++checked;
    }
    EXPECT_GE(checked, 11);
}

}  // namespace
}  // namespace specula::gui
