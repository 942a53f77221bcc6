#pragma once
/// The surface interaction: what shading knows about one hit (SurfaceHit)
/// and the one way every secondary ray leaves it (spawnRay). Mirror,
/// refraction and the dielectric's reflection all start here, so the origin
/// offset that keeps a ray off the surface it leaves (core/base/ray_offset.h)
/// is applied in exactly one place.
#include <cmath>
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
    Vec3 ng;  // unit geometric normal, (v1-v0)x(v2-v0) orientation
    Vec3 n;   // unit shading normal (interpolated; Ng where that is degenerate)
    /// The length GL lights with: 1, or where SceneFeatures::scaledNormals the
    /// vertices' normal lengths interpolated (0 for zero normals: no diffuse or specular term).
    float normalScale = 1;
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

/// The parts of a triangle hit both hit paths compute (flat triangles and
/// instances, core/render/tracer.cpp and instance_hit.cpp), one formula
/// term for term, so an instance and its flattened copy give the same bits.
/// The surface point of the scene-frame vertices at (u, v), the unit
/// geometric normal, and the face the ray meets.
inline void setHitGeometry(SurfaceHit& sh, Vec3 dir, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    sh.point = surfacePoint(p0, p1, p2, sh.u, sh.v);
    sh.ng = normalizeByReciprocal(cross(p1 - p0, p2 - p0));
    sh.frontFace = dot(sh.ng, dir) < 0.f;
}
/// a w + b u + c v, the hit's barycentric mix (w = 1 - u - v).
template <class T>
inline T barycentric(const T& a, const T& b, const T& c, float w, float u, float v) {
    return a * w + b * u + c * v;
}
inline Vec2 barycentric(const Vec2& a, const Vec2& b, const Vec2& c, float w, float u, float v) {
    return {a.x * w + b.x * u + c.x * v, a.y * w + b.y * u + c.y * v};
}
/// The unit shading normal of the interpolated `n`, Ng where n is
/// degenerate; returns n's length.
inline float setShadingNormal(SurfaceHit& sh, Vec3 n) {
    const float len = length(n);
    sh.n = (len > 1e-20f && std::isfinite(len)) ? n * (1.f / len) : sh.ng;
    return len;
}

/// SurfaceHit::normalScale of a hit whose vertex normals (at GL's lengths,
/// RenderScene::normals) are n0..n2: their lengths interpolated, 1 where that
/// is 1 within 1e-4 (instancing.h's unitLength) or not finite.
inline float glNormalScale(Vec3 n0, Vec3 n1, Vec3 n2, float w, float u, float v) {
    const float s = barycentric(length(n0), length(n1), length(n2), w, u, v);
    return std::isfinite(s) && std::fabs(s - 1.f) > 1e-4f ? s : 1.f;
}

/// A ray leaving the hit in direction `dir` (any length: t is in units of
/// |dir|), its origin pushed off the surface to the side `dir` points to.
inline Ray spawnRay(const SurfaceHit& sh, Vec3 dir) {
    Ray r;
    r.origin = offsetRayOrigin(sh.point, sh.ng, dir);
    r.dir = dir;
    return r;
}

}  // namespace specula
