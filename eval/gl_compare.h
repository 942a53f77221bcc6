#pragma once
/// The GL comparison's figures (`specula compare-gl`, the workbench's heat
/// map; docs/testing.md, "The GL comparison"). Both images are compared in
/// display space: 8-bit RGB as the GL framebuffer stores it, the traced
/// image as an 8-bit file stores it (toByte).
///
/// A pixel is *direct* when both show geometry there and the tracer's
/// shading of it used no secondary effect: no surface the camera sees there,
/// first or through blended layers, is a mirror or a dielectric, and no
/// light's shadow ray at one of them was blocked or passed through glass
/// (shadow rays the culling rules skip count as unshadowed: they could not
/// change the pixel). There the two renderers
/// should agree up to per-vertex (GL) against per-pixel (tracer) lighting.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula {

/// What the tracer knows of each pixel for the comparison, row 0 at the top.
struct TracedPixelClasses {
    int width = 0, height = 0;
    std::vector<uint8_t> coverage;  // 1: the camera ray through the pixel centre hits a surface GL writes depth for
                                    // (the tracer's filtered camera query: alpha test, face culling)
    std::vector<uint8_t> direct;    // 1: covered, and no shadow, mirror or glass effect (above)
};

/// Re-traces every pixel of a settings.width x settings.height image through
/// Tracer::tracePixel (the render's code) on `pool`, recording its effects.
TracedPixelClasses classifyTracedPixels(const RenderScene& scene, const Accelerator& accel,
                                        const RenderSettings& settings, ThreadPool& pool);

/// A pixel differs strongly when a channel is off by more than this many 8-bit steps.
constexpr int kGlStrongDifference = 48;

struct GlComparison {
    int width = 0, height = 0;
    double coverageMismatch = 0;  // share of all pixels where exactly one of the two shows geometry
    size_t bothCovered = 0;       // pixels where both do
    double meanAbsDiff = 0;       // over bothCovered: mean |GL - traced| per channel, in 8-bit steps (0-255)
    double shareStrong = 0;       // share of bothCovered with a channel off by > kGlStrongDifference
    size_t direct = 0;            // bothCovered pixels that are direct (see above)
    double directMeanAbsDiff = 0, directShareStrong = 0;  // the same two over the direct pixels
    /// The difference heat map: grey where neither shows geometry, cyan where
    /// exactly one does, else heatColor(largest channel difference / 96)
    /// (black: equal, the middle of the ramp: 48 steps, white: 96 or more).
    Image heatMap;
};

/// Compares the GL image `glRgb` (8-bit RGB) and its coverage with the traced
/// float image (clamped and rounded as an 8-bit file stores it) and its pixel
/// classes. Throws specula::Error when the sizes differ.
GlComparison compareWithGl(const std::vector<uint8_t>& glRgb, const std::vector<uint8_t>& glCoverage,
                           const Image& traced, const TracedPixelClasses& classes);

/// The figures as JSON (the fields `specula compare-gl --json` prints).
nlohmann::json glComparisonJson(const GlComparison& c);

}  // namespace specula
