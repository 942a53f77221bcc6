// The tracer's headers compile without OSG: this file includes them first,
// before anything else, and refuses to build if one of them pulled in an OSG
// header (every OSG class header includes <osg/Config>, which defines
// OSG_CONFIG). The layer check (cmake/check_layers.cmake) says which include
// did it; this is the compiler's word on the whole include closure.
#include "core/accel/accelerator.h"
#include "core/inspect/aov.h"
#include "core/inspect/inspect.h"
#include "core/render/interaction.h"
#include "core/render/renderer.h"
#include "core/render/settings.h"
#include "core/render/tracer.h"
#include "core/scene/scene.h"

#if defined(OSG_CONFIG) || defined(OSG_EXPORT_) || defined(OSG_REF_PTR)
#error "an OSG header reached the tracer's headers (see cmake/check_layers.cmake for the rule)"
#endif

#include <gtest/gtest.h>

#include <type_traits>

namespace specula {
namespace {

TEST(Layers, TracerHeadersHoldPlainData) {
    // What the tracer reads is copyable plain data, with no graph inside.
    EXPECT_TRUE(std::is_copy_constructible_v<RenderScene>);
    RenderScene s;
    auto paths = std::make_shared<NodePathTable>();
    DrawableRecord d;
    d.path = paths->child(paths->child(paths->child(NodePathTable::kTop, "root"), "a/b"), "[Geometry]");
    d.paths = paths.get();
    s.nodePaths = paths;
    s.drawables.push_back(d);
    EXPECT_EQ(s.drawables[0].pathString(), "root/a/b/[Geometry]");
    EXPECT_EQ(s.drawables[0].nameEnds(), (std::vector<uint32_t>{4, 8, 19}));
    EXPECT_EQ(s.drawables[0].pathNames(), (std::vector<std::string>{"root", "a/b", "[Geometry]"}))
        << "names may hold '/': they are cut where extraction recorded their ends";
}

}  // namespace
}  // namespace specula
