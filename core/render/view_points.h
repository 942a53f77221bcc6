#pragma once
/// The points of a drawable the camera sees, for the "differs from GL"
/// figures that depend on how large a point looks (mip_difference.h,
/// texgen_difference.h): over its triangles (at most `atMost`, evenly
/// spaced, at least every minStep-th), the centroids of each triangle's 16
/// sub-triangles (a 4 x 4 split) inside the view of the scene's camera,
/// each weighted by the solid angle it covers (area x |cos| / distance
/// squared, no occlusion).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include "core/render/tex_units.h"
#include "core/scene/scene.h"

namespace specula {

struct HitTriangle;  // core/scene/instancing.h

/// One point, as a camera ray meets it.
struct ViewPoint {
    uint32_t prim = 0, instance = ~0u;  // as Hit::instance
    const HitTriangle* tri = nullptr;   // the triangle in the scene frame
    float bu = 0, bv = 0, bw = 0;       // its barycentrics (bw = 1 - bu - bv)
    Vec3 ng;                            // the triangle's unit geometric normal
    Vec3 dir;                           // unit direction from the eye
    float dist = 0;                     // distance from the eye
    float spread = 0;                   // the camera's pixel spread (cone width = spread * dist)
    const EyeFrame* frame = nullptr;    // the camera's eye space
    const Vec3* eye = nullptr;          // the camera's position
};

/// The weighted mean of `diff` over drawable `d`'s view points (`width` x
/// `height` pixels); a point whose diff is not finite is left out. 0 where
/// no point is in view.
double meanOverViewPoints(const RenderScene& scene, const DrawableRecord& d, int width, int height, uint32_t atMost,
                          uint32_t minStep, const std::function<float(const ViewPoint&)>& diff);

/// The largest channel of |a - b|: the figures' difference of two texels.
inline float largestChannel(Vec4 a, Vec4 b) {
    return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z), std::fabs(a.w - b.w)});
}

/// A SurfaceHit at `p` on material `m` (prim, barycentrics, geometric and
/// interpolated shading normal, the camera's cone spread and eye frame):
/// what the units' lookups read of a hit.
SurfaceHit viewPointHit(const ViewPoint& p, const Material& m);

}  // namespace specula
