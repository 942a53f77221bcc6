// Google Benchmark microbenchmarks of the hot paths: primary and
// shadow ray casting per accelerator, one local shading call, one texture
// lookup per mip mode, and one whole frame on one thread. All on the default
// scene, scenes/mirror-lights.osgt, with the rays of a 510x302 render (the
// thesis's resolution).
//
//   build/specula_microbench                       everything
//   build/specula_microbench --benchmark_filter=Primary
//
// items_per_second is rays (or calls) per second on one thread. `none` is
// slow (tens of microseconds a ray): Google Benchmark runs it for fewer
// iterations, not for less time.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include "core/render/renderer.h"
#include "core/render/texture_sampling.h"
#include "core/scene/loader.h"
#include "eval/perceptual.h"

using namespace specula;

namespace {

/// The scene, its accelerators and the rays, made once for all benchmarks.
struct World {
    RenderSettings settings;
    PreparedScene ps;  // built with Embree
    std::map<AccelKind, std::unique_ptr<Accelerator>> osgAccels;
    std::unique_ptr<Tracer> tracer;
    std::vector<Ray> primary;
    std::vector<Ray> shadow;
    std::vector<SurfaceHit> hits;          // primary hits, for shading
    std::vector<float> coneWidths;         // the ray cone's width at each hit
    std::vector<SurfaceHit> texturedHits;  // primary hits on textured triangles
    std::vector<float> texturedCones;

    World() {
        settings.width = 510;
        settings.height = 302;
        settings.depth = 2;
        settings.accel = AccelKind::Embree;
        ps = prepareSceneFile(std::string(SPECULA_SOURCE_DIR) + "/scenes/mirror-lights.osgt", settings);
        tracer = std::make_unique<Tracer>(ps.scene, *ps.accel, settings);
        const float spread = tracer->camera().pixelSpread();
        for (int y = 0; y < settings.height; ++y)
            for (int x = 0; x < settings.width; ++x) {
                Ray r = tracer->primaryRay(x, y);
                primary.push_back(r);
                Hit h;
                if (!ps.accel->intersect(r, h)) continue;
                SurfaceHit sh = tracer->surfaceHit(r, h);
                hits.push_back(sh);
                coneWidths.push_back(spread * h.t);
                if (sh.material->texture >= 0) {
                    texturedHits.push_back(sh);
                    texturedCones.push_back(spread * h.t);
                }
                // The shadow rays the tracer would cast from this hit.
                for (const Light& l : ps.scene.lights) {
                    if (!(sh.material->lightMask & (1u << l.lightNum))) continue;
                    Vec3 toLight = l.directional ? l.direction : normalize(l.position - sh.point.p);
                    if (dot(sh.n, toLight) <= 0.f) continue;
                    Ray s;
                    s.origin = offsetRayOrigin(sh.point, sh.ng, toLight);
                    if (l.directional) {
                        s.dir = toLight;
                    } else {
                        s.dir = l.position - s.origin;
                        s.tfar = 1.f - 1e-5f;
                    }
                    shadow.push_back(s);
                }
            }
    }

