#include "core/render/fragment_state.h"

#include <algorithm>
#include <cmath>

#include "core/render/tex_units.h"
#include "core/render/texture_sampling.h"
#include "core/render/tracer.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

float clamp1(float v) {
    return v < 0.f ? 0.f : (v > 1.f ? 1.f : v);
}

/// GL 2.1 table 4.2: the factor of one blend operand, per channel.
Vec3 factor(BlendFactor f, Vec3 s, float as, Vec3 d, Vec4 c) {
    constexpr float ad = 1.f;  // destination alpha: no alpha channel
    switch (f) {
        case BlendFactor::Zero:
            return Vec3(0.f);
        case BlendFactor::One:
            return Vec3(1.f);
        case BlendFactor::SrcColor:
            return s;
        case BlendFactor::OneMinusSrcColor:
            return Vec3(1.f) - s;
        case BlendFactor::DstColor:
            return d;
        case BlendFactor::OneMinusDstColor:
            return Vec3(1.f) - d;
        case BlendFactor::SrcAlpha:
            return Vec3(as);
        case BlendFactor::OneMinusSrcAlpha:
            return Vec3(1.f - as);
        case BlendFactor::DstAlpha:
            return Vec3(ad);
        case BlendFactor::OneMinusDstAlpha:
            return Vec3(1.f - ad);
        case BlendFactor::ConstantColor:
            return c.xyz();
        case BlendFactor::OneMinusConstantColor:
            return Vec3(1.f) - c.xyz();
        case BlendFactor::ConstantAlpha:
            return Vec3(c.w);
        case BlendFactor::OneMinusConstantAlpha:
            return Vec3(1.f - c.w);
        case BlendFactor::SrcAlphaSaturate:
            return Vec3(std::fmin(as, 1.f - ad));
    }
    return Vec3(1.f);
}

}  // namespace

float fragmentAlpha(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mip,
                    const EyeFrame* eye, const Vec3* vertexEye) {
    const Material& m = *sh.material;
    Vec4 c;
    if (!m.lighting) {
        c = sh.color;
    } else {
        const bool back = m.twoSided && (sh.frontFace == m.frontFaceCW);
        c = applyColorMode(back ? m.back : m.front, m.colorMode, sh.color).diffuse;
    }
    float a = clamp1(c.w);
    if (m.unitCount && eye) {
        // Every unit in order. The RGB a combiner may fold into alpha
        // (DOT3_RGBA of PRIMARY_COLOR) is the unlit colour's: lighting is
        // not evaluated for a hit filter.
        const Vec4 primary{clamp1(c.x), clamp1(c.y), clamp1(c.z), a};
        return clamp1(
            applyTextureUnits(scene, *eye, sh, primary, UnitRay{rayDir, coneWidth, sh.coneSpread, vertexEye}, mip).w);
    }
    if (m.texture >= 0) {
        const Vec4 texel = sampleTexture(scene, sh, coneWidth, rayDir, mip);
        const Vec4 f{0, 0, 0, a};
        a = clamp1(applyTexEnv(m.texEnv, scene.textures[size_t(m.texture)].baseFormat, f, texel, m.texEnvColor).w);
    }
    return a;
}

bool faceCulled(const Material& m, bool ngTowardsRay) {
    const bool front = ngTowardsRay != m.frontFaceCW;
    switch (m.cull) {
        case CullMode::None:
            return false;
        case CullMode::Back:
            return !front;
        case CullMode::Front:
            return front;
        case CullMode::FrontAndBack:
            return true;
    }
    return false;
}

float fogFactor(const FogState& fog, float z) {
    float f = 1.f;
    switch (fog.mode) {
        case FogMode::Linear:
            // GL: (end - z) / (end - start); start == end divides by zero: no fog beyond end.
            f = fog.end != fog.start ? (fog.end - z) / (fog.end - fog.start) : (z < fog.end ? 1.f : 0.f);
            break;
        case FogMode::Exp:
            f = std::exp(-fog.density * z);
            break;
        case FogMode::Exp2: {
            const float dz = fog.density * z;
            f = std::exp(-dz * dz);
            break;
        }
    }
    return std::isfinite(f) ? clamp1(f) : 0.f;
}

Vec3 blendColors(const BlendState& b, Vec3 src, float srcAlpha, Vec3 dst) {
    const Vec3 s = clamp01(src), d = clamp01(dst);
    const float as = clamp1(srcAlpha);
    const Vec3 sf = factor(b.srcRGB, s, as, d, b.color), df = factor(b.dstRGB, s, as, d, b.color);
    Vec3 r;
    switch (b.eqRGB) {
        case BlendEquation::Add:
            r = s * sf + d * df;
            break;
        case BlendEquation::Subtract:
            r = s * sf - d * df;
            break;
        case BlendEquation::ReverseSubtract:
            r = d * df - s * sf;
            break;
        case BlendEquation::Min:  // the factors do not apply
            r = Vec3(std::fmin(s.x, d.x), std::fmin(s.y, d.y), std::fmin(s.z, d.z));
            break;
        case BlendEquation::Max:
            r = Vec3(std::fmax(s.x, d.x), std::fmax(s.y, d.y), std::fmax(s.z, d.z));
            break;
    }
    return clamp01(r);
}

bool FragmentFilter::accept(const Ray& ray, const Hit& candidate, const HitQuery& query) const {
    const RenderScene& scene = m_tracer.scene();
    const Material& m = scene.materials[hitMaterial(scene, candidate.prim, candidate.instance)];
    if (query.camera && m.cull != CullMode::None &&
        faceCulled(m, dot(hitGeometricNormal(scene, candidate.prim, candidate.instance), ray.dir) < 0.f))
        return false;
    if (!m.alphaTest.enabled) return true;
    const SurfaceHit sh = m_tracer.surfaceHit(ray, candidate);
    const float width = query.coneWidth + query.coneSpread * candidate.t;
    return m.alphaTest.passes(fragmentAlpha(scene, sh, width, normalize(ray.dir), m_tracer.mipMode(),
                                            &m_tracer.eyeFrame(), m_tracer.texgenEye(query.camera)));
}

}  // namespace specula
