#include "eval/bench_floor.h"

#include <algorithm>

#include "eval/bench.h"

namespace specula {

namespace {

/// Forwards every query to the real accelerator and keeps each occluded()
/// ray: what the tracer casts as shadow rays, and how it hands them over (one
/// by one, or a packet's active lanes together); and each single intersect()
/// ray (the primary rays go as packets). One thread only.
class RecordingAccelerator final : public Accelerator {
public:
    explicit RecordingAccelerator(const Accelerator& inner) : m_inner(inner) {}
    const char* name() const override { return m_inner.name(); }
    bool intersect(const Ray& ray, Hit& hit) const override {
        if (secondary) secondary->push_back(ray);
        return m_inner.intersect(ray, hit);
    }
    bool occluded(const Ray& ray) const override {
        if (sink) {
            sink->push_back(ray);
            groups->push_back(0);
        }
        return m_inner.occluded(ray);
    }
    void occludedPacket(const Ray* rays, const bool* active, bool* blocked, int n,
                        const HitQuery* query) const override {
        if (sink) {
            uint8_t mask = 0;
            for (int i = 0; i < n; ++i)
                if (active[i]) {
                    sink->push_back(rays[i]);
                    mask = uint8_t(mask | (1u << i));
                }
            if (mask) groups->push_back(mask);  // 0 stands for a single ray
        }
        m_inner.occludedPacket(rays, active, blocked, n, query);
    }
    void intersectPacket(const Ray* rays, Hit* hits, bool* found, int n) const override {
        m_inner.intersectPacket(rays, hits, found, n);
    }
    bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const override {
        if (secondary) secondary->push_back(ray);
        return m_inner.intersectFiltered(ray, hit, query);
    }
    bool occludedFiltered(const Ray& ray, const HitQuery& query) const override {
        if (sink) {
            sink->push_back(ray);
            groups->push_back(0);
        }
        return m_inner.occludedFiltered(ray, query);
    }
    void intersectPacketFiltered(const Ray* rays, Hit* hits, bool* found, int n, const HitQuery& query) const override {
        m_inner.intersectPacketFiltered(rays, hits, found, n, query);
    }
    uint64_t memoryBytes() const override { return m_inner.memoryBytes(); }
    uint64_t memoryBytesBeside(const RenderScene& scene) const override { return m_inner.memoryBytesBeside(scene); }
    AccelBuildCounts buildCounts() const override { return m_inner.buildCounts(); }
    mutable std::vector<Ray>* sink = nullptr;
    mutable std::vector<uint8_t>* groups = nullptr;
    mutable std::vector<Ray>* secondary = nullptr;

private:
    const Accelerator& m_inner;
};

/// The primary packets of tile `t`, made as Tracer::primaryPacket makes them.
inline void castPrimaries(const Accelerator& accel, const PinholeCamera& cam, int width, int spp, const TileRect& t) {
    constexpr int P = Accelerator::kPacket;
    Ray rays[P];
    Hit hits[P];
    bool found[P];
    const Vec3 eye = cam.eye();
    for (int y = t.y0; y < t.y1; ++y) {
        const int jBegin = t.x0 * spp, jEnd = t.x1 * spp;
        for (int p0 = jBegin - jBegin % P; p0 < jEnd; p0 += P) {
            const int count = std::min(P, width * spp - p0);
            for (int i = 0; i < count; ++i) {
                const int j = p0 + i;
                const int x = spp == 1 ? j : j / spp, k = spp == 1 ? 0 : j % spp;
                const Vec2 sp = Tracer::samplePosition(k, spp);
                rays[i].origin = eye;
                rays[i].dir = cam.direction(float(x) + sp.x, float(y) + sp.y);
                rays[i].tnear = 0;
                rays[i].tfar = Ray().tfar;
            }
            accel.intersectPacket(rays, hits, found, count);
        }
    }
}

/// A tile's recorded shadow rays, handed over as the tracer handed them.
inline void castShadows(const Accelerator& accel, const std::vector<Ray>& rays, const std::vector<uint8_t>& groups) {
    constexpr int P = Accelerator::kPacket;
    const Ray* next = rays.data();
    Ray packet[P];
    for (uint8_t mask : groups) {
        if (!mask) {
            (void)accel.occluded(*next++);
            continue;
        }
        bool active[P], blocked[P];
        for (int i = 0; i < P; ++i) {
            active[i] = (mask >> i) & 1u;
            if (active[i]) packet[i] = *next++;
        }
        accel.occludedPacket(packet, active, blocked, P, nullptr);
    }
}

/// A tile's recorded secondary rays, one by one as the tracer casts them (bare: no hit filter).
inline void castSecondaries(const Accelerator& accel, const std::vector<Ray>& rays) {
    Hit hit;
    for (const Ray& r : rays) (void)accel.intersect(r, hit);
}

/// Primary rays the floor casts in tile `t` (whole packets, as the tracer casts them).
uint64_t primariesOf(int width, int spp, const TileRect& t) {
    constexpr int P = Accelerator::kPacket;
    uint64_t n = 0;
    const int jBegin = t.x0 * spp, jEnd = t.x1 * spp;
    for (int p0 = jBegin - jBegin % P; p0 < jEnd; p0 += P) n += uint64_t(std::min(P, width * spp - p0));
    return n * uint64_t(t.y1 - t.y0);
}

}  // namespace

FloorRays collectFloorRays(const PreparedScene& ps, const RenderSettings& s) {
    FloorRays fr;
    fr.tiles = centreFirstTiles(s.width, s.height, s.tileSize);
    fr.shadow.resize(fr.tiles.size());
    fr.shadowGroups.resize(fr.tiles.size());
    fr.secondary.resize(fr.tiles.size());
    RecordingAccelerator rec(*ps.accel);
    Tracer tracer(ps.scene, rec, s);
    std::vector<Vec3> pixels(size_t(s.tileSize) * size_t(s.tileSize));
    for (size_t i = 0; i < fr.tiles.size(); ++i) {
        const TileRect& t = fr.tiles[i];
        rec.sink = &fr.shadow[i];
        rec.groups = &fr.shadowGroups[i];
        rec.secondary = &fr.secondary[i];
        renderTile(tracer, t, pixels.data(), size_t(t.x1 - t.x0), fr.tracer);
        fr.counts.primary += primariesOf(s.width, s.spp, t);
        fr.counts.shadow += fr.shadow[i].size();
        fr.secondaryCount += fr.secondary[i].size();
    }
    return fr;
}

double castFloorRays(const PreparedScene& ps, const RenderSettings& s, const FloorRays& rays, ThreadPool& pool,
                     double& cpuSeconds, bool withSecondary) {
    const Accelerator& accel = *ps.accel;
    const PinholeCamera cam(ps.scene.camera, s.width, s.height);
    const double cpu0 = processCpuSeconds();
    const double t0 = nowSeconds();
    pool.parallelFor(rays.tiles.size(), [&](size_t i, int) {
        (void)castPrimaries(accel, cam, s.width, s.spp, rays.tiles[i]);
        castShadows(accel, rays.shadow[i], rays.shadowGroups[i]);
        if (withSecondary) castSecondaries(accel, rays.secondary[i]);
    });
    const double seconds = nowSeconds() - t0;
    cpuSeconds = processCpuSeconds() - cpu0;
    return seconds;
}

}  // namespace specula
