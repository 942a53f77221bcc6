// The built-in tiling: the panels share the viewport without covering one
// another (the Trade-off panel, opened on request, lies over the result and
// the timings by design), and together they fill it.
#include <gtest/gtest.h>

#include "app/gui/layout.h"

namespace specula::gui {
namespace {

const char* const kTiled[] = {"Scene",   "Material", "Ray inspector", "GL View",         "Result",
                              "Timings", "Log",      "Lights",        "Render Settings", "Transform"};

TEST(GuiLayoutTiles, PanelsDoNotCoverEachOtherAndFillTheViewport) {
    for (ImVec2 d : {ImVec2(1280, 720), ImVec2(1920, 1080), ImVec2(1024, 600)}) {
        const float top = 19;
        double area = 0;
        for (size_t i = 0; i < std::size(kTiled); ++i) {
            const LayoutRect a = tileFor(kTiled[i], d, top);
            EXPECT_GE(a.x, 0);
            EXPECT_GE(a.y, top);
            EXPECT_LE(a.x + a.w, d.x);
            EXPECT_LE(a.y + a.h, d.y);
            area += double(a.w) * a.h;
            for (size_t j = i + 1; j < std::size(kTiled); ++j) {
                const LayoutRect b = tileFor(kTiled[j], d, top);
                const float ox = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x);
                const float oy = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
                EXPECT_FALSE(ox > 0.5f && oy > 0.5f)
                    << kTiled[i] << " and " << kTiled[j] << " overlap at " << d.x << "x" << d.y;
            }
        }
        EXPECT_NEAR(area, double(d.x) * (d.y - top), 1.0) << "the tiles leave part of the viewport empty";
    }
}

}  // namespace
}  // namespace specula::gui
