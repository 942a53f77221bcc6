#pragma once
/// Bytes per part of a prepared scene and its frame: the `memory` object of
/// the timings JSON and the Timings panel. What each part counts, and the
/// formulas the tests hold it to: docs/performance.md, "Memory".
#include <cstdint>

#include "core/accel/accelerator.h"
#include "core/base/image.h"
#include "core/scene/scene.h"

namespace specula {

struct MemoryUsage {
    /// The traced scene's per-vertex and per-triangle arrays (sceneGeometryBytes).
    uint64_t geometryBytes = 0;
    /// What the accelerator holds beyond the scene (Accelerator::memoryBytesBeside).
    uint64_t bvhBytes = 0;
    /// Texels of every mip level of every texture, a shared pyramid once (sceneTextureBytes).
    uint64_t textureBytes = 0;
    /// The frame's pixel buffers: the colour image, AOV buffers when computed.
    uint64_t framebufferBytes = 0;
    /// The process's peak resident set when measured (core/base/process_memory.h).
    uint64_t peakRssBytes = 0;
    /// The parts above added up (peak RSS aside).
    uint64_t accountedBytes() const { return geometryBytes + bvhBytes + textureBytes + framebufferBytes; }
};

/// 48 bytes per vertex (position 12, normal 12, uv 8, colour 16), 28 per
/// triangle (indices 12, material 4, source 12), 16 per vertex per entry of
/// texCoords, 12 + 16 + 1 per flat-shading entry (flatNormals, flatColors, flatCorners), the
/// prototype and instance arrays, and sceneDrawableBytes.
uint64_t sceneGeometryBytes(const RenderScene& scene);
/// The drawable records (sizeof(DrawableRecord) each: one per drawn
/// geometry, so one per instance) and the node path table they share
/// (NodePathTable::bytes).
uint64_t sceneDrawableBytes(const RenderScene& scene);
/// 16 bytes (four floats) per texel of every level; textures sharing a
/// pyramid count it once.
uint64_t sceneTextureBytes(const RenderScene& scene);
/// 12 bytes (three floats) per pixel.
uint64_t imageBytes(const Image& image);

/// Every part for `scene` traced by `accel`, with `framebufferBytes` as the
/// caller counts them, and the peak RSS now.
MemoryUsage measureMemory(const RenderScene& scene, const Accelerator& accel, uint64_t framebufferBytes);

}  // namespace specula
