#pragma once
/// How far the tracer's per-pixel lighting (`--lighting pixel`, the default)
/// lands from the GL view's per-vertex lighting on a scene's own triangles:
/// where the lighting varies inside a triangle (coarse geometry, a light close
/// to a large face, a highlight between vertices), GL draws the vertices'
/// colours blended and the tracer the equation itself, and the tracer says so
/// (docs/rendering-model.md, "Per-vertex lighting").
#include <string>
#include <vector>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// A drawable's expected difference: over its triangles (at most 4096 of
/// them, evenly spaced), weighted by area, the largest channel of
/// |lit(centroid) - mean of lit(vertex)|, where lit is GL's lighting equation
/// unshadowed (front side, ColorMaterial, Blinn, GL's viewer from the scene's
/// camera) clamped to [0, 1]. 0 for unlit or instanced drawables.
double perVertexLightingDifference(const RenderScene& scene, const DrawableRecord& d);

/// A difference above which the warning below is given: 0.04, 10 of 255
/// steps on average over the drawable (the bundled scenes' drawables measure
/// up to 7/255, OSG's fountain 8/255, a coarse OBJ cube 28/255).
constexpr double kPerVertexWarnAbove = 0.04;

/// Under `--lighting pixel`, one line naming the drawables whose difference
/// exceeds kPerVertexWarnAbove (how many, the largest with its path) and the
/// flag that draws them as the GL view does; empty otherwise.
std::vector<std::string> lightingAtWarnings(const RenderScene& scene, LightingAt at);

}  // namespace specula
