#pragma once
/// The surface interaction: what shading knows about one hit (SurfaceHit)
/// and the one way every secondary ray leaves it (spawnRay). Mirror,
/// refraction and the dielectric's reflection all start here, so the origin
/// offset that keeps a ray off the surface it leaves (core/base/ray_offset.h)
/// is applied in exactly one place.
#include <cstdint>

#include "core/accel/accelerator.h"
#include "core/base/ray_offset.h"
#include "core/scene/scene.h"

namespace specula {

struct EyeFrame;

/// Everything shading needs to know about one hit.
struct SurfaceHit {
    uint32_t prim = 0;
    const Material* material = nullptr;
    SurfacePoint point;
    Vec3 ng;                // unit geometric normal, (v1-v0)x(v2-v0) orientation
    Vec3 n;                 // unit shading normal (interpolated; Ng where that is degenerate)
    bool frontFace = true;  // the ray arrived on the side Ng points to (GL's CCW front)
    Vec2 uv;
    Vec4 color;  // interpolated geometry colour
    float u = 0, v = 0, t = 0;
    float coneSpread = 0;  // the spread angle of the ray cone that hit (texture units' directional lookups)
    /// A point or line segment (RenderScene::widePrims): lit with GL's
    /// equation but no shadow rays, and no bounces.
    bool wide = false;
    uint32_t instance = ~0u;        // as Hit::instance
    const EyeFrame* eye = nullptr;  // as RayCone::eye of the ray that hit
};

/// A ray leaving the hit in direction `dir` (any length: t is in units of
/// |dir|), its origin pushed off the surface to the side `dir` points to.
inline Ray spawnRay(const SurfaceHit& sh, Vec3 dir) {
    Ray r;
    r.origin = offsetRayOrigin(sh.point, sh.ng, dir);
    r.dir = dir;
    return r;
}

}  // namespace specula
