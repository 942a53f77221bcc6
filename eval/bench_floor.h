#pragma once
/// `specula bench --floor`: the cost no shading code can beat. The frame's own
/// primary and shadow rays are cast through the same accelerator with nothing
/// else: no shading, no textures, no counters, no recursion. The primary rays are
/// regenerated exactly as Tracer::traceSpan makes them (the same packets of 8,
/// handed to Accelerator::intersectPacket as the tracer does); the shadow rays are
/// recorded once from a real render of the frame (an Accelerator that records every
/// occluded() call and occludedPacket() packet and forwards it), tile by tile. The
/// measured loop then casts, per tile in the renderer's centre-first order on the
/// same thread pool, the tile's primary packets and then its shadow rays, each
/// one alone or in its packet as the tracer handed it over. Beside it, the same cast
/// plus the frame's secondary rays (every intersect() of the recording render:
/// reflection, refraction, behind blended surfaces, shadow walks through glass or
/// blended surfaces; cast through intersect() with no hit filter) measures every ray the tracer casts, bare: what a
/// tracer whose shading took no time would cost. It lives in eval/ because it needs nothing of the engine but its
/// public interfaces (docs/performance.md).
#include <cstdint>
#include <vector>

#include "core/render/renderer.h"

namespace specula {

struct FloorRays {
    std::vector<TileRect> tiles;           // centre-first, as renderImage takes them
    std::vector<std::vector<Ray>> shadow;  // per tile: the shadow rays its pixels cast, in order
    /// Per tile, how those rays reached the accelerator, in order: 0 one ray
    /// (occluded), else a packet (occludedPacket) whose active lanes are the
    /// mask's bits, taking that many rays of `shadow`.
    std::vector<std::vector<uint8_t>> shadowGroups;
    /// Per tile: the rays its pixels cast through intersect() or intersectFiltered(), in order.
    std::vector<std::vector<Ray>> secondary;
    uint64_t secondaryCount = 0;
    RayCounts counts;  // primary and shadow rays the floor casts
    RayCounts tracer;  // what the recording render counted (all kinds)
};

/// Renders the frame once on this thread with a recording accelerator and
/// returns its shadow rays per tile. With `--shadow-through-glass tinted` the
/// tracer walks shadow rays with intersect() (recorded as nothing here): the
/// floor then has no shadow rays through glass.
FloorRays collectFloorRays(const PreparedScene& ps, const RenderSettings& s);

/// One measured cast of the frame's rays on `pool`: the floor's, and with
/// `withSecondary` each tile's secondary rays after its shadow rays. Returns wall
/// seconds; `cpuSeconds` gets the process CPU seconds of the loop.
double castFloorRays(const PreparedScene& ps, const RenderSettings& s, const FloorRays& rays, ThreadPool& pool,
                     double& cpuSeconds, bool withSecondary = false);

}  // namespace specula
