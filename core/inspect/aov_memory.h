#pragma once
/// The bytes of a frame's AOV buffers, for the timings' `memory.framebuffer_bytes`.
#include <cstdint>

#include "core/inspect/aov.h"

namespace specula {

/// Every per-pixel buffer of `b` (depth 4, normal 12, albedo 12, object id 4,
/// rays 4, recursion 4, mip 4, time 4 bytes per pixel where filled) and the
/// per-drawable colour table.
uint64_t aovBufferBytes(const AovBuffers& b);

}  // namespace specula
