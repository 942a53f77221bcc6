#pragma once
/// How far the tracer's Phong specular term (`--specular phong`, the
/// default) lands from the half-vector form GL's fixed-function lighting
/// uses, per material: the GL view draws Blinn, so a scene whose materials
/// have broad, strong highlights looks different in the two views under
/// Phong, and the tracer says so (docs/rendering-model.md, "Phong against
/// GL's Blinn").
#include <string>
#include <vector>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// The mean over light and view directions (each uniform over the
/// hemisphere about the normal) of |f_phong - f_blinn| for shininess n, with
/// the tracer's power rule (x^0 = 1, a negative base gives 0): 0 at n = 0,
/// about 0.34 at n = 0.34, 0.13 at 8, 0.011 at 128. A fixed quadrature
/// (32 light elevations by 32 x 64 view directions, the azimuth of L taken
/// as 0 by symmetry): deterministic, about a millisecond the first time a
/// shininess is asked for, then kept for the process.
double phongBlinnMeanDifference(float shininess);

/// A difference above which the warning below is given: 0.05, about 13 of
/// 255 steps over the average direction (the bundled scenes stay below it).
constexpr double kPhongBlinnWarnAbove = 0.05;

/// Under `model` Phong, one line naming the drawables whose material's
/// expected specular difference between the two forms exceeds
/// kPhongBlinnWarnAbove (how many, the largest with its shininess, specular
/// and path) and the flag that draws them as the GL view does; empty
/// otherwise and under Blinn. A lit side's expected difference: its specular
/// colour (1 where the colour material tracks specular) times the strongest
/// specular of the lights enabled for it, times phongBlinnMeanDifference.
std::vector<std::string> specularModelWarnings(const RenderScene& scene, SpecularModel model);

}  // namespace specula
