// A PreparedScene may be moved with any accelerator attached: into a map (as
// the sweep's scene cache does), by move assignment, its RenderScene moved
// out into a shared_ptr (as the workbench holds scenes), the source
// destroyed each time, and at last with nobody but the accelerator holding
// the graph. Every accelerator must trace exactly as before. Then the case
// that crashed: sweeps with the OSG accelerators (kdtree, none, and all
// three as an axis) on the default scene, in-process and through the
// `specula` binary.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/scene/loader.h"
#include "eval/sweep.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

const std::string kDefaultScene = "scenes/mirror-lights.osgt";

RenderSettings tiny(AccelKind accel, int w = 48, int h = 32) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.depth = 3;  // the mirrors' bounces trace through the accelerator too
    s.threads = 2;
    s.tileSize = 8;
    s.accel = accel;
    return s;
}

Image renderWith(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s) {
    Tracer tracer(scene, accel, s);
    ThreadPool pool(s.threads);
    Image img(s.width, s.height);
    RayCounts rays;
    EXPECT_TRUE(renderImage(tracer, pool, s.tileSize, img, rays));
    return img;
}

/// Float-equal pixel by pixel; the first difference in the failure.
::testing::AssertionResult sameImage(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) return ::testing::AssertionFailure() << "sizes differ";
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            if (a.at(x, y) != b.at(x, y))
                return ::testing::AssertionFailure()
                       << "pixel (" << x << ", " << y << ") differs: " << a.at(x, y).x << " vs " << b.at(x, y).x;
    return ::testing::AssertionSuccess();
}

class PreparedSceneMove : public ::testing::TestWithParam<AccelKind> {};

}  // namespace

TEST_P(PreparedSceneMove, TracesAsBeforeAfterEveryMove) {
    const RenderSettings s = tiny(GetParam());
    const std::string path = test::sourcePath(kDefaultScene);
    osg::ref_ptr<osg::Node> root = loadSceneFile(path);

    auto source = std::make_unique<PreparedScene>(prepareSceneGraph(root.get(), path, s));
    ASSERT_STREQ(source->accel->name(), toString(GetParam()));
    const Image before = renderWith(source->scene, *source->accel, s);

    // Into a map node, as the sweep's scene cache does; the source is gone.
    std::map<int, PreparedScene> cache;
    cache.emplace(0, std::move(*source));
    source.reset();
    EXPECT_TRUE(sameImage(before, renderWith(cache.at(0).scene, *cache.at(0).accel, s))) << "after a move into a map";

    // Move assignment, then the map is cleared.
    PreparedScene assigned;
    assigned = std::move(cache.at(0));
    cache.clear();
    EXPECT_TRUE(sameImage(before, renderWith(assigned.scene, *assigned.accel, s))) << "after a move assignment";

    // The RenderScene and the accelerator taken apart, as the workbench
    // holds them (shared_ptr<const RenderScene> beside the accelerator).
    auto scene = std::make_shared<const RenderScene>(std::move(assigned.scene));
    std::unique_ptr<Accelerator> accel = std::move(assigned.accel);
    assigned = PreparedScene{};
    EXPECT_TRUE(sameImage(before, renderWith(*scene, *accel, s))) << "after moving the RenderScene out";

    // Nobody but the accelerator (and the drawables' own references) keeps
    // the graph's group nodes alive (the scene's SceneGraphBinding went with
    // the PreparedScene above): the OSG paths walk them from the root.
    RenderScene copy = *scene;
    scene.reset();
    root = nullptr;
    EXPECT_TRUE(sameImage(before, renderWith(copy, *accel, s))) << "with only the accelerator holding the graph";
}

INSTANTIATE_TEST_SUITE_P(Accels, PreparedSceneMove,
                         ::testing::Values(AccelKind::Embree, AccelKind::KdTree, AccelKind::None),
                         [](const ::testing::TestParamInfo<AccelKind>& i) { return std::string(toString(i.param)); });

