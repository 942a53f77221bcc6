// The workbench's memory figures: each pass's record carries the bytes per
// part the Timings panel shows and the job log exports (docs/performance.md, "Memory").
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/render/memory.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

TEST(GuiMemory, EachPassRecordsItsBytesPerPart) {
    RenderSettings rs;
    rs.width = 120;
    rs.height = 68;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    const AppState& app = s.state();
    const TimingRecord* r = app.history.lastComplete();
    ASSERT_NE(r, nullptr);
    ASSERT_NE(app.scene, nullptr);
    EXPECT_EQ(r->memory.geometryBytes, sceneGeometryBytes(*app.scene));
    EXPECT_EQ(r->memory.textureBytes, sceneTextureBytes(*app.scene));
    EXPECT_GT(r->memory.textureBytes, 0u);  // the default scene has textures
    EXPECT_GT(r->memory.bvhBytes, 0u);
    // The view's image and the full-size pass: 12 bytes a pixel each.
    EXPECT_EQ(r->memory.framebufferBytes, 2u * 120 * 68 * 12);
    EXPECT_GE(r->memory.peakRssBytes, r->memory.accountedBytes());
    nlohmann::json j = nlohmann::json::parse(app.history.toJson());
    const auto& last = j["renders"].back();
    ASSERT_TRUE(last.contains("memory")) << last.dump();
    EXPECT_EQ(last["memory"]["geometry_bytes"].get<uint64_t>(), r->memory.geometryBytes);
    EXPECT_EQ(last["memory"]["framebuffer_bytes"].get<uint64_t>(), r->memory.framebufferBytes);
}

}  // namespace
}  // namespace specula::gui
