#include "core/render/tracer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <optional>

#include "core/base/mutant.h"
#include "core/render/adaptive_aa.h"
#include "core/render/lanes.h"
#include "core/render/light_terms.h"
#include "core/render/texture_sampling.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

Vec4 clamp01(Vec4 c) {
    auto f = [](float v) { return v < 0.f ? 0.f : (v > 1.f ? 1.f : v); };
    return {f(c.x), f(c.y), f(c.z), f(c.w)};
}

/// glPow on four lanes: a whole exponent in (0, 128] squares as glPow does
/// (the same products in the same order), any other lane takes glPow itself.
inline lanes::F4 glPow4(lanes::F4 base, lanes::F4 e) {
    using namespace lanes;
    // One whole exponent on every lane (one material's shininess, a light's spot
    // exponent): the same squarings, steered by a scalar count.
    const float e0 = _mm_cvtss_f32(e.v);
    if (eq(e, F4(e0)).bits() == 15 && e0 > 0.f && e0 <= 128.f && e0 == float(int(e0))) {
        unsigned k = unsigned(e0);
        F4 result(1.f), b = base;
        for (;;) {
            if (k & 1u) result = result * b;
            k >>= 1;
            if (!k) break;
            b = b * b;
        }
        return select(le(base, F4(0.f)), F4(0.f), result);
    }
    const M4 whole = gt(e, F4(0.f)) & le(e, F4(128.f)) & eq(F4(_mm_cvtepi32_ps(_mm_cvttps_epi32(e.v))), e);
    __m128i k = _mm_and_si128(_mm_cvttps_epi32(e.v), _mm_castps_si128(whole.v));
    const __m128i one = _mm_set1_epi32(1), zero = _mm_setzero_si128();
    F4 result(1.f), b = base;
    while (_mm_movemask_epi8(_mm_cmpeq_epi32(k, zero)) != 0xffff) {
        const M4 bit = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(k, one), one));
        result = select(bit, result * b, result);
        k = _mm_srli_epi32(k, 1);
        b = b * b;
    }
    result = select(le(base, F4(0.f)), F4(0.f), result);
    result = select(eq(e, F4(0.f)), F4(1.f), result);
    if (const int slow = andNot(ne(e, F4(0.f)), whole).bits()) {
        alignas(16) float bv[4], ev[4], rv[4];
        base.store(bv);
        e.store(ev);
        result.store(rv);
        for (int j = 0; j < 4; ++j)
            if (slow & (1 << j)) rv[j] = glPow(bv[j], ev[j]);
        result = F4::load(rv);
    }
    return result;
}

}  // namespace

/// The geometry colour replaces the material component its ColorMode names.
MaterialSide applyColorMode(MaterialSide s, ColorMode mode, Vec4 c) {
    const ColorModeTakes takes = colorModeTakes(mode);
    if (takes.emission) s.emission = c;
    if (takes.ambient) s.ambient = c;
    if (takes.diffuse) s.diffuse = c;
    if (takes.specular) s.specular = c;
    return s;
}

bool MediumStack::contains(uint32_t m) const {
    for (int i = 0; i < count; ++i)
        if (material[i] == m) return true;
    return false;
}

MediumStack MediumStack::entered(uint32_t m, float n) const {
    MediumStack s = *this;
    if (s.count == kMax) {  // deeper nesting than any sane scene: drop the outermost
        for (int i = 1; i < kMax; ++i) {
            s.material[i - 1] = s.material[i];
            s.ior[i - 1] = s.ior[i];
        }
        --s.count;
    }
    s.material[s.count] = m;
    s.ior[s.count] = n;
    ++s.count;
    return s;
}

MediumStack MediumStack::left(uint32_t m) const {
    MediumStack s;
    for (int i = 0; i < count; ++i)
        if (material[i] != m) {
            s.material[s.count] = material[i];
            s.ior[s.count] = ior[i];
            ++s.count;
        }
    return s;
}

FresnelPolarised fresnelExactPolarised(float cosI, float n1, float n2) {
    float eta = n1 / n2;
    float sin2T = eta * eta * std::fmax(0.f, 1.f - cosI * cosI);
    if (sin2T >= 1.f) return {};
    float cosT = std::sqrt(1.f - sin2T);
    float rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
    float rp = (n2 * cosI - n1 * cosT) / (n2 * cosI + n1 * cosT);
    return {rs * rs, rp * rp};
}

float fresnelExact(float cosI, float n1, float n2) {
    const FresnelPolarised r = fresnelExactPolarised(cosI, n1, n2);
    return 0.5f * (r.s + (SPECULA_MUTANT("fresnel-no-p") ? r.s : r.p));
}

float fresnelSchlick(float cosI, float n1, float n2) {
    float r0 = (n1 - n2) / (n1 + n2);
    r0 *= r0;
    float c = cosI;
    if (n1 > n2 && !SPECULA_MUTANT("schlick-dense-side-angle")) {
        // Schlick's form uses the angle on the less dense side.
        float eta = n1 / n2;
        float sin2T = eta * eta * std::fmax(0.f, 1.f - cosI * cosI);
        if (sin2T >= 1.f) return 1.f;
        c = std::sqrt(1.f - sin2T);
    }
    float m = 1.f - c;
    return r0 + (1.f - r0) * m * m * m * m * m;
}

bool refractDirection(Vec3 d, Vec3 n, float eta, Vec3& out) {
    float cosI = -dot(d, n);
    float sin2T = eta * eta * std::fmax(0.f, 1.f - cosI * cosI);
    if (sin2T >= 1.f) return false;
    float cosT = std::sqrt(1.f - sin2T);
    out = normalize(d * eta + n * (eta * cosI - cosT));
    return true;
}

Tracer::Tracer(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings)
    : m_scene(scene),
      m_accel(accel),
      m_settings(settings),
      m_camera(scene.camera, settings.width, settings.height),
      m_tintedGlassShadows(settings.glassShadows == GlassShadows::Tinted && scene.features.dielectrics),
      m_filtered(scene.features.alphaTest || scene.features.faceCulling),
      m_transmitBlend(settings.alphaShadows == AlphaShadows::Transmit && scene.features.blending),
      m_fragmentOps(scene.features.blending || scene.features.fog),
      m_flatShading(scene.features.flatShading),
      m_scaledNormals(scene.features.scaledNormals),
      m_hasWide(!scene.widePrims.empty()),
      m_vertexLighting(settings.lighting == LightingAt::Vertex),
      m_glViewer(settings.viewer == ViewerModel::Gl),
      m_texgenVertex(settings.texgen == TexgenAt::Vertex && scene.features.texGen) {
    // subtreeBound's factors: the largest sum of child weights at any bounce
    // (F w_r + (1 - F) T <= max(w_r, T) per channel at a dielectric), and the
    // largest radiance a ray can return from one hit (local terms are clamped).
    for (const Material& m : scene.materials) {
        if (m.refractiveIndex > 0.f) {
            const Vec3 wr = m.isMirror() ? m.reflective : Vec3(1.f);
            m_rho = std::fmax(m_rho, std::fmax(maxComponent(wr), maxComponent(m.transmissive)));
        } else if (m.isMirror()) {
            m_rho = std::fmax(m_rho, maxComponent(m.reflective));
        }
    }
    m_radianceMax = std::fmax(1.f, maxComponent(scene.background));
    m_camera.viewBasis(m_eyeFrame.right, m_eyeFrame.up, m_eyeFrame.back);
}

float Tracer::subtreeBound(int depthLeft) const {
    double sum = 0, term = 1;
    for (int k = 0; k <= depthLeft; ++k, term *= m_rho) sum += term;
    return float(std::fmin(double(m_radianceMax) * sum, 1e9));
}

bool Tracer::cutByWeight(const Ray& child, RayKind kind, Vec3 weight, Vec3 childPath, int depthLeft, RayCounts& counts,
                         TraceRecorder* rec, int recId) const {
    const float w = maxComponent(childPath);
    if (!(w < m_settings.minWeight)) return false;
    ++counts.cutMinWeight;
    // Rounded up, so the sum stays a bound.
    counts.cutBoundFixed += uint64_t(std::ceil(std::ldexp(double(w) * double(subtreeBound(depthLeft)), 32)));
    if (rec) rec->cut(recId, kind, child, weight, depthLeft, "min-weight");
    return true;
}

