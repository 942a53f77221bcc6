#pragma once
/// How far an imposed mip mode (`--mip off|nearest|trilinear|aniso`, one
/// filter for every texture) lands from the GL view, which minifies each
/// texture with its own min filter (`--mip gl`), so the tracer can say so
/// (docs/rendering-model.md, section 6, "Mip modes").
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// A drawable's expected difference under `mode`: over its triangles (at most
/// 1024, evenly spaced, or four times the scene's stride, sceneSampleStride),
/// at the centroids of each triangle's 16 sub-triangles (a 4 x 4 split) that
/// lie in the view of the scene's camera (`width` x `height` pixels), each
/// weighted by the solid angle it covers (area x |cos| / distance squared, no
/// occlusion), the mean of the largest channel of |texel under mode - texel
/// under gl|, each looked up as a primary ray would (its cone from the
/// camera). The texel before the texture environment: a modulated texture's
/// difference shrinks with its lighting. On the multi-unit path each unit's
/// texel at its own coordinates (texgen, TexMat, cube maps), the largest of
/// the units; an instanced drawable over its prototype placed by its instance.
/// 0 for untextured drawables and textures whose own min filter is the mode's.
double mipFilterDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                           uint32_t minStep = 1);

/// A difference above which the mip-filter warning is given (10/255).
constexpr double kMipFilterWarnAbove = 0.04;

/// Under any mode but gl, one line naming the drawables whose figure exceeds
/// kMipFilterWarnAbove ("differs from GL (mip-filter)"): how many, the largest
/// with its path and its texture's own min filter, and `--mip gl`.
std::vector<std::string> mipFilterWarnings(const RenderScene& scene, MipMode mode, int width, int height);

}  // namespace specula
