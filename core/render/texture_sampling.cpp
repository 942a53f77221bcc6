#include "core/render/texture_sampling.h"

#include <algorithm>
#include <cmath>

#include "core/base/mutant.h"
#include "core/render/interaction.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

// |cos theta| below this is treated as this: a ray grazing the plane has a
// footprint longer than any texture, and the level clamps to the last anyway.
constexpr float kMinCos = 1e-4f;

/// The hit triangle measured for texturing: world edges, unit normal,
/// doubled world area, and its uv edges in level-0 texels.
struct TriangleTexels {
    Vec3 e1, e2, n;
    float worldArea2 = 0;
    Vec2 d1, d2;
    float texelArea2 = 0;
};

TriangleTexels measure(const RenderScene& scene, uint32_t prim, uint32_t instance, const Texture& tex, const Vec2& t0,
                       const Vec2& t1, const Vec2& t2) {
    TriangleTexels m;
    Vec3 p[3];
    trianglePositions(scene, prim, instance, p);
    m.e1 = p[1] - p[0];
    m.e2 = p[2] - p[0];
    Vec3 c = cross(m.e1, m.e2);
    m.worldArea2 = length(c);
    m.n = m.worldArea2 > 0.f ? c / m.worldArea2 : Vec3(0, 0, 1);
    const float w = float(tex.width()), h = float(tex.height());
    m.d1 = {(t1.x - t0.x) * w, (t1.y - t0.y) * h};
    m.d2 = {(t2.x - t0.x) * w, (t2.y - t0.y) * h};
    m.texelArea2 = std::fabs(m.d1.x * m.d2.y - m.d1.y * m.d2.x);
    return m;
}

float absCos(const TriangleTexels& m, Vec3 rayDir) {
    return std::max(std::fabs(dot(rayDir, m.n)), kMinCos);
}

/// The ray-cone lambda of the header comment.
float isotropicLambda(const TriangleTexels& m, float coneWidth, Vec3 rayDir) {
    if (!(m.worldArea2 > 0.f)) return 0.f;  // a degenerate triangle cannot be hit; be safe
    const float lambda = std::log2(coneWidth / absCos(m, rayDir) * std::sqrt(m.texelArea2 / m.worldArea2));
    return SPECULA_MUTANT("mip-lambda-plus-one") ? lambda + 1.f : lambda;
}

/// The footprint ellipse in texel space.
struct Ellipse {
    float major = 0, minor = 0;  // full axis lengths, texels
    Vec2 majorUv;                // the major axis as a uv vector (full length)
};

Ellipse footprintEllipse(const TriangleTexels& m, float coneWidth, Vec3 rayDir, const Texture& tex) {
    Ellipse el;
    if (!(m.worldArea2 > 0.f)) return el;
    // World-space gradients of the texel coordinates x and y on the plane:
    // with dual vectors g1, g2 (g_i . e_j = delta_ij), a world vector v in
    // the plane moves the texel position by (Sx . v, Sy . v).
    const float e11 = dot(m.e1, m.e1), e12 = dot(m.e1, m.e2), e22 = dot(m.e2, m.e2);
    const float det = m.worldArea2 * m.worldArea2;
    const Vec3 g1 = (m.e1 * e22 - m.e2 * e12) / det;
    const Vec3 g2 = (m.e2 * e11 - m.e1 * e12) / det;
    const Vec3 sx = g1 * m.d1.x + g2 * m.d2.x;
    const Vec3 sy = g1 * m.d1.y + g2 * m.d2.y;
    // The cone's ellipse on the plane: W / |cos| along the projected ray, W across.
    const float cosT = absCos(m, rayDir);
    Vec3 along = rayDir - m.n * dot(rayDir, m.n);
    const float la = length(along);
    along = la > 1e-6f ? along / la : normalize(m.e1);  // head-on: any direction in the plane
    const Vec3 across = cross(m.n, along);
    const Vec2 a{dot(sx, along) * (coneWidth / cosT), dot(sy, along) * (coneWidth / cosT)};
    const Vec2 b{dot(sx, across) * coneWidth, dot(sy, across) * coneWidth};
    // a and b are conjugate diameters of the texel-space ellipse M * circle,
    // M = [a b]; its axes are the singular values of M, from M M^T.
    const float p = a.x * a.x + b.x * b.x, q = a.x * a.y + b.x * b.y, r = a.y * a.y + b.y * b.y;
    const float mean = 0.5f * (p + r), dev = std::sqrt(0.25f * (p - r) * (p - r) + q * q);
    const float l1 = mean + dev, l2 = std::max(mean - dev, 0.f);
    el.major = std::sqrt(l1);
    el.minor = std::sqrt(l2);
    // Eigenvector of l1: pick the better conditioned of the two forms.
    Vec2 v1{q, l1 - p}, v2{l1 - r, q};
    Vec2 v = (v1.x * v1.x + v1.y * v1.y) > (v2.x * v2.x + v2.y * v2.y) ? v1 : v2;
    float lv = std::sqrt(v.x * v.x + v.y * v.y);
    if (!(lv > 0.f)) v = {1, 0}, lv = 1;  // round footprint: any direction
    el.majorUv = {v.x / lv * el.major / float(tex.width()), v.y / lv * el.major / float(tex.height())};
    return el;
}

}  // namespace

