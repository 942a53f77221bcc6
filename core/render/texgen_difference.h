#pragma once
/// How far the tracer's per-hit view-dependent texgen (`--texgen hit`) lands
/// from the GL view, which evaluates SPHERE_MAP, REFLECTION_MAP and
/// NORMAL_MAP at the vertices and interpolates the coordinates, so the tracer
/// can say so (docs/rendering-model.md, "Per hit, not per vertex"). On fine
/// meshes the two agree; on coarse ones GL's map is smoother across a
/// triangle than the true reflection.
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// A drawable's expected difference: over the points the camera sees of it
/// (view_points.h; at most 1024 triangles, or four times the scene's
/// stride), the mean of the largest channel of |texel per hit - texel per
/// vertex| of each view-dependent unit under `mode`, the largest of the
/// units, before the texture environment. 0 for drawables without
/// view-dependent texgen.
double texgenDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                        uint32_t minStep = 1);

/// A difference above which the texgen warning is given (10/255).
constexpr double kTexgenWarnAbove = 0.04;

/// Under `--texgen hit`, one line naming the drawables whose figure exceeds
/// kTexgenWarnAbove ("differs from GL (texgen-per-hit)"): how many, the
/// largest with its path, and `--texgen vertex`.
std::vector<std::string> texgenWarnings(const RenderScene& scene, TexgenAt at, MipMode mode, int width, int height);

}  // namespace specula
