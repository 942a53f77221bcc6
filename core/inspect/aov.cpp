#include "core/inspect/aov.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include "core/base/error.h"
#include "core/render/texture_sampling.h"
#include "core/render/tracer.h"
#include "core/scene/instancing.h"

namespace specula {

const char* toString(AovKind k) {
    switch (k) {
        case AovKind::Depth:
            return "depth";
        case AovKind::Normal:
            return "normal";
        case AovKind::Albedo:
            return "albedo";
        case AovKind::ObjectId:
            return "object-id";
        case AovKind::Rays:
            return "rays";
        case AovKind::Recursion:
            return "recursion";
        case AovKind::Mip:
            return "mip";
        case AovKind::Time:
            return "time";
    }
    return "?";
}

const std::vector<AovKind>& allAovs() {
    static const std::vector<AovKind> all{AovKind::Depth, AovKind::Normal,    AovKind::Albedo, AovKind::ObjectId,
                                          AovKind::Rays,  AovKind::Recursion, AovKind::Mip,    AovKind::Time};
    return all;
}

AovKind parseAov(const std::string& s, const std::string& what) {
    std::string names;
    for (AovKind k : allAovs()) {
        if (s == toString(k)) return k;
        names += std::string(names.empty() ? "" : ", ") + toString(k);
    }
    throw Error(what + ": '" + s + "' is not one of " + names);
}

AovEncoding aovEncodingForPath(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".exr" || ext == ".hdr" ? AovEncoding::Data : AovEncoding::Display;
}

namespace {

/// Keeps, for one pixel at a time, only what the AOVs need from the trace.
class AovRecorder final : public TraceRecorder {
public:
    explicit AovRecorder(const RenderScene* scene = nullptr) : m_scene(scene) {}

    void reset() {
        m_generation.clear();
        m_firstRoot = -1;
        deepest = 0;
        hasHit = false;
        mip = -1.f;
    }

    int beginRay(int parent, RayKind, const Ray& ray, Vec3, int) override {
        int id = int(m_generation.size());
        int gen = parent < 0 ? 0 : m_generation[size_t(parent)] + 1;
        m_generation.push_back(gen);
        deepest = std::max(deepest, gen);
        if (parent < 0 && m_firstRoot < 0) {
            m_firstRoot = id;
            m_primaryDirLength = length(ray.dir);
        }
        return id;
    }

    void hit(int rayId, const Hit& h, const SurfaceHit& sh) override {
        if (rayId != m_firstRoot) return;
        hasHit = true;
        distance = h.t * m_primaryDirLength;
        normal = sh.n;
        triangle = h.prim;
        instance = h.instance;
        m_material = sh.material;
        const Material& m = *sh.material;
        if (!m.lighting) {
            m_albedo = sh.color;
        } else {
            // The side and colour-material rules of Tracer::shadeLocal.
            bool back = m.twoSided && !sh.frontFace;
            m_albedo = applyColorMode(back ? m.back : m.front, m.colorMode, sh.color).diffuse;
        }
        albedo = m_albedo.xyz();
    }

    void light(int, const LightTerm&) override {}

    void local(int rayId, const LocalTerms& t) override {
        if (!t.textured) return;
        if (mip < 0.f) mip = t.lod;
        // Materials with texture units (texture -1) keep the untextured albedo.
        if (rayId == m_firstRoot && m_material->texture >= 0) {
            BaseFormat base = m_scene->textures[size_t(m_material->texture)].baseFormat;
            albedo = applyTexEnv(m_material->texEnv, base, m_albedo, t.texel, m_material->texEnvColor).xyz();
        }
    }

    void endRay(int, Vec3) override {}