namespace {

/// Level 0 alone whatever lambda is: --mip off, or --mip gl on a texture
/// whose own min filter is not mip-mapped.
inline bool unmipped(const Texture& tex, MipMode mode) {
    return mode == MipMode::Off || (mode == MipMode::Gl && tex.minMip == MipFilter::None);
}

/// The lookup of the header comment, for texture coordinates tc[] at the
/// triangle's vertices and `uv` at the hit.
inline Vec4 sampleAt(const RenderScene& scene, const Texture& tex, uint32_t prim, uint32_t instance, const Vec2* tc,
                     Vec2 hitUv, float coneWidth, Vec3 rayDir, MipMode mode, TextureLookupInfo* info) {
    // Without mip-mapping, a texture whose minification and magnification
    // filters agree samples level 0 with that filter whatever lambda is
    // (Texture::sample): when nobody asks for the lambda, it is not computed.
    if (!info && unmipped(tex, mode) && tex.minFilter == tex.magFilter)
        return tex.sample(hitUv, 0.f, tex.minFilter, MipFilter::None);
    const TriangleTexels m = measure(scene, prim, instance, tex, tc[0], tc[1], tc[2]);
    TextureLookupInfo local;
    TextureLookupInfo& out = info ? *info : local;
    out = TextureLookupInfo{};
    out.footprint = coneWidth;

    switch (mode) {
        case MipMode::Off:
            out.lod = isotropicLambda(m, coneWidth, rayDir);
            return tex.sample(hitUv, out.lod, tex.minFilter, MipFilter::None, &out.level);
        case MipMode::Nearest:
            out.lod = isotropicLambda(m, coneWidth, rayDir);
            return tex.sample(hitUv, out.lod, tex.minFilter, MipFilter::Nearest, &out.level);
        case MipMode::Trilinear:
            out.lod = isotropicLambda(m, coneWidth, rayDir);
            return tex.sample(hitUv, out.lod, Filter::Linear, MipFilter::Linear, &out.level);
        case MipMode::Gl:
            if (tex.minMip != MipFilter::None && tex.maxAnisotropy > 1.f) break;  // GL's anisotropic filter
            out.lod = isotropicLambda(m, coneWidth, rayDir);
            return tex.sample(hitUv, out.lod, tex.minFilter, tex.minMip, &out.level);
        case MipMode::Aniso:
            break;
    }

    // --mip aniso: up to kMaxAnisotropy LINEAR_MIPMAP_LINEAR taps; --mip gl on
    // a texture with a maximum anisotropy: up to that many (GL's limit, here
    // kMaxAnisotropy) taps of the texture's own min filter.
    const bool own = mode == MipMode::Gl;
    const int most = own ? anisotropyTaps(tex) : kMaxAnisotropy;
    const Filter within = own ? tex.minFilter : Filter::Linear;
    const MipFilter between = own ? tex.minMip : MipFilter::Linear;
    const Ellipse el = footprintEllipse(m, coneWidth, rayDir, tex);
    // A footprint with no width in texels (a zero-width cone, or a uv map
    // that collapses one axis) is as long as it is: one tap, or all of them.
    float ratio = 1.f;
    if (el.major > 0.f) ratio = el.minor > 0.f ? el.major / el.minor : float(most);
    const int n = std::isfinite(ratio) ? std::clamp(int(std::ceil(ratio - 1e-4f)), 1, most) : 1;
    out.anisotropy = std::isfinite(ratio) ? ratio : 1.f;
    out.taps = n;
    out.lod = std::log2(el.major / float(n));
    if (n == 1) return tex.sample(hitUv, out.lod, within, between, &out.level);
    Vec4 sum{0, 0, 0, 0};
    for (int k = 0; k < n; ++k) {
        const float f = (float(k) + (SPECULA_MUTANT("aniso-taps-uncentred") ? 0.f : 0.5f)) / float(n) - 0.5f;
        const Vec2 uv{hitUv.x + el.majorUv.x * f, hitUv.y + el.majorUv.y * f};
        int level = 0;
        sum = sum + tex.sample(uv, out.lod, within, between, &level);
        out.level = k == 0 ? level : std::min(out.level, level);
    }
    return sum * (1.f / float(n));
}

}  // namespace

