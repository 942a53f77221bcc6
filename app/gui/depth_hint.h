#pragma once
/// The result view's "raise the depth" hint: glass that the depth limit
/// turns black. Found by tracing, not guessed: a grid of primary rays over
/// the image is re-traced with the inspector (the render's own code path)
/// at a probe depth of kProbeDepth, and for every ray whose first hit is a
/// dielectric the see-through path is followed (the refraction ray, or the
/// reflection where the glass reflects totally) until it leaves the glass
/// (hits an opaque surface or the background). The bounces that took are
/// the depth that pixel needs to show what lies behind the glass. The hint
/// suggests the depth that lets 90 % of the sampled glass pixels through
/// and is given only when that is above the depth rendered. Paths still in
/// the glass after kProbeDepth bounces (light trapped by total reflection)
/// are counted as unresolved and suggest nothing.
#include <optional>
#include <string>

#include "core/accel/accelerator.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula::gui {

struct DepthHint {
    int depth = 0;        // the depth rendered
    int suggested = 0;    // the depth that lets 90 % of the sampled glass pixels see through
    int sampled = 0;      // primary rays traced
    int glassPixels = 0;  // of those, first hitting a dielectric
    int cutPixels = 0;    // of those, needing more than `depth` bounces
    int unresolved = 0;   // of those, still inside glass after kProbeDepth bounces
    std::string glass;    // the dielectric most often cut (its node path)
    double seconds = 0;   // what tracing the grid took (on the UI thread)
    /// "Depth 2 stops the rays inside the glass (…prism…) at 7 of 96 sampled pixels: raise depth to 4 to see through
    /// it."
    std::string text() const;
};

constexpr int kProbeDepth = 16;
/// Sample grid: columns x rows of pixel centres.
constexpr int kHintColumns = 12, kHintRows = 8;

/// The hint for `settings` (its depth and size), or nothing when no sampled
/// glass pixel needs more depth than it has.
std::optional<DepthHint> computeDepthHint(const RenderScene& scene, const Accelerator& accel,
                                          const RenderSettings& settings);

}  // namespace specula::gui