    int deepest = 0;
    bool hasHit = false;
    float distance = 0, mip = -1.f;
    Vec3 normal, albedo;
    uint32_t triangle = 0;
    uint32_t instance = ~0u;

private:
    const RenderScene* m_scene;
    std::vector<int> m_generation;  // per ray id
    int m_firstRoot = -1;           // the primary ray of the pixel's first sample
    float m_primaryDirLength = 1.f;
    const Material* m_material = nullptr;
    Vec4 m_albedo;
};

}  // namespace

bool computeAovs(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings, ThreadPool& pool,
                 AovBuffers& out, const RenderControl& control) {
    const int w = settings.width, h = settings.height;
    const size_t n = size_t(w) * size_t(h);
    out = AovBuffers();
    out.width = w;
    out.height = h;
    out.depthLimit = settings.depth;
    out.depth.assign(n, std::numeric_limits<float>::infinity());
    out.normal.assign(n, Vec3(0.f));
    out.albedo.assign(n, Vec3(0.f));
    out.objectId.assign(n, -1);
    out.rays.assign(n, 0);
    out.recursion.assign(n, 0);
    out.mip.assign(n, -1.f);
    out.timeNs.assign(n, 0.f);
    std::unordered_map<std::string, uint32_t> seen;
    for (const DrawableRecord& d : scene.drawables) {
        const std::string path = d.pathString();
        out.objectColors.push_back(objectIdColor(path, seen[path]++));
    }

    Tracer tracer(scene, accel, settings);
    std::vector<TileRect> tiles = centreFirstTiles(w, h, settings.tileSize);
    struct alignas(64) Worker {
        AovRecorder rec;
        RayCounts counts;
    };
    std::vector<Worker> workers(size_t(pool.size()));
    for (Worker& wk : workers) wk.rec = AovRecorder(&scene);
    std::atomic<bool> stopped{false};
    pool.parallelFor(tiles.size(), [&](size_t i, int worker) {
        if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
            stopped = true;
            return;
        }
        Worker& wk = workers[size_t(worker)];
        const TileRect& t = tiles[i];
        for (int y = t.y0; y < t.y1; ++y)
            for (int x = t.x0; x < t.x1; ++x) {
                wk.rec.reset();
                RayCounts c;
                const auto t0 = std::chrono::steady_clock::now();
                tracer.tracePixel(x, y, c, &wk.rec);
                const auto t1 = std::chrono::steady_clock::now();
                wk.counts += c;
                const size_t k = out.index(x, y);
                out.rays[k] = uint32_t(c.total());
                out.recursion[k] = wk.rec.deepest;
                out.mip[k] = wk.rec.mip;
                out.timeNs[k] = float(std::chrono::duration<double, std::nano>(t1 - t0).count());
                if (wk.rec.hasHit) {
                    out.depth[k] = wk.rec.distance;
                    out.normal[k] = wk.rec.normal;
                    out.albedo[k] = wk.rec.albedo;
                    out.objectId[k] = int32_t(hitDrawable(scene, wk.rec.triangle, wk.rec.instance));
                }
            }
        if (control.onTile) control.onTile(t, worker);
    });
    for (const Worker& wk : workers) out.counts += wk.counts;
    return !stopped;
}

namespace {

Vec3 lerp(Vec3 a, Vec3 b, float t) {
    return a + (b - a) * t;
}

/// Piecewise-linear ramp through `stops` evenly spaced over [0, 1].
Vec3 ramp(const Vec3* stops, int count, float v) {
    if (!(v > 0.f)) return stops[0];
    if (v >= 1.f) return stops[count - 1];
    float f = v * float(count - 1);
    int i = std::min(int(f), count - 2);
    return lerp(stops[i], stops[i + 1], f - float(i));
}

}  // namespace

Vec3 heatColor(float v) {
    static const Vec3 stops[] = {
        {0, 0, 0}, {0.1f, 0.05f, 0.55f}, {0.75f, 0.15f, 0.55f}, {1, 0.55f, 0.1f}, {1, 1, 0.75f}};
    return ramp(stops, 5, v);
}

Vec3 mipColor(float lod) {
    static const Vec3 stops[] = {{0, 0, 1},    {0, 1, 1}, {0, 1, 0}, {1, 1, 0},
                                 {1, 0.5f, 0}, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}};
    return ramp(stops, 8, lod / 7.f);
}