Vec3 Tracer::traceSample(const Ray& ray, const RayCone& cone, RayCounts& counts, int32_t& object, TraceRecorder* rec,
                         int recId) const {
    Hit hit;
    const bool found = findHit(ray, hit, cone, true);
    ++counts.primary;
    object = found ? int32_t(hitDrawable(m_scene, hit.prim, hit.instance)) : -1;
    return shade(ray, found, hit, cone, m_settings.depth, counts, rec, recId, MediumStack(), Vec3(1.f),
                 RayPass{true, 0, 0.f});
}

Vec3 Tracer::shadowTransmission(const Ray& shadow, RayCounts& counts, bool blocked) const {
    // Shadow rays have no footprint: an alpha test samples level 0 with the magnification filter.
    const HitQuery query{&m_filter, 0.f, 0.f, false};
    if (!m_tintedGlassShadows) {
        if (!blocked) blocked = m_filtered ? m_accel.occludedFiltered(shadow, query) : m_accel.occluded(shadow);
        // Only a blended caster can pass light on a blocked segment; one
        // the query finds unblocked meets no caster, and the walk would
        // return 1 (glass with castShadow 0 tints unblocking: tinted
        // shadows walk every segment).
        if (!blocked) return Vec3(1.f);
        if (!m_transmitBlend) return Vec3(0.f);
    }
    // Walk the segment hit by hit: opaque casters block, dielectrics tint
    // (--shadow-through-glass tinted), blended surfaces pass 1 - alpha
    // (--shadow-through-alpha transmit), castShadow 0 surfaces are passed.
    // Bounded so degenerate stacks of coplanar glass cannot loop forever.
    Vec3 t(1.f);
    Ray r = shadow;
    for (int crossings = 0; crossings < 64; ++crossings) {
        Hit h;
        if (!(m_filtered ? m_accel.intersectFiltered(r, h, query) : m_accel.intersect(r, h))) return t;
        if (h.instance == Hit::kNone && m_scene.isWide(h.prim)) {  // points and lines cast no shadows: step past
            r.tnear = std::nextafter(h.t, kInf);
            continue;
        }
        const Material& m = m_scene.materials[hitMaterial(m_scene, h.prim, h.instance)];
        if (m.refractiveIndex > 0.f && m_tintedGlassShadows) {
            t = t * (SPECULA_MUTANT("shadow-glass-untinted") ? Vec3(1.f) : m.transmissive);
        } else if (m.blend.enabled && m_transmitBlend && m.castShadow) {
            const float a =
                fragmentAlpha(m_scene, surfaceHit(r, h), 0.f, normalize(r.dir), m_settings.mip, &m_eyeFrame);
            t = t * (1.f - a);
        } else if (m.castShadow) {
            return Vec3(0.f);
        }
        if (maxComponent(t) <= 0.f) return t;
        Vec3 tp[3];
        trianglePositions(m_scene, h.prim, h.instance, tp);
        SurfacePoint sp = surfacePoint(tp[0], tp[1], tp[2], h.u, h.v);
        Vec3 o = offsetRayOrigin(sp, cross(tp[1] - tp[0], tp[2] - tp[0]), r.dir);
        // Keep the far end fixed: the light is at origin + tfar * dir.
        Vec3 end = r.origin + r.dir * r.tfar;
        if (std::isfinite(r.tfar)) {
            r.dir = end - o;
            r.tfar = 1.f - 1e-5f;
        }
        r.origin = o;
        ++counts.shadow;
    }
    return Vec3(0.f);
}

SurfaceHit Tracer::surfaceHit(const Ray& ray, const Hit& hit) const {
    SurfaceHit sh;
    surfaceHitInto(ray, hit, sh);
    return sh;
}

void Tracer::surfaceHitInto(const Ray& ray, const Hit& hit, SurfaceHit& sh) const {
    // Every field written where it lives (a record built aside and copied
    // in stalls on store forwarding: its scalar stores, read back 16 bytes at a time).
    sh.instance = hit.instance;
    sh.coneSpread = 0.f;
    sh.normalScale = 1.f;
    sh.eye = nullptr;
    sh.wide = false;
    sh.prim = hit.prim;
    sh.u = hit.u;
    sh.v = hit.v;
    sh.t = hit.t;
    if (hit.instance != Hit::kNone) {
        instanceSurfaceHitInto(ray, hit, sh);
        return;
    }
    const auto& tri = m_scene.triangles[hit.prim];
    sh.material = &m_scene.materials[m_scene.triangleMaterial[hit.prim]];
    setHitGeometry(sh, ray.dir, m_scene.positions[tri[0]], m_scene.positions[tri[1]], m_scene.positions[tri[2]]);
    const float w = 1.f - hit.u - hit.v;
    Vec3 n = barycentric(m_scene.normals[tri[0]], m_scene.normals[tri[1]], m_scene.normals[tri[2]], w, hit.u, hit.v);
    const bool flat = m_flatShading && sh.material->flat && hit.prim < m_scene.flatNormals.size();
    if (flat) n = m_scene.flatNormals[hit.prim];  // GL_FLAT: the provoking vertex's
    const float len = setShadingNormal(sh, n);
    if (m_scaledNormals)  // GL lights with the normal's length (docs/rendering-model.md, "Normal lengths")
        sh.normalScale = flat ? glNormalScale(n, n, n, 1.f, 0.f, 0.f)
                              : glNormalScale(m_scene.normals[tri[0]], m_scene.normals[tri[1]], m_scene.normals[tri[2]],
                                              w, hit.u, hit.v);
    sh.uv = barycentric(m_scene.uvs[tri[0]], m_scene.uvs[tri[1]], m_scene.uvs[tri[2]], w, hit.u, hit.v);
    sh.color = barycentric(m_scene.colors[tri[0]], m_scene.colors[tri[1]], m_scene.colors[tri[2]], w, hit.u, hit.v);
    if (m_flatShading && sh.material->flat && hit.prim < m_scene.flatColors.size())
        sh.color = m_scene.flatColors[hit.prim];
    if (m_hasWide && m_scene.isWide(hit.prim)) {
        // A point or segment faces the ray; GL lights it with its normal as
        // given (points and lines have no back face).
        sh.wide = true;
        sh.ng = normalize(-ray.dir);
        sh.frontFace = true;
        sh.point.p = ray.origin + ray.dir * hit.t;
        if (!(len > 1e-20f && std::isfinite(len))) sh.n = sh.ng;
    }
}

Vec3 Tracer::shadeLocal(const SurfaceHit& sh, Vec3 viewDir, float coneWidth, RayCounts& counts, TraceRecorder* rec,
                        int recId, bool cameraRay) const {
    // One source, two instantiations: the render's drops the inspector's
    // bookkeeping at compile time, the inspector's records every step.
    return rec ? shadeLocalImpl<true>(sh, viewDir, coneWidth, counts, rec, recId, nullptr, cameraRay)
               : shadeLocalImpl<false>(sh, viewDir, coneWidth, counts, nullptr, -1, nullptr, cameraRay);
}

namespace {

/// The shadow ray from the hit towards the light (t = 1 at a positional
/// light), written field by field into `r` (a packet's slot: see surfaceHitInto).
inline void shadowRayInto(const Light& light, OffsetOrigins& origins, Vec3 l, Ray& r) {
    r.origin = origins.forDirection(l);
    r.tnear = 0.f;
    if (light.directional) {
        r.dir = l;
        r.tfar = kInf;
    } else {
        r.dir = light.position - r.origin;
        r.tfar = 1.f - 1e-5f;
    }
}
inline Ray shadowRayTo(const Light& light, OffsetOrigins& origins, Vec3 l) {
    Ray r;
    shadowRayInto(light, origins, l, r);
    return r;
}

/// Two-sided lighting lights back faces with the back material and the
/// flipped normal; one-sided lighting uses the front material and the
/// normal as given, exactly as GL does. FrontFace CW swaps the sides.
inline bool litFromBack(const SurfaceHit& sh, const Material& mat) {
    return mat.twoSided && (sh.frontFace == mat.frontFaceCW);
}
inline Vec3 lightingNormal(const SurfaceHit& sh, bool back) {
    // x * 1 is x: scenes whose normals GL lights at unit length keep their bits.
    return (back && !SPECULA_MUTANT("twosided-normal-unflipped") ? -sh.n : sh.n) * sh.normalScale;
}

/// The approximate culling rule: a light whose unshadowed contribution would
/// stay below the threshold is dropped, shadow ray and all.
inline bool belowThreshold(const Light& light, const MaterialSide& side, const LightGeometry& g, float k,
                           float threshold) {
    Vec4 most = light.diffuse * side.diffuse + light.specular * side.specular;
    return (SPECULA_MUTANT("cull-threshold-ignores-spot") ? g.att : k) * std::fmax(most.x, std::fmax(most.y, most.z)) <
           threshold;
}

/// Lights whose shadow answers a packet works out ahead (GL has 8).
constexpr size_t kPreLights = 8;

/// A deliberate bug of the scalar lighting is switched on (scripts/mutants.sh):
/// the packet's lanes leave the lighting to the scalar code that carries it.
/// Lanes set in a packet's mask (baseline x86-64 has no popcnt: __builtin_popcount is a call).
inline unsigned laneCount(int bits) {
    unsigned n = 0;
    for (unsigned b = unsigned(bits); b; b &= b - 1) ++n;
    return n;
}

bool lightingMutated() {
    return SPECULA_MUTANT("light-zero-pow-zero") || SPECULA_MUTANT("spot-no-exponent") ||
           SPECULA_MUTANT("light-no-attenuation") || SPECULA_MUTANT("light-ambient-unattenuated") ||
           SPECULA_MUTANT("separate-specular-ignored") || SPECULA_MUTANT("offset-none");
}

}  // namespace

