#pragma once
/// Adaptive antialiasing (`--aa adaptive`, docs/rendering-model.md, "Adaptive
/// antialiasing"): POV-Ray's method 2 on a lattice. The samples sit on the
/// corners of a lattice of 2^D steps per pixel (D = RenderSettings::aaDepth);
/// lattice point (X, Y) is image point (X / 2^D, Y / 2^D). A square is the mean
/// of its four corners unless they differ by more than aaThreshold (max channel
/// of the colours clamped to [0, 1]) or in the object first hit, or the
/// threshold is 0: then it is the mean of its four half-size squares, down to
/// level D. Every sample is a pure function of its lattice coordinates, so a
/// corner two tiles share has the same value in both, and the image is the
/// same for any thread count and tiling.
#include <cstddef>
#include <cstdint>

#include "core/render/tracer.h"

namespace specula {

/// The primary ray through lattice point (X, Y) of a lattice with `steps`
/// (2^aaDepth) steps per pixel.
Ray latticeRay(const Tracer& tracer, int X, int Y, int steps);

/// Pixels x0..x1-1 of rows y0..y1-1 into `out` (row y at out + (y - y0) *
/// stride; stride 0 means x1 - x0), the corners shared inside the block traced
/// once. counts.primary gains one per corner traced (corners on the block's
/// border are traced again by the neighbouring block).
void adaptiveSpan(const Tracer& tracer, int x0, int x1, int y0, int y1, Vec3* out, size_t stride, RayCounts& counts);

/// Pixel (x, y) alone: adaptiveSpan's value. With a recorder, each corner the
/// pixel uses is re-traced as a primary ray whose weight is its share of the
/// pixel (the weights sum to 1); `counts` then covers that pass.
Vec3 adaptivePixel(const Tracer& tracer, int x, int y, RayCounts& counts, TraceRecorder* rec);

}  // namespace specula
