// `specula bench --floor` (eval/bench_floor.h): the floor row exists per Embree
// thread count, casts exactly the frame's primary and shadow rays (the counts
// the tracer's own row reports), and the tracer rows carry a positive floor ratio
// in the JSON and CSV.
#include "eval/bench_floor.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "eval/bench.h"
#include "tests/test_util.h"

using namespace specula;
using nlohmann::json;

namespace {

BenchOptions floorOptions(const std::string& scene) {
    BenchOptions o;
    o.scenes = {test::sourcePath(scene)};
    o.accels = {AccelKind::Embree};
    o.threads = {1, 2};
    o.base.width = 72;
    o.base.height = 40;
    o.repeat = 1;
    o.floor = true;
    return o;
}

}  // namespace

TEST(BenchFloor, RowCastsTheTracersPrimaryAndShadowRays) {
    for (const char* scene : {"scenes/mirror-lights.osgt", "scenes/glass.osgt", "scenes/spot-attenuation.osgt"}) {
        BenchOptions o = floorOptions(scene);
        if (std::string(scene) == "scenes/glass.osgt") o.base.spp = 3;  // samples straddle the packets
        BenchReport rep = runBench(o);
        json j = benchJson(rep);
        int floors = 0;
        for (const json& row : j["rows"]) {
            ASSERT_TRUE(row.contains("floor")) << row.dump();
            ASSERT_TRUE(row.contains("floor_ratio"));
            if (row["floor"].get<bool>()) continue;
            // The tracer's row: its floor at the same thread count.
            const json* f = nullptr;
            for (const json& other : j["rows"])
                if (other["floor"].get<bool>() && other["settings"]["threads"] == row["settings"]["threads"])
                    f = &other;
            ASSERT_NE(f, nullptr) << scene << ": no floor row for " << row["label"];
            ++floors;
            EXPECT_EQ((*f)["rays"]["primary"], row["rays"]["primary"]) << scene;
            EXPECT_EQ((*f)["rays"]["shadow"], row["rays"]["shadow"]) << scene;
            EXPECT_GT((*f)["rays"]["shadow"].get<uint64_t>(), 0u) << scene;
            EXPECT_EQ((*f)["rays"]["reflection"], 0);
            EXPECT_EQ((*f)["rays"]["primary"].get<uint64_t>(), uint64_t(o.base.width) * o.base.height * o.base.spp);
            ASSERT_TRUE(row["floor_ratio"].is_number()) << row.dump();
            EXPECT_GT(row["floor_ratio"].get<double>(), 0);
            EXPECT_GT(row["floor_ratio_cpu"].get<double>(), 0);
            EXPECT_GT((*f)["stages_s"]["render"]["median"].get<double>(), 0);
            // Every ray bare: the floor's and the tracer's secondary rays (these scenes blend nothing).
            EXPECT_EQ((*f)["secondary_rays"].get<uint64_t>(),
                      row["rays"]["reflection"].get<uint64_t>() + row["rays"]["refraction"].get<uint64_t>())
                << scene;
            EXPECT_GT((*f)["with_secondary_s"]["median"].get<double>(), 0);
            EXPECT_GT((*f)["with_secondary_cpu_s"]["median"].get<double>(), 0);
            EXPECT_FALSE(row.contains("secondary_rays"));
        }
        EXPECT_EQ(floors, 2) << scene;
        std::string csv = benchCsv(rep);
        EXPECT_NE(csv.find("floor,floor_ratio,floor_ratio_cpu,floor_secondary_rays,floor_with_secondary_s"),
                  std::string::npos);
        EXPECT_NE(benchMarkdown(rep).find("Floor ratio, embree, 2 threads"), std::string::npos);
        EXPECT_NE(benchMarkdown(rep).find("Every ray bare, 2 threads"), std::string::npos);
    }
}

TEST(BenchFloor, RecordedShadowRaysAreTheRendersOwn) {
    // Collected tile by tile, the shadow rays sum to the render's count, and every tile's rays start inside the scene.
    RenderSettings s;
    s.width = 40;
    s.height = 24;
    s.tileSize = 16;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    ThreadPool pool(2);
    RenderOutcome r = renderPrepared(ps, s, pool);
    FloorRays fr = collectFloorRays(ps, s);
    EXPECT_EQ(fr.counts.shadow, r.rays.shadow);
    EXPECT_EQ(fr.counts.primary, r.rays.primary);
    EXPECT_EQ(fr.tracer.reflection, r.rays.reflection);
    EXPECT_GT(r.rays.reflection, 0u);
    ASSERT_EQ(fr.tiles.size(), fr.shadow.size());
    double cpu = 0;
    EXPECT_GT(castFloorRays(ps, s, fr, pool, cpu), 0);
}

namespace {

/// Forwards to the real accelerator, counting how shadow rays arrive.
class CountingAccelerator final : public Accelerator {
public:
    explicit CountingAccelerator(std::unique_ptr<Accelerator> inner) : m_inner(std::move(inner)) {}
    const char* name() const override { return m_inner->name(); }
    bool intersect(const Ray& ray, Hit& hit) const override {
        ++intersects;
        return m_inner->intersect(ray, hit);
    }
    bool occluded(const Ray& ray) const override {
        ++singles;
        return m_inner->occluded(ray);
    }
    void intersectPacket(const Ray* rays, Hit* hits, bool* found, int n) const override {
        m_inner->intersectPacket(rays, hits, found, n);
    }
    bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const override {
        ++intersects;
        return m_inner->intersectFiltered(ray, hit, query);
    }
    bool occludedFiltered(const Ray& ray, const HitQuery& query) const override {
        ++singles;
        return m_inner->occludedFiltered(ray, query);
    }
    void intersectPacketFiltered(const Ray* rays, Hit* hits, bool* found, int n, const HitQuery& query) const override {
        m_inner->intersectPacketFiltered(rays, hits, found, n, query);
    }
    void occludedPacket(const Ray* rays, const bool* active, bool* blocked, int n,
                        const HitQuery* query) const override {
        ++packets;
        for (int i = 0; i < n; ++i) packetRays += active[i];
        m_inner->occludedPacket(rays, active, blocked, n, query);
    }
    uint64_t memoryBytes() const override { return m_inner->memoryBytes(); }
    uint64_t memoryBytesBeside(const RenderScene& scene) const override { return m_inner->memoryBytesBeside(scene); }
    AccelBuildCounts buildCounts() const override { return m_inner->buildCounts(); }
    mutable uint64_t singles = 0, packets = 0, packetRays = 0, intersects = 0;

private:
    std::unique_ptr<Accelerator> m_inner;
};

}  // namespace