struct Tracer::PreLit {
    /// Per light: 0 nothing ahead; 1 its geometry below; 2 also its shadow
    /// ray cast, unblocked; 3 cast and blocked; 4 cast and blocked, the
    /// walk through blended surfaces to follow (--shadow-through-alpha transmit).
    uint8_t state[kPreLights] = {};
    // LightGeometry's fields as plain floats: a packet's worth of these is
    // made per packet, and most are never written.
    float l[kPreLights][3], att[kPreLights], spot[kPreLights];
    mutable std::optional<OffsetOrigins> origins;  // the shadow rays' origins (the shading reuses them)
    Vec3 n;                                        // the normal the hit is lit with
    bool lit = false;                              // worked out ahead at all
    /// The lighting itself done with the packet's (shadePrimaryPacket's lanes):
    /// shadeLocalImpl's sum and separate specular before clamping, and its view vector.
    bool shaded = false;
    Vec4 primary, secondary;
    Vec3 toEye;
    LightGeometry g(size_t li) const {
        LightGeometry r;
        r.l = {l[li][0], l[li][1], l[li][2]};
        r.att = att[li];
        r.spot = spot[li];
        return r;
    }
    void set(size_t li, const LightGeometry& r) {
        l[li][0] = r.l.x;
        l[li][1] = r.l.y;
        l[li][2] = r.l.z;
        att[li] = r.att;
        spot[li] = r.spot;
        state[li] = 1;
    }
};

template <bool kRecord>
void Tracer::shadeLight(const SurfaceHit& sh, const MaterialSide& side, Vec3 n, Vec3 v, OffsetOrigins& origins,
                        size_t li, Vec4& sum, Vec4& spec, RayCounts& counts, TraceRecorder* rec, int recId,
                        const PreLit* pre) const {
    const Material& mat = *sh.material;
    const Light& light = m_scene.lights[li];
    // Unread (and so compiled away) in the render's instantiation.
    LightTerm lt;
    lt.light = int(li);
    // Reports the term to the recorder however the body ends.
    struct Report {
        TraceRecorder* rec;
        int id;
        const LightTerm& term;
        ~Report() {
            if constexpr (kRecord) rec->light(id, term);
        }
    } report{rec, recId, lt};
    if (!(mat.lightMask & (1u << light.lightNum))) return;
    lt.enabled = true;
    const int ahead = pre && li < kPreLights ? pre->state[li] : 0;
    const LightGeometry g = ahead ? pre->g(li) : lightGeometry(light, sh.point.p, n);
    const Vec3 l = g.l;
    float k = g.att * g.spot;
    lt.attenuation = g.att;
    lt.spot = g.spot;
    // With the exact culling rules off, the shadow rays they save are
    // still cast (and their answer ignored), to measure the saving.
    auto castWasted = [&](bool rule, uint64_t& culled) {
        if (sh.wide) return;  // no shadow rays for points and lines
        if (m_settings.cullExact && rule) {
            ++culled;
            return;
        }
        ++counts.shadow;
        (void)shadowTransmission(shadowRayTo(light, origins, l), counts);
    };
    if (k == 0.f) {  // outside the spot cone
        castWasted(SPECULA_MUTANT("cull-spot-reads-backfacing") ? m_settings.cullBackFacing : m_settings.cullSpotCone,
                   counts.culledSpotCone);
        return;
    }
    const Vec4 ambient = (light.ambient * side.ambient) * (SPECULA_MUTANT("light-ambient-unattenuated") ? 1.f : k);
    lt.ambient = ambient;
    sum = sum + ambient;
    float ndotl = dot(n, l);
    lt.nDotL = ndotl;
    if (ndotl <= 0.f) {  // GL: no diffuse or specular facing away
        castWasted(m_settings.cullBackFacing, counts.culledBackFacing);
        return;
    }
    if (m_settings.cullThreshold > 0.f && belowThreshold(light, side, g, k, m_settings.cullThreshold)) {
        ++counts.culledThreshold;
        return;
    }

    Vec3 tr(1.f);
    if (!kRecord && (ahead == 2 || ahead == 3) && !sh.wide) {  // cast with its packet's (shadePrimaryPacket)
        ++counts.shadow;
        tr = Vec3(ahead == 3 ? 0.f : 1.f);
    } else if (!sh.wide) {
        Ray shadow = shadowRayTo(light, origins, l);
        ++counts.shadow;
        lt.shadowRay = shadow;
        tr = shadowTransmission(shadow, counts, !kRecord && ahead == 4);
        lt.transmission = tr;
    }
    if (maxComponent(tr) <= 0.f) {
        lt.shadow = LightTerm::Shadow::Blocked;
        return;  // shadowed: ambient only
    }
    lt.shadow = LightTerm::Shadow::Lit;
    Vec4 tr4{tr.x, tr.y, tr.z, 1.f};
    const Vec4 diffuse = (light.diffuse * side.diffuse) * tr4 * (k * ndotl);
    lt.diffuse =
        SPECULA_MUTANT("inspect-diffuse-untransmitted") ? (light.diffuse * side.diffuse) * (k * ndotl) : diffuse;
    sum = sum + diffuse;
    float s = specularFactor(m_settings.specular, n, l, v, ndotl, side.shininess);
    lt.specularFactor = s;
    const Vec4 specular = (light.specular * side.specular) * tr4 * (k * s);
    lt.specular = specular;
    spec = spec + specular;
}