    const Accelerator& accel(AccelKind k) {
        if (k == AccelKind::Embree) return *ps.accel;
        auto& a = osgAccels[k];
        if (!a) a = createAccelerator(k, ps.scene, ps.graph.get());
        return *a;
    }
};

World& world() {
    static World w;
    return w;
}

void primaryRays(benchmark::State& state, AccelKind kind) {
    World& w = world();
    const Accelerator& accel = w.accel(kind);
    size_t i = 0, hits = 0;
    for (auto _ : state) {
        Hit h;
        hits += accel.intersect(w.primary[i], h);
        benchmark::DoNotOptimize(h);
        if (++i == w.primary.size()) i = 0;
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["hit_fraction"] = state.iterations() ? double(hits) / double(state.iterations()) : 0.0;
}

/// The renderer's form: primary rays of 8 neighbouring pixels of a row in
/// one Accelerator::intersectPacket call (Embree: rtcIntersect8). Items are
/// rays, so the rate compares with primaryRays directly.
void primaryPackets(benchmark::State& state, AccelKind kind) {
    World& w = world();
    const Accelerator& accel = w.accel(kind);
    constexpr int P = Accelerator::kPacket;
    const size_t rows = size_t(w.settings.height), cols = size_t(w.settings.width) / P * P;
    size_t y = 0, x = 0, hits = 0;
    Hit h[P];
    bool found[P];
    for (auto _ : state) {
        accel.intersectPacket(&w.primary[y * size_t(w.settings.width) + x], h, found, P);
        for (bool f : found) hits += f;
        benchmark::DoNotOptimize(h);
        if ((x += P) == cols) x = 0, y = (y + 1) % rows;
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * P);
    state.counters["hit_fraction"] = state.iterations() ? double(hits) / double(state.iterations() * P) : 0.0;
}

void shadowRays(benchmark::State& state, AccelKind kind) {
    World& w = world();
    const Accelerator& accel = w.accel(kind);
    size_t i = 0, blocked = 0;
    for (auto _ : state) {
        bool b = accel.occluded(w.shadow[i]);
        benchmark::DoNotOptimize(b);
        blocked += b;
        if (++i == w.shadow.size()) i = 0;
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["blocked_fraction"] = state.iterations() ? double(blocked) / double(state.iterations()) : 0.0;
}

/// One GL 2.1 lighting evaluation with its shadow rays (Embree) and texture lookup.
void shadeLocal(benchmark::State& state) {
    World& w = world();
    RayCounts counts;
    size_t i = 0;
    for (auto _ : state) {
        const SurfaceHit& sh = w.hits[i];
        Vec3 dir = normalize(sh.point.p - w.tracer->camera().eye());
        Vec3 c = w.tracer->shadeLocal(sh, dir, w.coneWidths[i], counts);
        benchmark::DoNotOptimize(c);
        if (++i == w.hits.size()) i = 0;
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
}

/// A whole 510x302 frame on one thread, row by row as the renderer's tiles
/// trace it (Tracer::traceSpan): what the pieces above add up to, with the
/// loop around them. Items are pixels.
void renderFrame(benchmark::State& state) {
    World& w = world();
    const int width = w.settings.width, height = w.settings.height;
    std::vector<Vec3> row(static_cast<size_t>(width));
    RayCounts counts;
    for (auto _ : state) {
        for (int y = 0; y < height; ++y) w.tracer->traceSpan(0, width, y, row.data(), counts);
        benchmark::DoNotOptimize(row.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * width * height);
    state.counters["rays_per_frame"] = state.iterations() ? double(counts.total()) / double(state.iterations()) : 0.0;
}

void textureLookup(benchmark::State& state, MipMode mode) {
    World& w = world();
    if (w.texturedHits.empty()) {
        state.SkipWithError("the scene has no textured hits");
        return;
    }
    size_t i = 0;
    for (auto _ : state) {
        const SurfaceHit& sh = w.texturedHits[i];
        Vec3 dir = normalize(sh.point.p - w.tracer->camera().eye());
        Vec4 texel = sampleTexture(w.ps.scene, sh, w.texturedCones[i], dir, mode);
        benchmark::DoNotOptimize(texel);
        if (++i == w.texturedHits.size()) i = 0;
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
}

BENCHMARK_CAPTURE(primaryRays, embree, AccelKind::Embree);
BENCHMARK_CAPTURE(primaryRays, kdtree, AccelKind::KdTree);
BENCHMARK_CAPTURE(primaryRays, none, AccelKind::None);
BENCHMARK_CAPTURE(primaryPackets, embree, AccelKind::Embree);
BENCHMARK_CAPTURE(primaryPackets, kdtree, AccelKind::KdTree);
BENCHMARK_CAPTURE(shadowRays, embree, AccelKind::Embree);
BENCHMARK_CAPTURE(shadowRays, kdtree, AccelKind::KdTree);
BENCHMARK_CAPTURE(shadowRays, none, AccelKind::None);
BENCHMARK(shadeLocal);
BENCHMARK(renderFrame)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(textureLookup, off, MipMode::Off);
BENCHMARK_CAPTURE(textureLookup, nearest, MipMode::Nearest);
BENCHMARK_CAPTURE(textureLookup, trilinear, MipMode::Trilinear);
BENCHMARK_CAPTURE(textureLookup, aniso, MipMode::Aniso);

/// SSIM and FLIP of a 510x302 image pair (the sweep's comparison of one row).
void perceptualMetric(benchmark::State& state, bool flip) {
    Image a(510, 302), b(510, 302);
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        float v = float((i * 2654435761u) % 1000) / 1000.f;  // a fixed pseudo-random pattern
        a.pixels[i] = Vec3(v, 1 - v, 0.5f * v);
        b.pixels[i] = Vec3(0.9f * v, 1 - v, 0.5f);
    }
    for (auto _ : state) benchmark::DoNotOptimize(flip ? flipMap(a, b).mean() : ssimMap(a, b).mean());
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(a.pixels.size()));
}
BENCHMARK_CAPTURE(perceptualMetric, ssim, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(perceptualMetric, flip, true)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