TEST(BenchFloor, ShadowRaysReachTheAcceleratorAsTheTracerHandsThemOver) {
    // The tracer hands a primary packet's shadow rays to a light to occludedPacket
    // together and a mirror hit's one by one; the floor records which and casts them
    // the same way (a floor of single rays would be slower than the tracer's own casts).
    RenderSettings s;
    s.width = 40;
    s.height = 24;
    s.tileSize = 16;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    auto* counting = new CountingAccelerator(std::move(ps.accel));
    ps.accel.reset(counting);
    ThreadPool pool(1);
    RenderOutcome r = renderPrepared(ps, s, pool);
    const uint64_t singles = counting->singles, packets = counting->packets, packetRays = counting->packetRays;
    EXPECT_GT(packets, 0u);
    EXPECT_GT(singles, 0u);  // the mirror hits' shadow rays
    EXPECT_EQ(singles + packetRays, r.rays.shadow);
    FloorRays fr = collectFloorRays(ps, s);
    ASSERT_EQ(fr.tiles.size(), fr.shadowGroups.size());
    uint64_t groupsSingle = 0, groupsPacket = 0;
    for (size_t i = 0; i < fr.tiles.size(); ++i) {
        size_t rays = 0;
        for (uint8_t m : fr.shadowGroups[i]) {
            rays += m ? size_t(__builtin_popcount(m)) : 1u;
            (m ? groupsPacket : groupsSingle) += 1;
        }
        EXPECT_EQ(rays, fr.shadow[i].size()) << "tile " << i;
    }
    EXPECT_EQ(groupsSingle, singles);
    EXPECT_EQ(groupsPacket, packets);
    counting->singles = counting->packets = counting->packetRays = counting->intersects = 0;
    double cpu = 0;
    (void)castFloorRays(ps, s, fr, pool, cpu);
    EXPECT_EQ(counting->singles, singles);
    EXPECT_EQ(counting->packets, packets);
    EXPECT_EQ(counting->packetRays, packetRays);
    EXPECT_EQ(counting->intersects, 0u);  // the floor casts no secondary ray
}

TEST(BenchFloor, EveryRayBareAddsTheRendersSecondaryRays) {
    // Every ray the render casts through intersect() — the mirrors' reflection
    // rays, the glass's refraction rays, the rays behind blended surfaces and the
    // walks of shadow rays through blended surfaces (--shadow-through-alpha
    // transmit, the default) — is recorded tile by tile and cast one by one after
    // the tile's shadow rays; the floor's own cast leaves them out.
    struct Case {
        const char* scene;
        int spp;
        bool shadowWalks;  // shadow rays that meet a blended surface go on through intersect()
    };
    for (const Case& c : {Case{"scenes/two-mirrors.osgt", 1, false}, Case{"scenes/glass.osgt", 3, false},
                          Case{"scenes/fragment-state.osgt", 1, true}}) {
        RenderSettings s;
        s.width = 40;
        s.height = 24;
        s.tileSize = 16;
        s.spp = c.spp;
        PreparedScene ps = prepareSceneFile(test::sourcePath(c.scene), s);
        auto* counting = new CountingAccelerator(std::move(ps.accel));
        ps.accel.reset(counting);
        ThreadPool pool(1);  // the counters are plain integers
        RenderOutcome r = renderPrepared(ps, s, pool);
        const uint64_t secondary = r.rays.reflection + r.rays.refraction + r.rays.transparent;
        const uint64_t intersects = counting->intersects;
        EXPECT_GT(secondary, 0u) << c.scene;
        if (c.shadowWalks) {
            EXPECT_GT(intersects, secondary) << c.scene;
        } else {
            EXPECT_EQ(intersects, secondary) << c.scene;
        }
        FloorRays fr = collectFloorRays(ps, s);
        EXPECT_EQ(fr.secondaryCount, intersects) << c.scene;
        ASSERT_EQ(fr.secondary.size(), fr.tiles.size());
        size_t inTiles = 0;
        for (const auto& t : fr.secondary) inTiles += t.size();
        EXPECT_EQ(inTiles, fr.secondaryCount);
        const uint64_t shadowSingles = counting->singles, shadowPackets = counting->packets;
        counting->intersects = counting->singles = counting->packets = 0;
        double cpu = 0;
        EXPECT_GT(castFloorRays(ps, s, fr, pool, cpu, true), 0);
        EXPECT_EQ(counting->intersects, intersects) << c.scene;
        EXPECT_EQ(counting->singles * 2, shadowSingles) << c.scene;  // the recording render cast them too
        EXPECT_EQ(counting->packets * 2, shadowPackets) << c.scene;
    }
}

TEST(BenchFloor, RefusedWithoutEmbree) {
    BenchOptions o = floorOptions("scenes/glass.osgt");
    o.accels = {AccelKind::KdTree};
    EXPECT_THROW(runBench(o), Error);
}