template <bool kRecord>
void Tracer::vertexLit(const SurfaceHit& sh, Vec3 viewDir, bool cameraRay, RayCounts& counts, TraceRecorder* rec,
                       int recId, Vec4& primary, Vec4& secondary, LocalTerms& terms) const {
    const Material& mat = *sh.material;
    const bool back = litFromBack(sh, mat);
    const MaterialSide& base = back ? mat.back : mat.front;
    HitTriangle tri;
    fetchTriangle(m_scene, sh.prim, sh.instance == Hit::kNone ? kNoInstance : sh.instance, tri);
    float weight[3] = {1.f - sh.u - sh.v, sh.u, sh.v};
    int corners = 3;
    if (m_flatShading && mat.flat && sh.instance == Hit::kNone && sh.prim < m_scene.flatCorners.size()) {
        // GL_FLAT: the provoking vertex's lit colour for the whole triangle.
        tri.p[0] = tri.p[m_scene.flatCorners[sh.prim]];
        tri.n[0] = m_scene.flatNormals[sh.prim];
        tri.c[0] = m_scene.flatColors[sh.prim];
        weight[0] = 1.f, corners = 1;
    }
    const Vec3 from = sh.point.p - viewDir * sh.t;  // the ray's origin: the local viewer
    MaterialSide side[3];
    Vec3 n[3], v[3];
    Vec4 sum[3], spec[3];
    auto mix = [&](const auto* x) {  // the corners' values (Vec4 or float) by their weights
        auto r = x[0] * weight[0];
        for (int j = 1; j < corners; ++j) r = r + x[j] * weight[j];
        return r;
    };
    for (int j = 0; j < corners; ++j) {
        side[j] = applyColorMode(base, mat.colorMode, tri.c[j]);
        // The normal as GL lights it: the vertex's, at its length (a NaN one: Ng's).
        const Vec3 nj = std::isfinite(tri.n[j].x + tri.n[j].y + tri.n[j].z) ? tri.n[j] : sh.ng;
        n[j] = back ? -nj : nj;
        v[j] = specularViewer(mat, cameraRay, normalize(from - tri.p[j]));
        sum[j] = side[j].emission + mat.globalAmbient * side[j].ambient;
        spec[j] = Vec4{0, 0, 0, 0};
    }
    if constexpr (kRecord) {
        Vec4 e[3], a[3];
        for (int j = 0; j < corners; ++j) e[j] = side[j].emission, a[j] = mat.globalAmbient * side[j].ambient;
        terms.emission = mix(e);
        terms.globalAmbient = mix(a);
    }
    std::optional<OffsetOrigins> origins;  // the hit's shadow-ray origins, made once
    for (size_t li = 0; li < m_scene.lights.size(); ++li) {
        const Light& light = m_scene.lights[li];
        LightTerm lt;
        lt.light = int(li);
        if (!(mat.lightMask & (1u << light.lightNum))) {
            if constexpr (kRecord) rec->light(recId, lt);
            continue;
        }
        lt.enabled = true;
        LightGeometry g[3];
        float k[3], ndotl[3];
        Vec4 ambient[3], diffuse[3], specular[3];
        bool litSomewhere = false, inCone = false, threshold = m_settings.cullThreshold > 0.f;
        for (int j = 0; j < corners; ++j) {
            g[j] = lightGeometry(light, tri.p[j], n[j]);
            k[j] = g[j].att * g[j].spot;
            ndotl[j] = dot(n[j], g[j].l);
            ambient[j] = (light.ambient * side[j].ambient) * k[j];
            diffuse[j] = specular[j] = Vec4{0, 0, 0, 0};
            sum[j] = sum[j] + ambient[j];
            inCone |= k[j] != 0.f;
            const bool faces = k[j] != 0.f && ndotl[j] > 0.f;
            litSomewhere |= faces;
            if (faces && threshold) threshold = belowThreshold(light, side[j], g[j], k[j], m_settings.cullThreshold);
        }
        // The hit's shadow ray, towards the light from the hit itself.
        const Vec3 l = lightGeometry(light, sh.point.p, sh.ng).l;
        if (!origins) origins.emplace(sh.point, sh.ng);
        Vec3 tr(0.f);
        if (!litSomewhere) {  // no vertex lit by it: the exact rules save the ray
            if (m_settings.cullExact) {
                ++(inCone ? counts.culledBackFacing : counts.culledSpotCone);
            } else {
                ++counts.shadow;
                (void)shadowTransmission(shadowRayTo(light, *origins, l), counts);
            }
        } else if (threshold) {
            ++counts.culledThreshold;
        } else {
            const Ray shadow = shadowRayTo(light, *origins, l);
            ++counts.shadow;
            tr = shadowTransmission(shadow, counts);
            lt.shadowRay = shadow;
            lt.transmission = tr;
            lt.shadow = maxComponent(tr) > 0.f ? LightTerm::Shadow::Lit : LightTerm::Shadow::Blocked;
        }
        if (maxComponent(tr) > 0.f) {
            const Vec4 tr4{tr.x, tr.y, tr.z, 1.f};
            for (int j = 0; j < corners; ++j) {
                if (!(k[j] != 0.f && ndotl[j] > 0.f)) continue;
                diffuse[j] = (light.diffuse * side[j].diffuse) * tr4 * (k[j] * ndotl[j]);
                const float s = specularFactor(m_settings.specular, n[j], g[j].l, v[j], ndotl[j], side[j].shininess);
                specular[j] = (light.specular * side[j].specular) * tr4 * (k[j] * s);
                sum[j] = sum[j] + diffuse[j];
                spec[j] = spec[j] + specular[j];
            }
        }
        if constexpr (kRecord) {  // the light's terms at the hit, mixed from its vertices
            float att[3], spot[3], nl[3];
            for (int j = 0; j < corners; ++j) att[j] = g[j].att, spot[j] = g[j].spot, nl[j] = ndotl[j];
            lt.attenuation = mix(att);
            lt.spot = mix(spot);
            lt.nDotL = mix(nl);
            lt.ambient = mix(ambient);
            lt.diffuse = mix(diffuse);
            lt.specular = mix(specular);
            rec->light(recId, lt);
        }
    }
    // GL clamps each vertex's colours before they are interpolated.
    Vec4 p[3], s[3];
    for (int j = 0; j < corners; ++j) {
        const float alpha = side[j].diffuse.w;
        if (mat.separateSpecular) {
            sum[j].w = alpha;
            p[j] = clamp01(sum[j]);
            s[j] = clamp01(spec[j]);
        } else {
            p[j] = sum[j] + spec[j];
            p[j].w = alpha;
            p[j] = clamp01(p[j]);
            s[j] = Vec4{0, 0, 0, 0};
        }
    }
    primary = mix(p);
    secondary = mix(s);
}

template <bool kRecord>
Vec3 Tracer::shadeLocalImpl(const SurfaceHit& sh, Vec3 viewDir, float coneWidth, RayCounts& counts, TraceRecorder* rec,
                            int recId, const PreLit* pre, bool cameraRay) const {
    const Material& mat = *sh.material;
    Vec4 primary, secondary{0, 0, 0, 0};
    LocalTerms terms;
    Vec3 toEye;  // normalize(-viewDir) where lit: the texture's direction is its negation, bit for bit
    if (!mat.lighting) {
        primary = sh.color;                       // GL_LIGHTING off: the unlit geometry colour
    } else if (!kRecord && pre && pre->shaded) {  // lit with its packet's lanes
        primary = pre->primary;
        secondary = pre->secondary;
        toEye = pre->toEye;
    } else if (m_vertexLighting && !sh.wide) {  // points and lines stay lit at the hit
        vertexLit<kRecord>(sh, viewDir, cameraRay, counts, rec, recId, primary, secondary, terms);
        toEye = normalize(-viewDir);
    } else {
        bool back = litFromBack(sh, mat);
        MaterialSide side = applyColorMode(back ? mat.back : mat.front, mat.colorMode, sh.color);
        Vec3 n = lightingNormal(sh, back);
        Vec3 ng = sh.ng;
        toEye = normalize(-viewDir);
        const Vec3 v = specularViewer(mat, cameraRay, toEye);
        Vec4 sum = side.emission + mat.globalAmbient * side.ambient;
        if constexpr (kRecord) {
            terms.emission = side.emission;
            terms.globalAmbient = mat.globalAmbient * side.ambient;
        }
        Vec4 spec{0, 0, 0, 0};
        // The shadow-ray origins: each side made at most once, for all the lights.
        // A packet's hit uses the origins its shadow rays were made from, in place.
        std::optional<OffsetOrigins> own;
        OffsetOrigins& origins = pre && pre->origins ? *pre->origins : own.emplace(sh.point, ng);
        for (size_t li = 0; li < m_scene.lights.size(); ++li)
            shadeLight<kRecord>(sh, side, n, v, origins, li, sum, spec, counts, rec, recId, pre);
        sum.w = side.diffuse.w;
        if (mat.separateSpecular && !SPECULA_MUTANT("separate-specular-ignored")) {
            primary = sum;
            secondary = spec;
        } else {
            primary = sum + spec;
            primary.w = side.diffuse.w;
        }
    }
    primary = clamp01(primary);
    terms.lit = primary;
    auto rayDir = [&] { return mat.lighting ? -toEye : normalize(viewDir); };
    if (mat.unitCount) {  // texgen, cube maps, several units, combiners
        TextureLookupInfo info;
        Vec4 texel{0, 0, 0, 0};
        primary = applyTextureUnits(m_scene, sh.eye ? *sh.eye : m_eyeFrame, sh, primary,
                                    UnitRay{rayDir(), coneWidth, sh.coneSpread, texgenEye(cameraRay)}, m_settings.mip,
                                    kRecord ? &info : nullptr, kRecord ? &texel : nullptr);
        if constexpr (kRecord) {
            terms.textured = true;
            terms.texel = texel;
            terms.lod = info.lod;
            terms.footprint = info.footprint;
        }
    } else if (mat.texture >= 0) {
        TextureLookupInfo info;
        Vec4 texel = sampleTexture(m_scene, sh, coneWidth, rayDir(), m_settings.mip, kRecord ? &info : nullptr);
        primary = clamp01(
            applyTexEnv(mat.texEnv, m_scene.textures[size_t(mat.texture)].baseFormat, primary, texel, mat.texEnvColor));
        if constexpr (kRecord) {
            terms.textured = true;
            terms.texel = texel;
            terms.lod = info.lod;
            terms.footprint = info.footprint;
        }
    }
    Vec3 c = primary.xyz();
    if (mat.separateSpecular) c = clamp01(c + secondary.xyz());
    if constexpr (kRecord) {
        terms.result = c;
        rec->local(recId, terms);
    }
    return c;
}

