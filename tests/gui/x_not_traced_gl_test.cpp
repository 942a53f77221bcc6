// What not_traced names follows OSG's state inheritance as the GL view
// applies it: on each scene of tests/not_traced_cases.h whose state shows in
// the depth buffer (clip planes, polygon modes, a discarding shader), the GL view's coverage
// differs from the tracer's exactly where the quad is named.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "glview/gl_reference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/not_traced_cases.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

TEST(GuiNotTracedGl, NamedExactlyWhereTheGlViewDrawsOtherwise) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    const RenderSettings s = ::specula::test::viewDownZ(64, 48);
    int checked = 0;
    for (const auto& c : ::specula::test::inheritanceCases()) {
        if (!c.glVisible) continue;
        osg::ref_ptr<osg::Node> root = c.make();
        std::vector<std::string> warnings;
        RenderScene scene = extractScene(root.get(), "t", extractOptionsFor(s), warnings);
        bool named = false;
        for (const auto& n : scene.notTraced) named |= n.kind == c.kind;
        std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, scene);
        Tracer tracer(scene, *accel, s);
        const glview::GlReference ref = glview::renderGlReference(root.get(), scene, s, 0.0);
        size_t traced = 0, differ = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                Hit hit;
                const bool t = accel->intersect(tracer.primaryRay(x, y), hit);
                traced += t;
                differ += t != (ref.coverage[size_t(y * s.width + x)] != 0);
            }
        ASSERT_GT(traced, size_t(s.width * s.height / 10)) << c.name << ": the quad is in view";
        // A polygon mode leaves the outline, a clip plane half the quad;
        // elsewhere only the edges' rounding differs.
        const double share = double(differ) / double(traced);
        std::printf("[   info   ] %s: named %d, GL and tracer differ on %.1f%% of the quad\n", c.name.c_str(),
                    int(named), 100 * share);
        EXPECT_EQ(named, share > 0.2) << c.name << ": differ on " << 100 * share << "% of the quad";
        EXPECT_EQ(named, c.named) << c.name;
        ++checked;
    }
    EXPECT_GE(checked, 10);
}

}  // namespace
}  // namespace specula::gui