Vec3 objectIdColor(const std::string& pathString, uint32_t ordinal) {
    // FNV-1a, not std::hash: the colour must not change between builds.
    uint64_t hsh = 1469598103934665603ull;
    auto mix = [&](unsigned char c) {
        hsh ^= c;
        hsh *= 1099511628211ull;
    };
    for (char c : pathString) mix(static_cast<unsigned char>(c));
    for (int i = 0; i < 4; ++i) mix(static_cast<unsigned char>(ordinal >> (8 * i)));
    // Final avalanche so paths differing in the last character spread out.
    hsh ^= hsh >> 33;
    hsh *= 0xff51afd7ed558ccdull;
    hsh ^= hsh >> 33;
    auto channel = [&](int shift) { return 0.25f + 0.75f * float((hsh >> shift) & 0xffff) / 65535.f; };
    return {channel(0), channel(16), channel(32)};
}

Image aovImage(const AovBuffers& b, AovKind kind, AovEncoding enc) {
    Image img(b.width, b.height);
    const bool data = enc == AovEncoding::Data;
    const size_t n = img.pixels.size();
    switch (kind) {
        case AovKind::Depth: {
            float lo = std::numeric_limits<float>::infinity(), hi = 0.f;
            for (float d : b.depth)
                if (std::isfinite(d)) {
                    lo = std::min(lo, d);
                    hi = std::max(hi, d);
                }
            for (size_t i = 0; i < n; ++i) {
                float d = b.depth[i];
                if (data)
                    img.pixels[i] = Vec3(d);
                else if (!std::isfinite(d))
                    img.pixels[i] = Vec3(0.f);
                else
                    img.pixels[i] = Vec3(hi > lo ? 1.f - 0.9f * (d - lo) / (hi - lo) : 1.f);
            }
            break;
        }
        case AovKind::Normal:
            for (size_t i = 0; i < n; ++i) {
                Vec3 v = b.normal[i];
                bool miss = b.objectId[i] < 0;
                img.pixels[i] = data || miss ? v : v * 0.5f + Vec3(0.5f);
            }
            break;
        case AovKind::Albedo:
            for (size_t i = 0; i < n; ++i) img.pixels[i] = data ? b.albedo[i] : clamp01(b.albedo[i]);
            break;
        case AovKind::ObjectId:
            for (size_t i = 0; i < n; ++i) {
                int32_t id = b.objectId[i];
                if (data)
                    img.pixels[i] = Vec3(float(id + 1));
                else
                    img.pixels[i] = id < 0 ? Vec3(0.f) : b.objectColors[size_t(id)];
            }
            break;
        case AovKind::Rays: {
            uint32_t most = 1;
            for (uint32_t r : b.rays) most = std::max(most, r);
            for (size_t i = 0; i < n; ++i)
                img.pixels[i] = data ? Vec3(float(b.rays[i])) : heatColor(float(b.rays[i]) / float(most));
            break;
        }
        case AovKind::Time: {
            float most = 0.f;
            for (float t : b.timeNs) most = std::max(most, t);
            for (size_t i = 0; i < n; ++i)
                img.pixels[i] = data ? Vec3(b.timeNs[i]) : heatColor(most > 0.f ? b.timeNs[i] / most : 0.f);
            break;
        }
        case AovKind::Recursion:
            for (size_t i = 0; i < n; ++i) {
                float k = float(b.recursion[i]);
                img.pixels[i] = Vec3(data ? k : (b.depthLimit > 0 ? k / float(b.depthLimit) : 0.f));
            }
            break;
        case AovKind::Mip:
            for (size_t i = 0; i < n; ++i) {
                float lod = b.mip[i];
                img.pixels[i] = data ? Vec3(lod) : (lod < 0.f ? Vec3(0.f) : mipColor(lod));
            }
            break;
    }
    return img;
}

}  // namespace specula