Vec3 Tracer::trace(const Ray& ray, const RayCone& cone, int depth, RayCounts& counts, TraceRecorder* rec, int recId,
                   const MediumStack& media, Vec3 pathWeight) const {
    Hit hit;
    bool found = findHit(ray, hit, cone, false);
    return shade(ray, found, hit, cone, depth, counts, rec, recId, media, pathWeight);
}

bool Tracer::findHit(const Ray& ray, Hit& hit, const RayCone& cone, bool camera) const {
    if (!m_filtered) return m_accel.intersect(ray, hit);
    return m_accel.intersectFiltered(ray, hit, HitQuery{&m_filter, cone.width, cone.spread, camera});
}

Vec3 Tracer::fragmentOps(const Ray& ray, const SurfaceHit& sh, Vec3 color, const RayCone& cone, float coneWidth,
                         int depth, RayCounts& counts, TraceRecorder* rec, int recId, const MediumStack& media,
                         const RayPass& pass, Vec3 pathWeight) const {
    const Material& mat = *sh.material;
    const float segment = pass.travelled + sh.t * length(ray.dir);
    if (mat.fog.enabled) {
        // Camera rays: GL's (Mesa's) fog coordinate |z_eye|; other rays: the length of their segment.
        const float z = pass.camera ? std::fabs(dot(sh.point.p - m_camera.eye(), m_camera.forward())) : segment;
        const float f = fogFactor(mat.fog, z);
        color = color * f + mat.fog.color * (1.f - f);
    }
    if (!mat.blend.enabled) return color;
    const float alpha = fragmentAlpha(m_scene, sh, coneWidth, normalize(ray.dir), m_settings.mip,
                                      sh.eye ? sh.eye : &m_eyeFrame, texgenEye(pass.camera));
    Vec3 behind = m_scene.background;
    if (pass.layer < kMaxBlendLayers) {
        // The ray goes on through the surface, spending no depth.
        Ray next = spawnRay(sh, ray.dir);
        ++counts.transparent;
        RayPass nextPass{pass.camera, pass.layer + 1, segment};
        RayCone nextCone{coneWidth, cone.spread, cone.eye};
        int childId = rec ? rec->beginRay(recId, RayKind::Transparent, next, Vec3(1.f), depth) : -1;
        Hit h;
        bool found = findHit(next, h, nextCone, pass.camera);
        behind = shade(next, found, h, nextCone, depth, counts, rec, childId, media, pathWeight, nextPass);
    }
    return blendColors(mat.blend, color, alpha, behind);
}

Vec3 Tracer::shade(const Ray& ray, bool found, const Hit& hit, const RayCone& cone, int depth, RayCounts& counts,
                   TraceRecorder* rec, int recId, const MediumStack& media, Vec3 pathWeight,
                   const RayPass& pass) const {
    if (!found) {
        if (rec) rec->endRay(recId, m_scene.background);
        return m_scene.background;
    }
    SurfaceHit sh = surfaceHit(ray, hit);
    sh.coneSpread = cone.spread;
    sh.eye = cone.eye;
    if (rec) rec->hit(recId, hit, sh);
    return shadeSurface(ray, sh, cone, depth, counts, rec, recId, media, pathWeight, pass, nullptr);
}

RayCone Tracer::reflectedCone(const RayCone& cone, float width, Vec3 normal, EyeFrame& frame) const {
    // A flat mirror keeps the cone's spread; its width carries on from the hit.
    RayCone r{width, cone.spread, cone.eye};
    if (m_scene.features.texGen) {  // view-dependent texgen beyond it sees the mirror image's eye frame
        frame = mirrorImageFrame(cone.eye ? *cone.eye : m_eyeFrame, normal);
        r.eye = &frame;
    }
    return r;
}

Vec3 Tracer::shadeSurface(const Ray& ray, const SurfaceHit& sh, const RayCone& cone, int depth, RayCounts& counts,
                          TraceRecorder* rec, int recId, const MediumStack& media, Vec3 pathWeight, const RayPass& pass,
                          const PreLit* pre) const {
    float coneWidth = cone.widthAt(sh.t);
    Vec3 color = pre ? shadeLocalImpl<false>(sh, ray.dir, coneWidth, counts, nullptr, -1, pre, pass.camera)
                     : shadeLocal(sh, ray.dir, coneWidth, counts, rec, recId, pass.camera);
    const Material& mat = *sh.material;
    if (sh.wide) {  // points and lines: their local colour only
    } else if (depth > 0 && mat.refractiveIndex > 0.f) {
        color += traceDielectric(ray, sh, cone, coneWidth, depth, counts, rec, recId, media, pathWeight);
    } else if (depth > 0 && mat.isMirror()) {
        Vec3 d = normalize(ray.dir);
        // Reflect about the shading normal turned towards the viewer; fall
        // back to the geometric normal if interpolation would send the ray
        // into the surface.
        Vec3 n = dot(sh.n, d) > 0.f ? -sh.n : sh.n;
        Vec3 r = reflect(d, n);
        Vec3 ngv = sh.frontFace ? sh.ng : -sh.ng;
        if (dot(r, ngv) <= 0.f) {
            r = reflect(d, ngv);
            n = ngv;
        }
        Ray refl = spawnRay(sh, r);
        // Adaptive depth: the path weight is carried (and compared) only when it is on.
        const bool weighed = m_settings.minWeight > 0.f;
        const Vec3 childPath = weighed ? pathWeight * mat.reflective : pathWeight;
        if (!weighed ||
            !cutByWeight(refl, RayKind::Reflection, mat.reflective, childPath, depth - 1, counts, rec, recId)) {
            ++counts.reflection;
            EyeFrame mirrored;
            const RayCone reflCone = reflectedCone(cone, coneWidth, n, mirrored);
            int childId = rec ? rec->beginRay(recId, RayKind::Reflection, refl, mat.reflective, depth - 1) : -1;
            color += (SPECULA_MUTANT("mirror-untinted") ? Vec3(1.f) : mat.reflective) *
                     trace(refl, reflCone, depth - 1, counts, rec, childId, media, childPath);
        }
    }
    if (m_fragmentOps)
        color = fragmentOps(ray, sh, color, cone, coneWidth, depth, counts, rec, recId, media, pass, pathWeight);
    if (rec) rec->endRay(recId, color);
    return color;
}

Vec3 Tracer::traceDielectric(const Ray& ray, const SurfaceHit& sh, const RayCone& cone, float coneWidth, int depth,
                             RayCounts& counts, TraceRecorder* rec, int recId, const MediumStack& media,
                             Vec3 pathWeight) const {
    const Material& mat = *sh.material;
    const bool weighed = m_settings.minWeight > 0.f;
    const uint32_t matId = hitMaterial(m_scene, sh.prim, sh.instance);
    Vec3 d = normalize(ray.dir);
    // Entering or leaving is decided by the geometric normal:
    // arriving on the side Ng points to enters the object.
    bool entering = sh.frontFace;
    float n1, n2;
    MediumStack after;
    if (entering) {
        n1 = media.current();
        n2 = mat.refractiveIndex;
        after = media.entered(matId, mat.refractiveIndex);
    } else {
        // Leaving: the index is this object's own; beyond it lies whatever
        // encloses it (air if the stack does not know the object).
        n1 = mat.refractiveIndex;
        after = media.left(matId);
        n2 = after.current();
    }
    // Shading normal towards the incoming side, kept on the geometric side.
    Vec3 ngIn = entering ? sh.ng : -sh.ng;
    Vec3 n = dot(sh.n, ngIn) > 0.f ? sh.n : -sh.n;
    float cosI = std::fmin(1.f, std::fmax(0.f, -dot(d, n)));
    float fr = m_settings.fresnel == FresnelModel::Exact ? fresnelExact(cosI, n1, n2) : fresnelSchlick(cosI, n1, n2);
    Vec3 reflWeight = (mat.isMirror() ? mat.reflective : Vec3(1.f)) * fr;
    Vec3 result(0.f);
    RayCone childCone{coneWidth, cone.spread, cone.eye};  // refraction keeps the frame
    Vec3 t;
    bool refracts = fr < 1.f && refractDirection(d, n, SPECULA_MUTANT("refract-eta-inverted") ? n2 / n1 : n1 / n2, t);
    if (refracts && dot(t, ngIn) >= 0.f)
        refracts = refractDirection(d, ngIn, SPECULA_MUTANT("refract-eta-inverted") ? n2 / n1 : n1 / n2, t);
    if (refracts) {
        Vec3 w = mat.transmissive * (1.f - fr);
        if (maxComponent(w) > 0.f) {
            Ray tr = spawnRay(sh, t);
            const Vec3 childPath = weighed ? pathWeight * w : pathWeight;
            if (!weighed || !cutByWeight(tr, RayKind::Refraction, w, childPath, depth - 1, counts, rec, recId)) {
                ++counts.refraction;
                int childId = rec ? rec->beginRay(recId, RayKind::Refraction, tr, w, depth - 1) : -1;
                result += w * trace(tr, childCone, depth - 1, counts, rec, childId, after, childPath);
            }
        }
    } else {
        reflWeight = mat.isMirror() ? mat.reflective : Vec3(1.f);  // total internal reflection
    }
    if (maxComponent(reflWeight) > 0.f) {
        Vec3 r = reflect(d, n);
        Vec3 m = n;
        if (dot(r, ngIn) <= 0.f) {
            r = reflect(d, ngIn);
            m = ngIn;
        }
        Ray refl = spawnRay(sh, r);
        const Vec3 childPath = weighed ? pathWeight * reflWeight : pathWeight;
        if (!weighed || !cutByWeight(refl, RayKind::Reflection, reflWeight, childPath, depth - 1, counts, rec, recId)) {
            ++counts.reflection;
            EyeFrame mirrored;
            const RayCone reflCone = reflectedCone(cone, coneWidth, m, mirrored);
            int childId = rec ? rec->beginRay(recId, RayKind::Reflection, refl, reflWeight, depth - 1) : -1;
            result += reflWeight * trace(refl, reflCone, depth - 1, counts, rec, childId, media, childPath);
        }
    }
    return result;
}