// runSweep's scene cache moves the prepared scenes it builds into a map.
TEST(SweepWithOsgAccelerators, EveryAcceleratorAsBaseAndAsAxis) {
    struct Case {
        AccelKind base;
        SweepAxis axis;
    };
    const Case cases[] = {{AccelKind::KdTree, parseSweepAxis("depth=1,2")},
                          {AccelKind::None, parseSweepAxis("depth=1,2")},
                          {AccelKind::Embree, parseSweepAxis("accel=embree,kdtree,none")}};
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(toString(c.base)) + ", " + c.axis.key);
        SweepOptions opt;
        opt.scene = test::sourcePath(kDefaultScene);
        opt.base = tiny(c.base, 24, 16);
        opt.axes = {c.axis};
        opt.reference = defaultReference(opt.base);
        opt.repeat = 1;
        SweepResult r = runSweep(opt);
        ASSERT_EQ(r.rows.size(), c.axis.values.size());
        for (size_t i = 0; i < r.rows.size(); ++i) {
            const SweepRow& row = r.rows[i];
            if (c.axis.key == "accel")
                EXPECT_EQ(toString(row.settings.accel), c.axis.values[i]);
            else
                EXPECT_EQ(row.settings.accel, c.base);
            EXPECT_EQ(row.rays.primary, uint64_t(24 * 16));
            EXPECT_TRUE(std::isfinite(row.error.rmse));
            EXPECT_EQ(row.error.nonFinite, 0u);
            EXPECT_EQ(row.renderTimes.size(), 1u);
        }
        if (c.axis.key == "accel") {
            // The three accelerators render the same image (tests/matrix_test.cpp
            // bounds the difference), so their errors against one reference agree.
            for (size_t i = 1; i < r.rows.size(); ++i)
                EXPECT_NEAR(r.rows[i].error.rmse, r.rows[0].error.rmse, 2e-3) << r.rows[i].varied[0].second;
        }
    }
}

namespace {

struct SweepCliCase {
    const char* name;
    const char* flags;
    std::vector<std::string> accels;  // of the rows, in order
};

class SweepCli : public ::testing::TestWithParam<SweepCliCase> {};

}  // namespace

// The command lines that exited with SIGSEGV: exit 0 and a complete report.
TEST_P(SweepCli, OsgAcceleratorsOnTheDefaultScene) {
    const SweepCliCase& c = GetParam();
    test::TempDir dir;
    const std::string out = dir.file("sweep.json");
    std::string log;
    int rc = test::runSpecula("sweep " + test::shellQuote(test::sourcePath(kDefaultScene)) + " " + c.flags +
                                  " --width 24 --height 16 --threads 2 --repeat 1 --out " + test::shellQuote(out),
                              &log);
    ASSERT_EQ(rc, 0) << log;
    EXPECT_NE(log.find("| settings |"), std::string::npos) << log;
    nlohmann::json j = nlohmann::json::parse(test::readFileBytes(out));
    ASSERT_EQ(j["rows"].size(), c.accels.size()) << j.dump(1);
    for (size_t i = 0; i < c.accels.size(); ++i) {
        const nlohmann::json& row = j["rows"][i];
        EXPECT_EQ(row["settings"]["accel"], c.accels[i]);
        EXPECT_GT(row["time_s"].get<double>(), 0.0);
        EXPECT_GT(row["rays"].get<double>(), 0.0);
        EXPECT_TRUE(row["rmse"].is_number()) << row.dump();
    }
    EXPECT_EQ(j["reference"]["settings"]["accel"], "embree");
}

INSTANTIATE_TEST_SUITE_P(
    Crash, SweepCli,
    ::testing::Values(SweepCliCase{"kdtree", "--accel kdtree --vary depth=1,2", {"kdtree", "kdtree"}},
                      SweepCliCase{"none", "--accel none --vary depth=1,2", {"none", "none"}},
                      SweepCliCase{"accel_axis", "--vary accel=embree,kdtree,none", {"embree", "kdtree", "none"}}),
    [](const ::testing::TestParamInfo<SweepCliCase>& i) { return std::string(i.param.name); });
