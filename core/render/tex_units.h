#pragma once
/// GL 2.1's texture units beyond the one-unit path: per-hit texture
/// coordinates (texgen, TexMat), cube-map lookups, and the units' texture
/// environments (TexEnv and TexEnvCombine) applied in unit order
/// (docs/rendering-model.md, section 6). Only materials with
/// Material::unitCount > 0 come here.
#include "core/render/settings.h"
#include "core/render/texture_sampling.h"
#include "core/scene/scene.h"

namespace specula {

struct SurfaceHit;

/// The camera's eye space: world vector w in eye coordinates is
/// (w.right, w.up, w.back). GL's texgen modes that use the eye (SPHERE_MAP,
/// NORMAL_MAP, REFLECTION_MAP) work in this frame for every ray.
struct EyeFrame {
    Vec3 right{1, 0, 0}, up{0, 1, 0}, back{0, 0, 1};
    Vec3 toEye(Vec3 w) const { return {dot(w, right), dot(w, up), dot(w, back)}; }
};

/// The eye frame of a camera at the mirror image of the eye through a
/// mirror of unit normal `m`, looking along the reflected view with the
/// reflected up: back and up reflected, right their cross product again (so
/// minus the reflected right). The mirror shows that camera's image flipped
/// left to right (docs/rendering-model.md, "What eye means").
inline EyeFrame mirrorImageFrame(const EyeFrame& f, Vec3 m) {
    auto mirror = [&](Vec3 a) { return a - m * (2.f * dot(a, m)); };
    return {-mirror(f.right), mirror(f.up), mirror(f.back)};
}

/// What the units see of the ray that hit.
struct UnitRay {
    Vec3 dir;              // unit direction of the incoming ray (world)
    float coneWidth = 0;   // the ray cone's width at the hit
    float coneSpread = 0;  // and its spread angle
    /// Where set, the eye (world) the view-dependent modes are evaluated
    /// from at the triangle's vertices, the coordinates interpolated, as GL
    /// does (a camera ray under --texgen vertex); else they are evaluated at
    /// the hit with `dir`.
    const Vec3* vertexEye = nullptr;
};

/// GL 2.1 table 3.21: the face (0..5: +X -X +Y -Y +Z -Z) a direction
/// selects by its major axis and the face's (s, t) in [0, 1]. Ties go to X,
/// then Y (as Mesa's samplers do).
int cubeFace(Vec3 r, Vec2& st);

/// GL's SPHERE_MAP coordinates (s, t) for eye-space unit view vector `u`
/// (eye towards the point) and unit normal `n`: r = u - 2 n (n.u),
/// m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), (rx / m + 1/2, ry / m + 1/2).
Vec2 sphereMapCoords(Vec3 u, Vec3 n);

/// The TexEnvCombine function of GL 2.1 tables 3.24 and 3.25 (sources,
/// operands, RGB and alpha scales, the result clamped to [0, 1]).
/// `texels[n]` is unit n's texel for TEXTUREn sources (0 where unit n has none).
Vec4 applyCombine(const TexCombine& c, Vec4 primary, Vec4 previous, Vec4 texel, Vec4 constant, const Vec4* texels);

/// Unit `tu`'s texel at the hit, at its own coordinates and level of detail
/// under `mode` (before its environment): what applyTextureUnits reads of it.
Vec4 unitTexel(const RenderScene& scene, const EyeFrame& eye, const SurfaceHit& sh, const TexUnit& tu,
               const UnitRay& ray, MipMode mode);

/// The fragment colour after every unit of `sh.material`, from the lit
/// (or unlit) colour `primary`: each unit's texel at its own coordinates
/// and level of detail, through its environment, in unit order.
/// `info` (optional) gets unit 0's lookup, `texel0` its texel.
Vec4 applyTextureUnits(const RenderScene& scene, const EyeFrame& eye, const SurfaceHit& sh, Vec4 primary,
                       const UnitRay& ray, MipMode mode, TextureLookupInfo* info = nullptr, Vec4* texel0 = nullptr);

}  // namespace specula