Ray Tracer::primaryRay(int x, int y) const {
    Ray r;
    sampleRay(x, y, 0, 1, r);
    return r;
}

Vec2 Tracer::samplePosition(int k, int n) {
    if (n <= 1) return {0.5f, 0.5f};
    uint32_t b = uint32_t(k);
    b = (b << 16) | (b >> 16);
    b = ((b & 0x00ff00ffu) << 8) | ((b & 0xff00ff00u) >> 8);
    b = ((b & 0x0f0f0f0fu) << 4) | ((b & 0xf0f0f0f0u) >> 4);
    b = ((b & 0x33333333u) << 2) | ((b & 0xccccccccu) >> 2);
    b = ((b & 0x55555555u) << 1) | ((b & 0xaaaaaaaau) >> 1);
    return {(float(k) + 0.5f) / float(n), float(b) * (1.f / 4294967296.f)};
}

void Tracer::sampleRay(int x, int y, int k, int n, Ray& ray) const {
    const Vec2 sp = samplePosition(k, n);
    ray.origin = m_camera.eye();
    ray.dir = m_camera.direction(float(x) + sp.x, float(y) + sp.y);
    ray.tnear = 0;
    ray.tfar = Ray().tfar;
}

void Tracer::primaryPacket(int y, int j0, Ray* rays, Hit* hits, bool* found, int& count) const {
    const int n = m_settings.spp;
    count = std::min(Accelerator::kPacket, m_settings.width * n - j0);
    for (int i = 0; i < count; ++i) {
        const int j = j0 + i;  // no division in the common one-sample case
        if (n == 1)
            sampleRay(j, y, 0, 1, rays[i]);
        else
            sampleRay(j / n, y, j % n, n, rays[i]);
    }
    if (m_filtered)
        m_accel.intersectPacketFiltered(rays, hits, found, count,
                                        HitQuery{&m_filter, 0.f, m_camera.pixelSpread() / std::sqrt(float(n)), true});
    else
        m_accel.intersectPacket(rays, hits, found, count);
}

void Tracer::traceSpan(int x0, int x1, int y, Vec3* out, RayCounts& counts) const {
    if (m_settings.aa == AaMode::Adaptive) {
        adaptiveSpan(*this, x0, x1, y, y + 1, out, 0, counts);
        return;
    }
    const int n = m_settings.spp;
    constexpr int P = Accelerator::kPacket;
    const RayCone cone{0.f, m_camera.pixelSpread() / std::sqrt(float(n))};
    Ray rays[P];
    Hit hits[P];
    bool found[P];
    Vec3 sum(0.f);
    // Sample j = x * spp + k of the row; packets start at multiples of P,
    // whatever the span, so a pixel's packet never depends on the tiling.
    const int jBegin = x0 * n, jEnd = x1 * n;
    for (int p0 = jBegin - jBegin % P; p0 < jEnd; p0 += P) {
        int count = 0;
        primaryPacket(y, p0, rays, hits, found, count);
        const int iBegin = std::max(0, jBegin - p0), iEnd = std::min(count, jEnd - p0);
        counts.primary += uint64_t(iEnd - iBegin);
        Vec3 colors[P];
        shadePrimaryPacket(rays, hits, found, iBegin, iEnd, cone, colors, counts);
        if (n == 1) {  // one sample a pixel: no divisions
            for (int i = iBegin; i < iEnd; ++i) out[p0 + i - x0] = colors[i];
            continue;
        }
        for (int i = iBegin; i < iEnd; ++i) {
            const int j = p0 + i;
            const int k = j % n;
            if (k == 0) sum = Vec3(0.f);
            sum += colors[i];
            if (k == n - 1) out[j / n - x0] = sum * (1.f / float(n));  // summed in sample order
        }
    }
}

Vec3 Tracer::tracePixel(int x, int y, RayCounts& counts, TraceRecorder* rec) const {
    if (m_settings.aa == AaMode::Adaptive) return adaptivePixel(*this, x, y, counts, rec);
    const int n = m_settings.spp;
    // Each sample's cone covers its share of the pixel.
    RayCone cone{0.f, m_camera.pixelSpread() / std::sqrt(float(n))};
    Vec3 sum(0.f);
    for (int k = 0; k < n; ++k) {
        // The primary hit from the sample's packet, exactly as traceSpan has it.
        constexpr int P = Accelerator::kPacket;
        Ray rays[P];
        Hit hits[P];
        bool found[P];
        int count = 0;
        const int j = x * n + k;
        primaryPacket(y, j - j % P, rays, hits, found, count);
        const Ray& ray = rays[j % P];
        ++counts.primary;
        int id = rec ? rec->beginRay(-1, RayKind::Primary, ray, Vec3(1.f / float(n)), m_settings.depth) : -1;
        sum += shade(ray, found[j % P], hits[j % P], cone, m_settings.depth, counts, rec, id, MediumStack(), Vec3(1.f),
                     RayPass{true, 0, 0.f});
    }
    return n == 1 ? sum : sum * (1.f / float(n));
}

