#pragma once
/// Texture lookup at a ray hit, with the level of detail chosen from the
/// ray's footprint, and GL 2.1's texture environment (docs/rendering-model.md, section 6).
/// The tracer calls only these two.
///
/// Footprint: ray cones (Akenine-Möller et al., "Texture Level of Detail
/// Strategies for Real-Time Ray Tracing", Ray Tracing Gems ch. 20, 2019),
/// not ray differentials (Igehy 1999), because the cone is what the tracer
/// carries (RayCone in core/render/tracer.h: a width and a spread, two floats per
/// ray where differentials need four vectors), and through flat mirrors a
/// cone is exact: the reflected cone keeps its spread and carries its width
/// on, so a texture seen in a mirror is filtered for the whole path length.
/// What cones give up: on curved mirrors and refraction they only
/// approximate (differentials would follow the curvature), and their
/// footprint is round, so anisotropy comes from the surface tilt alone.
///
/// Level of detail (RTG ch. 20, the ray-cone level of detail), in level-0 texels:
///
///     lambda = log2( W / |cos theta| * sqrt(texelArea / worldArea) )
///
///   W          the cone's width at the hit (world units),
///   theta      the angle between the ray and the triangle's geometric normal,
///   texelArea  |(t1 - t0) x (t2 - t0)| * width * height  (the triangle's uv area in texels),
///   worldArea  |(p1 - p0) x (p2 - p0)|                   (its world area; both doubled).
///
/// Anisotropic: the cone's footprint on the triangle's plane is an ellipse,
/// W across the ray and W / |cos theta| along the ray direction projected
/// into the plane. The triangle's uv Jacobian (world -> texels) maps those
/// two diameters into texel space, where the ellipse's axes (a 2x2 singular
/// value decomposition) give its major length Lmax, minor length Lmin and
/// major direction. N = min(ceil(Lmax / Lmin), kMaxAnisotropy) trilinear
/// taps at lambda = log2(Lmax / N), spread evenly along the major axis
/// across the footprint (what EXT_texture_filter_anisotropic describes
/// hardware doing).
///
/// Mip modes against the texture's own filters:
///   off        the texture's filters without mip levels: its mag filter for
///              lambda <= 0, else its min filter's within-level part
///              (NEAREST or LINEAR) on level 0;
///   nearest    the texture's within-level min filter, nearest level
///              (<within>_MIPMAP_NEAREST);
///   trilinear  LINEAR_MIPMAP_LINEAR;
///   aniso      N LINEAR_MIPMAP_LINEAR taps as above;
///   gl         the texture's own min filter (its within-level and
///              between-level parts, or none), as the GL view draws it.
/// The mag filter is always the texture's own (GL's lambda <= c rule). The
/// mip modes but gl override the texture's own min filter, also for a texture
/// whose min filter is not mip-mapped: the flag chooses the filtering for the
/// whole render, so its cost and look can be compared. The texture's LOD
/// bias and min/max LOD apply in every mode.
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula {

struct SurfaceHit;

/// The largest number of taps `aniso` takes along a footprint.
constexpr int kMaxAnisotropy = 16;
/// The most taps `--mip gl` takes on `tex`: its maximum anisotropy, whole,
/// within [1, kMaxAnisotropy] (clamped as a float first: a file may say 1e30).
inline int anisotropyTaps(const Texture& tex) {
    const float a = tex.maxAnisotropy;
    return a >= float(kMaxAnisotropy) ? kMaxAnisotropy : a >= 1.f ? int(a) : 1;
}

/// What the lookup reports back (for the inspector and the mip-level AOV).
struct TextureLookupInfo {
    float lod = 0;         // lambda before the texture's LOD bias (aniso: each tap's lambda)
    float footprint = 0;   // world-space width of the ray cone at the hit
    int level = 0;         // the finest mip level read (0 when magnified)
    int taps = 1;          // trilinear taps (aniso), else 1
    float anisotropy = 1;  // Lmax / Lmin of the footprint in texels (aniso), else 1
};

/// Samples unit 0 of `sh.material` (which must be textured). `coneWidth` is
/// the world-space width of the ray cone at the hit, `rayDir` the unit
/// direction of the ray that hit.
Vec4 sampleTexture(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mode,
                   TextureLookupInfo* info = nullptr);

/// The same lookup for any texture, with coordinates tc[] at the vertices
/// of triangle `prim` (of `instance`'s prototype, or kNoInstance: of the
/// flat triangles) and `uv` at the hit (a unit's own coordinates).
Vec4 sampleTextureCoords(const RenderScene& scene, const Texture& tex, uint32_t prim, uint32_t instance,
                         const Vec2 tc[3], Vec2 uv, float coneWidth, Vec3 rayDir, MipMode mode,
                         TextureLookupInfo* info = nullptr);

/// A lookup at `st` whose footprint is `texels` level-0 texels wide (from
/// the angular width of a direction: sphere and cube maps). `aniso` filters
/// these lookups isotropically, as `trilinear`.
Vec4 sampleTextureFootprint(const Texture& tex, Vec2 st, float texels, MipMode mode, TextureLookupInfo* info = nullptr);

/// GL 2.1's texture environment (tables 3.22 and 3.23) for unit 0:
/// `fragment` is the lit (or unlit) colour Cf/Af, `texel` the lookup in the
/// texel form of `base` (core/texture/texture.h), `envColor` TEXTURE_ENV_COLOR Cc/Ac.
/// DECAL with ALPHA, LUMINANCE, LUMINANCE_ALPHA or INTENSITY textures is
/// undefined in GL; we do what Mesa does (NV_texture_shader's rule): the
/// fragment passes unchanged. ADD is clamped to [0,1] as in GL.
Vec4 applyTexEnv(TexEnvMode mode, BaseFormat base, Vec4 fragment, Vec4 texel, Vec4 envColor);

}  // namespace specula