Vec4 sampleTexture(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mode,
                   TextureLookupInfo* info) {
    const Texture& tex = scene.textures[size_t(sh.material->texture)];
    if (!info && unmipped(tex, mode) && tex.minFilter == tex.magFilter)
        return tex.sample(sh.uv, 0.f, tex.minFilter, MipFilter::None);
    if (sh.instance != kNoInstance) {
        const auto& tri = scene.protoTriangles[sh.prim];
        const Vec2 tc[3] = {scene.protoUvs[tri[0]], scene.protoUvs[tri[1]], scene.protoUvs[tri[2]]};
        return sampleAt(scene, tex, sh.prim, sh.instance, tc, sh.uv, coneWidth, rayDir, mode, info);
    }
    const auto& tri = scene.triangles[sh.prim];
    const Vec2 tc[3] = {scene.uvs[tri[0]], scene.uvs[tri[1]], scene.uvs[tri[2]]};
    return sampleAt(scene, tex, sh.prim, kNoInstance, tc, sh.uv, coneWidth, rayDir, mode, info);
}

Vec4 sampleTextureCoords(const RenderScene& scene, const Texture& tex, uint32_t prim, uint32_t instance,
                         const Vec2 tc[3], Vec2 uv, float coneWidth, Vec3 rayDir, MipMode mode,
                         TextureLookupInfo* info) {
    return sampleAt(scene, tex, prim, instance, tc, uv, coneWidth, rayDir, mode, info);
}

Vec4 sampleTextureFootprint(const Texture& tex, Vec2 st, float texels, MipMode mode, TextureLookupInfo* info) {
    TextureLookupInfo local;
    TextureLookupInfo& out = info ? *info : local;
    out = TextureLookupInfo{};
    out.lod = texels > 0.f ? std::log2(texels) : -1000.f;
    switch (mode) {
        case MipMode::Off:
            return tex.sample(st, out.lod, tex.minFilter, MipFilter::None, &out.level);
        case MipMode::Nearest:
            return tex.sample(st, out.lod, tex.minFilter, MipFilter::Nearest, &out.level);
        case MipMode::Gl:
            return tex.sample(st, out.lod, tex.minFilter, tex.minMip, &out.level);
        default:
            return tex.sample(st, out.lod, Filter::Linear, MipFilter::Linear, &out.level);
    }
}

Vec4 applyTexEnv(TexEnvMode mode, BaseFormat base, Vec4 cf, Vec4 ct, Vec4 cc) {
    // Texel form (core/texture/texture.h): Lt and It are ct.x (= y = z), At is ct.w.
    const bool hasColor = base != BaseFormat::Alpha;
    const bool hasAlpha = base == BaseFormat::Alpha || base == BaseFormat::LuminanceAlpha ||
                          base == BaseFormat::Intensity || base == BaseFormat::RGBA;
    const Vec3 f = cf.xyz(), t = ct.xyz(), c = cc.xyz();
    const float af = cf.w, at = ct.w, ac = cc.w;
    Vec3 cv = f;
    float av = af;
    switch (mode) {
        case TexEnvMode::Replace:
            if (hasColor) cv = t;
            if (hasAlpha) av = at;
            break;
        case TexEnvMode::Modulate:
            if (hasColor) cv = f * t;
            if (hasAlpha) av = af * at;
            break;
        case TexEnvMode::Decal:
            if (base == BaseFormat::RGB)
                cv = t;
            else if (base == BaseFormat::RGBA)
                cv = SPECULA_MUTANT("texenv-decal-ignores-alpha") ? t : f * (1.f - at) + t * at;
            break;  // alpha is Af for every format
        case TexEnvMode::Blend:
            if (hasColor) cv = f * (Vec3(1.f) - t) + c * t;
            if (base == BaseFormat::Intensity)
                av = SPECULA_MUTANT("texenv-blend-intensity-alpha") ? af * at : af * (1.f - at) + ac * at;
            else if (hasAlpha)
                av = af * at;
            break;
        case TexEnvMode::Add:
            if (hasColor) cv = clamp01(f + t);
            if (base == BaseFormat::Intensity)
                av = std::min(af + at, 1.f);
            else if (hasAlpha)
                av = af * at;
            break;
    }
    return {cv, av};
}

}  // namespace specula