void Tracer::shadePrimaryPacket(const Ray* rays, const Hit* hits, const bool* found, int iBegin, int iEnd,
                                const RayCone& cone, Vec3* colors, RayCounts& counts) const {
    constexpr int P = Accelerator::kPacket;
    const size_t lights = m_scene.lights.size();
    // Shadow rays are answered ahead only where shadowTransmission is one
    // occlusion query; each light's rays from the packet's hits go together
    // (neighbouring pixels' rays to one light are coherent).
    // With --shadow-through-alpha transmit a blocked answer is not the whole
    // answer: those lanes' rays are walked by shadowTransmission (state 4),
    // and an unblocked one is exact, as in shadowTransmission. Tinted glass
    // shadows walk every segment.
    const bool ahead = lights <= kPreLights && !m_tintedGlassShadows && !m_vertexLighting && !m_glViewer;
    bool anyHit = false;
    for (int i = iBegin; i < iEnd; ++i) anyHit |= found[i];
    if (!anyHit) {  // the sky: nothing to set up
        for (int i = iBegin; i < iEnd; ++i) colors[i] = m_scene.background;
        return;
    }
    // Left unset: surfaceHitInto writes every field of the lanes that are read.
    union Records {
        SurfaceHit at[P];
        Records() {}
    } records;
    SurfaceHit* sh = records.at;
    // Constructed lane by lane: the array's zero fill (a rep stos of 2 kB) cost more than the lanes' few fields.
    union Ahead {
        PreLit at[P];
        Ahead() {}
    } ahead8;
    PreLit* pre = ahead8.at;
    // The lit hits' whole lighting on the packet's lanes, where that is shadeLight's
    // for every light: the exact culling rules on, no threshold (lanes.h).
    const bool laned = ahead && m_settings.cullExact && m_settings.cullSpotCone && m_settings.cullBackFacing &&
                       !(m_settings.cullThreshold > 0.f) && !lightingMutated();
    bool anyLit = false;
    for (int i = iBegin; i < iEnd; ++i) {
        new (&pre[i]) PreLit;
        if (!found[i]) continue;
        surfaceHitInto(rays[i], hits[i], sh[i]);
        sh[i].coneSpread = cone.spread;
        const Material& mat = *sh[i].material;
        if (!ahead || !mat.lighting || sh[i].wide) continue;
        // What shadeLocalImpl computes before its lights.
        pre[i].n = lightingNormal(sh[i], litFromBack(sh[i], mat));
        if (!laned) pre[i].origins.emplace(sh[i].point, sh[i].ng);  // the lanes make their own
        pre[i].lit = anyLit = true;
    }
    const HitQuery query{&m_filter, 0.f, 0.f, false};  // as shadowTransmission's
    if (laned && anyLit) {
        shadeLitLanes(rays, sh, pre, iBegin, iEnd, query, counts);
        anyLit = false;  // nothing left for the loop below
    }
    for (size_t li = 0; li < lights && anyLit; ++li) {
        // What shadeLight computes up to the shadow ray, for each hit.
        const Light& light = m_scene.lights[li];
        // Only the active lanes are written and read (Accelerator::occludedPacket).
        union Slots {
            Ray at[P];
            Slots() {}
        } slots;
        Ray* shadow = slots.at;
        bool active[P] = {}, any = false;
        for (int i = iBegin; i < iEnd; ++i) {
            if (!pre[i].lit) continue;
            const Material& mat = *sh[i].material;
            if (!(mat.lightMask & (1u << light.lightNum))) continue;
            const Vec3 n = pre[i].n;
            const LightGeometry g = lightGeometry(light, sh[i].point.p, n);
            pre[i].set(li, g);
            const float k = g.att * g.spot;
            if (k == 0.f || dot(n, g.l) <= 0.f) continue;
            if (m_settings.cullThreshold > 0.f) {
                const MaterialSide side =
                    applyColorMode(litFromBack(sh[i], mat) ? mat.back : mat.front, mat.colorMode, sh[i].color);
                if (belowThreshold(light, side, g, k, m_settings.cullThreshold)) continue;
            }
            shadowRayInto(light, *pre[i].origins, g.l, shadow[i]);
            active[i] = any = true;
            pre[i].state[li] = 2;
        }
        if (!any) continue;
        bool blocked[P] = {};
        m_accel.occludedPacket(shadow, active, blocked, P, m_filtered ? &query : nullptr);
        for (int i = iBegin; i < iEnd; ++i)
            if (active[i] && blocked[i]) pre[i].state[li] = m_transmitBlend ? 4 : 3;
    }
    for (int i = iBegin; i < iEnd; ++i)
        colors[i] = found[i] ? shadeSurface(rays[i], sh[i], cone, m_settings.depth, counts, nullptr, -1, MediumStack(),
                                            Vec3(1.f), RayPass{true, 0, 0.f}, ahead ? &pre[i] : nullptr)
                             : m_scene.background;
}

}  // namespace specula

namespace specula {

void Tracer::shadeLitLanes(const Ray* rays, const SurfaceHit* sh, PreLit* pre, int iBegin, int iEnd,
                           const HitQuery& query, RayCounts& counts) const {
    using namespace lanes;
    constexpr int P = Accelerator::kPacket;
    static_assert(P % 4 == 0, "the packet is whole groups of four lanes");
    // The lit hits' inputs as structures of arrays; the other lanes are zeros, masked off
    // (written lane by lane: zero-filling every array first cost a kilobyte of stores a packet).
    alignas(16) float px[P], py[P], pz[P], nx[P], ny[P], nz[P];
    alignas(16) float vx[P], vy[P], vz[P], shin[P];
    alignas(16) float gx[P], gy[P], gz[P], ex[P], ey[P], ez[P];
    alignas(16) float amb[3][P], dif[3][P], spc[3][P], sum[3][P], spec[3][P];
    float alpha[P];
    uint32_t mask[P];
    int litBits = 0;
    for (int i = 0; i < P; ++i) {
        if (i < iBegin || i >= iEnd || !pre[i].lit) {
            px[i] = py[i] = pz[i] = nx[i] = ny[i] = nz[i] = vx[i] = vy[i] = vz[i] = shin[i] = 0.f;
            gx[i] = gy[i] = gz[i] = ex[i] = ey[i] = ez[i] = alpha[i] = 0.f;
            for (int c = 0; c < 3; ++c) amb[c][i] = dif[c][i] = spc[c][i] = sum[c][i] = spec[c][i] = 0.f;
            mask[i] = 0;
            continue;
        }
        const Material& mat = *sh[i].material;
        // What shadeLocalImpl sets up before its lights: applyColorMode's side, read in place.
        const MaterialSide& base = litFromBack(sh[i], mat) ? mat.back : mat.front;
        const ColorModeTakes takes = colorModeTakes(mat.colorMode);
        const Vec4& color = sh[i].color;
        const Vec4& emission = takes.emission ? color : base.emission;
        const Vec4& ambient = takes.ambient ? color : base.ambient;
        const Vec4& diffuse = takes.diffuse ? color : base.diffuse;
        const Vec4& specular = takes.specular ? color : base.specular;
        px[i] = sh[i].point.p.x, py[i] = sh[i].point.p.y, pz[i] = sh[i].point.p.z;
        gx[i] = sh[i].ng.x, gy[i] = sh[i].ng.y, gz[i] = sh[i].ng.z;
        ex[i] = sh[i].point.error.x, ey[i] = sh[i].point.error.y, ez[i] = sh[i].point.error.z;
        nx[i] = pre[i].n.x, ny[i] = pre[i].n.y, nz[i] = pre[i].n.z;
        vx[i] = -rays[i].dir.x, vy[i] = -rays[i].dir.y, vz[i] = -rays[i].dir.z;
        const Vec4 start = emission + mat.globalAmbient * ambient;
        const float a[3] = {ambient.x, ambient.y, ambient.z};
        const float d[3] = {diffuse.x, diffuse.y, diffuse.z};
        const float sp[3] = {specular.x, specular.y, specular.z};
        const float s0[3] = {start.x, start.y, start.z};
        for (int c = 0; c < 3; ++c)
            amb[c][i] = a[c], dif[c][i] = d[c], spc[c][i] = sp[c], sum[c][i] = s0[c], spec[c][i] = 0.f;
        shin[i] = base.shininess;
        alpha[i] = diffuse.w;
        mask[i] = mat.lightMask;
        litBits |= 1 << i;
    }
    for (int g = 0; g < P; g += 4) {  // v = normalize(-viewDir)
        const F4 x = F4::load(vx + g), y = F4::load(vy + g), z = F4::load(vz + g);
        const F4 l = sqrt((x * x + y * y) + z * z);
        const M4 pos = gt(l, F4(0.f));
        select(pos, x / l, x).store(vx + g);
        select(pos, y / l, y).store(vy + g);
        select(pos, z / l, z).store(vz + g);
    }
    // The shadow rays' two origins per hit (OffsetOrigins, both sides made).
    alignas(16) float mx[P], my[P], mz[P], up[3][P], down[3][P];
    for (int g = 0; g < P; g += 4) {
        const F4 x = F4::load(gx + g), y = F4::load(gy + g), z = F4::load(gz + g);
        const F4 len = sqrt((x * x + y * y) + z * z);
        const M4 pos = gt(len, F4(0.f));
        const F4 Mx = select(pos, x / len, F4(0.f)), My = select(pos, y / len, F4(0.f)),
                 Mz = select(pos, z / len, F4(1.f));
        const F4 push = (abs(Mx) * F4::load(ex + g) + abs(My) * F4::load(ey + g)) + abs(Mz) * F4::load(ez + g);
        const F4 off[3] = {Mx * push, My * push, Mz * push};
        const F4 p[3] = {F4::load(px + g), F4::load(py + g), F4::load(pz + g)};
        for (int c = 0; c < 3; ++c) {
            const F4 o = off[c], no = neg(o), zero(0.f);
            nextToward(p[c] + o, gt(o, zero), lt(o, zero)).store(up[c] + g);
            nextToward(p[c] + no, gt(no, zero), lt(no, zero)).store(down[c] + g);
        }
        Mx.store(mx + g), My.store(my + g), Mz.store(mz + g);
    }
    const bool phong = m_settings.specular == SpecularModel::Phong;
    for (size_t li = 0; li < m_scene.lights.size(); ++li) {
        const Light& light = m_scene.lights[li];
        int on = 0;
        for (int i = iBegin; i < iEnd; ++i)
            if ((litBits >> i & 1) && (mask[i] & (1u << light.lightNum))) on |= 1 << i;
        if (!on) continue;
        // lightGeometry, the ambient term and the culling tests of shadeLight.
        alignas(16) float lx[P], ly[P], lz[P], kk[P], nl[P], ox[P], oy[P], oz[P], dx[P], dy[P], dz[P];
        int facing = 0;
        const float la[3] = {light.ambient.x, light.ambient.y, light.ambient.z};
        for (int g = 0; g < P; g += 4) {
            const M4 lane = fromBits(on >> g & 15);
            if (!lane.any()) continue;
            const F4 Nx = F4::load(nx + g), Ny = F4::load(ny + g), Nz = F4::load(nz + g);
            F4 Lx, Ly, Lz, att(1.f), spot(1.f);
            if (light.directional) {
                Lx = F4(light.direction.x), Ly = F4(light.direction.y), Lz = F4(light.direction.z);
            } else {
                const F4 tx = F4(light.position.x) - F4::load(px + g);
                const F4 ty = F4(light.position.y) - F4::load(py + g);
                const F4 tz = F4(light.position.z) - F4::load(pz + g);
                const F4 dist = sqrt((tx * tx + ty * ty) + tz * tz);
                const M4 away = gt(dist, F4(0.f));
                const F4 inv = F4(1.f) / dist;
                Lx = select(away, tx * inv, Nx), Ly = select(away, ty * inv, Ny), Lz = select(away, tz * inv, Nz);
                const F4 denom = (F4(light.constantAttenuation) + F4(light.linearAttenuation) * dist) +
                                 (F4(light.quadraticAttenuation) * dist) * dist;
                att = select(gt(denom, F4(0.f)), F4(1.f) / denom, F4(1.f));
            }
            if (light.isSpot()) {
                const Vec3 sd = light.spotDirection;
                const F4 c = (neg(Lx) * F4(sd.x) + neg(Ly) * F4(sd.y)) + neg(Lz) * F4(sd.z);
                spot = select(lt(c, F4(light.cosSpotCutoff)), F4(0.f), glPow4(maxZero(c), F4(light.spotExponent)));
            }
            const F4 k = att * spot;
            const M4 live = lane & ne(k, F4(0.f));
            counts.culledSpotCone += laneCount(andNot(lane, live).bits());
            for (int c = 0; c < 3; ++c) {
                const F4 S = F4::load(sum[c] + g);
                select(live, S + (F4(la[c]) * F4::load(amb[c] + g)) * k, S).store(sum[c] + g);
            }
            const F4 ndotl = (Nx * Lx + Ny * Ly) + Nz * Lz;
            const M4 faces = live & notLe(ndotl, F4(0.f));
            counts.culledBackFacing += laneCount(andNot(live, faces).bits());
            facing |= faces.bits() << g;
            Lx.store(lx + g), Ly.store(ly + g), Lz.store(lz + g), k.store(kk + g), ndotl.store(nl + g);
            if (!faces.any()) continue;
            // shadowRayInto: the origin on the side the ray leaves, the direction to the light.
            const M4 below = lt((F4::load(mx + g) * Lx + F4::load(my + g) * Ly) + F4::load(mz + g) * Lz, F4(0.f));
            const F4 Ox = select(below, F4::load(down[0] + g), F4::load(up[0] + g));
            const F4 Oy = select(below, F4::load(down[1] + g), F4::load(up[1] + g));
            const F4 Oz = select(below, F4::load(down[2] + g), F4::load(up[2] + g));
            Ox.store(ox + g), Oy.store(oy + g), Oz.store(oz + g);
            if (light.directional) {
                Lx.store(dx + g), Ly.store(dy + g), Lz.store(dz + g);
            } else {
                (F4(light.position.x) - Ox).store(dx + g);
                (F4(light.position.y) - Oy).store(dy + g);
                (F4(light.position.z) - Oz).store(dz + g);
            }
        }
        if (!facing) continue;
        // The shadow rays, from the origins the hits' records made.
        union Slots {
            Ray at[P];
            Slots() {}
        } slots;
        bool active[P] = {}, blocked[P] = {};
        for (int i = iBegin; i < iEnd; ++i)
            if (facing >> i & 1) {
                Ray& r = slots.at[i];
                r.origin = {ox[i], oy[i], oz[i]};
                r.dir = {dx[i], dy[i], dz[i]};
                r.tnear = 0.f;
                r.tfar = light.directional ? kInf : 1.f - 1e-5f;
                active[i] = true;
            }
        counts.shadow += laneCount(facing);
        m_accel.occludedPacket(slots.at, active, blocked, P, m_filtered ? &query : nullptr);
        int lit = facing, passed = 0;
        // A blocked ray's light may pass blended surfaces (--shadow-through-alpha
        // transmit): shadowTransmission walks it, as shadeLight does with state 4.
        alignas(16) float tr[3][P];
        for (int i = iBegin; i < iEnd; ++i) {
            if (!(active[i] && blocked[i])) continue;
            lit &= ~(1 << i);
            if (!m_transmitBlend) continue;
            const Vec3 t = shadowTransmission(slots.at[i], counts, true);
            if (maxComponent(t) <= 0.f) continue;
            tr[0][i] = t.x, tr[1][i] = t.y, tr[2][i] = t.z;
            passed |= 1 << i;
        }
        if (passed) {  // 1 on the free lanes (x * 1 is x: their terms keep their bits)
            for (int i = 0; i < P; ++i)
                if (!(passed >> i & 1)) tr[0][i] = tr[1][i] = tr[2][i] = 1.f;
            lit |= passed;
        }
        if (!lit) continue;
        // The diffuse and specular terms; a walked ray's transmission multiplies
        // them where shadeLight has it, none where the ray was free.
        const float ld[3] = {light.diffuse.x, light.diffuse.y, light.diffuse.z};
        const float ls[3] = {light.specular.x, light.specular.y, light.specular.z};
        for (int g = 0; g < P; g += 4) {
            const M4 lane = fromBits(lit >> g & 15);
            if (!lane.any()) continue;
            const F4 Nx = F4::load(nx + g), Ny = F4::load(ny + g), Nz = F4::load(nz + g);
            const F4 Lx = F4::load(lx + g), Ly = F4::load(ly + g), Lz = F4::load(lz + g);
            const F4 Vx = F4::load(vx + g), Vy = F4::load(vy + g), Vz = F4::load(vz + g);
            const F4 k = F4::load(kk + g), ndotl = F4::load(nl + g);
            const F4 kd = k * ndotl;
            for (int c = 0; c < 3; ++c) {
                const F4 S = F4::load(sum[c] + g);
                F4 term = F4(ld[c]) * F4::load(dif[c] + g);
                if (passed) term = term * F4::load(tr[c] + g);
                select(lane, S + term * kd, S).store(sum[c] + g);
            }
            F4 base;
            if (phong) {  // (R.V), R = N (2 N.L) - L
                const F4 twice = F4(2.f) * ndotl;
                const F4 rx = Nx * twice - Lx, ry = Ny * twice - Ly, rz = Nz * twice - Lz;
                base = (rx * Vx + ry * Vy) + rz * Vz;
            } else {  // (N.H), H = normalize(L + V)
                F4 hx = Lx + Vx, hy = Ly + Vy, hz = Lz + Vz;
                const F4 len = sqrt((hx * hx + hy * hy) + hz * hz);
                const M4 pos = gt(len, F4(0.f));
                hx = select(pos, hx / len, hx), hy = select(pos, hy / len, hy), hz = select(pos, hz / len, hz);
                base = (Nx * hx + Ny * hy) + Nz * hz;
            }
            const F4 ks = k * glPow4(base, F4::load(shin + g));
            for (int c = 0; c < 3; ++c) {
                const F4 S = F4::load(spec[c] + g);
                F4 term = F4(ls[c]) * F4::load(spc[c] + g);
                if (passed) term = term * F4::load(tr[c] + g);
                select(lane, S + term * ks, S).store(spec[c] + g);
            }
        }
    }
    for (int i = iBegin; i < iEnd; ++i) {
        if (!(litBits >> i & 1)) continue;
        PreLit& q = pre[i];
        if (sh[i].material->separateSpecular) {
            q.primary = {sum[0][i], sum[1][i], sum[2][i], alpha[i]};
            q.secondary = {spec[0][i], spec[1][i], spec[2][i], 0.f};
        } else {
            q.primary = {sum[0][i] + spec[0][i], sum[1][i] + spec[1][i], sum[2][i] + spec[2][i], alpha[i]};
        }
        q.toEye = {vx[i], vy[i], vz[i]};
        q.shaded = true;
    }
}

}  // namespace specula
