#include "core/tracer.h"

#include "core/texture_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace specula {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

Vec4 clamp01(Vec4 c) {
    auto f = [](float v) { return v < 0.f ? 0.f : (v > 1.f ? 1.f : v); };
    return {f(c.x), f(c.y), f(c.z), f(c.w)};
}

/// GL's lighting exponent: pow with 0^0 = 1 and negative bases clamped.
float glPow(float base, float e) {
    if (e == 0.f) return 1.f;
    return base <= 0.f ? 0.f : std::pow(base, e);
}

/// The geometry colour replaces the material component its ColorMode names.
MaterialSide applyColorMode(MaterialSide s, ColorMode mode, Vec4 c) {
    switch (mode) {
    case ColorMode::Ambient: s.ambient = c; break;
    case ColorMode::Diffuse: s.diffuse = c; break;
    case ColorMode::Specular: s.specular = c; break;
    case ColorMode::Emission: s.emission = c; break;
    case ColorMode::AmbientAndDiffuse: s.ambient = c; s.diffuse = c; break;
    case ColorMode::Off: break;
    }
    return s;
}

/// GL 2.1 texture environment for unit 0 (RGB and RGBA base formats).
Vec4 applyTexEnv(TexEnvMode mode, Vec4 cf, Vec4 ct, Vec4 cc) {
    switch (mode) {
    case TexEnvMode::Modulate: return cf * ct;
    case TexEnvMode::Decal:
        return {cf.x * (1 - ct.w) + ct.x * ct.w, cf.y * (1 - ct.w) + ct.y * ct.w, cf.z * (1 - ct.w) + ct.z * ct.w,
                cf.w};
    case TexEnvMode::Blend:
        return {cf.x * (1 - ct.x) + cc.x * ct.x, cf.y * (1 - ct.y) + cc.y * ct.y, cf.z * (1 - ct.z) + cc.z * ct.z,
                cf.w * ct.w};
    case TexEnvMode::Replace: return ct;
    case TexEnvMode::Add: return clamp01(Vec4{cf.x + ct.x, cf.y + ct.y, cf.z + ct.z, cf.w * ct.w});
    }
    return cf;
}

}  // namespace

Tracer::Tracer(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings)
    : m_scene(scene), m_accel(accel), m_settings(settings),
      m_camera(scene.camera, settings.width, settings.height) {}

SurfaceHit Tracer::surfaceHit(const Ray& ray, const Hit& hit) const {
    SurfaceHit sh;
    sh.prim = hit.prim;
    sh.u = hit.u;
    sh.v = hit.v;
    sh.t = hit.t;
    const auto& tri = m_scene.triangles[hit.prim];
    sh.material = &m_scene.materials[m_scene.triangleMaterial[hit.prim]];
    const Vec3& p0 = m_scene.positions[tri[0]];
    const Vec3& p1 = m_scene.positions[tri[1]];
    const Vec3& p2 = m_scene.positions[tri[2]];
    sh.point = surfacePoint(p0, p1, p2, hit.u, hit.v);
    sh.ng = normalize(cross(p1 - p0, p2 - p0));
    sh.frontFace = dot(sh.ng, ray.dir) < 0.f;
    float w = 1.f - hit.u - hit.v;
    Vec3 n = m_scene.normals[tri[0]] * w + m_scene.normals[tri[1]] * hit.u + m_scene.normals[tri[2]] * hit.v;
    float len = length(n);
    sh.n = (len > 1e-20f && std::isfinite(len)) ? n / len : sh.ng;
    const Vec2& t0 = m_scene.uvs[tri[0]];
    const Vec2& t1 = m_scene.uvs[tri[1]];
    const Vec2& t2 = m_scene.uvs[tri[2]];
    sh.uv = {t0.x * w + t1.x * hit.u + t2.x * hit.v, t0.y * w + t1.y * hit.u + t2.y * hit.v};
    sh.color = m_scene.colors[tri[0]] * w + m_scene.colors[tri[1]] * hit.u + m_scene.colors[tri[2]] * hit.v;
    return sh;
}

Vec3 Tracer::shadeLocal(const SurfaceHit& sh, Vec3 viewDir, float coneWidth, RayCounts& counts,
                        TraceRecorder* rec, int recId) const {
    const Material& mat = *sh.material;
    Vec4 primary, secondary{0, 0, 0, 0};
    LocalTerms terms;
    if (!mat.lighting) {
        primary = sh.color;  // GL_LIGHTING off: the unlit geometry colour
    } else {
        // Two-sided lighting lights back faces with the back material and the
        // flipped normal; one-sided lighting uses the front material and the
        // normal as given, exactly as GL does.
        bool back = mat.twoSided && !sh.frontFace;
        MaterialSide side = applyColorMode(back ? mat.back : mat.front, mat.colorMode, sh.color);
        Vec3 n = back ? -sh.n : sh.n;
        Vec3 ng = sh.ng;
        Vec3 v = normalize(-viewDir);
        Vec4 sum = side.emission + mat.globalAmbient * side.ambient;
        terms.emission = side.emission;
        terms.globalAmbient = mat.globalAmbient * side.ambient;
        Vec4 spec{0, 0, 0, 0};
        for (size_t li = 0; li < m_scene.lights.size(); ++li) {
            const Light& light = m_scene.lights[li];
            LightTerm lt;
            lt.light = int(li);
            // Reports the term to the recorder however the loop body ends.
            struct Report {
                TraceRecorder* rec;
                int id;
                const LightTerm& term;
                ~Report() {
                    if (rec) rec->light(id, term);
                }
            } report{rec, recId, lt};
            if (!(mat.lightMask & (1u << light.lightNum))) continue;
            lt.enabled = true;
            Vec3 l;
            float dist = kInf, att = 1.f;
            if (light.directional) {
                l = light.direction;
            } else {
                Vec3 toLight = light.position - sh.point.p;
                dist = length(toLight);
                l = dist > 0 ? toLight / dist : n;
                float denom = light.constantAttenuation + light.linearAttenuation * dist +
                              light.quadraticAttenuation * dist * dist;
                // All coefficients zero would divide by zero in GL; treat as no attenuation.
                att = denom > 0.f ? 1.f / denom : 1.f;
            }
            float spot = 1.f;
            if (light.isSpot()) {
                float c = dot(-l, light.spotDirection);
                spot = c < light.cosSpotCutoff ? 0.f : glPow(std::fmax(c, 0.f), light.spotExponent);
            }
            float k = att * spot;
            lt.attenuation = att;
            lt.spot = spot;
            if (k == 0.f) continue;
            lt.ambient = (light.ambient * side.ambient) * k;
            sum = sum + lt.ambient;
            float ndotl = dot(n, l);
            lt.nDotL = ndotl;
            if (ndotl <= 0.f) continue;  // GL: no diffuse or specular facing away

            Ray shadow;
            shadow.origin = offsetRayOrigin(sh.point, ng, l);
            if (light.directional) {
                shadow.dir = l;
                shadow.tfar = kInf;
            } else {
                shadow.dir = light.position - shadow.origin;  // t = 1 at the light
                shadow.tfar = 1.f - 1e-5f;
            }
            ++counts.shadow;
            lt.shadowRay = shadow;
            if (m_accel.occluded(shadow)) {
                lt.shadow = LightTerm::Shadow::Blocked;
                continue;  // shadowed: ambient only
            }
            lt.shadow = LightTerm::Shadow::Lit;
            lt.diffuse = (light.diffuse * side.diffuse) * (k * ndotl);
            sum = sum + lt.diffuse;
            float s;
            if (m_settings.specular == SpecularModel::Phong) {
                Vec3 r = n * (2.f * ndotl) - l;
                s = glPow(dot(r, v), side.shininess);
            } else {
                Vec3 h = normalize(l + v);
                s = glPow(dot(n, h), side.shininess);
            }
            lt.specularFactor = s;
            lt.specular = (light.specular * side.specular) * (k * s);
            spec = spec + lt.specular;
        }
        sum.w = side.diffuse.w;
        if (mat.separateSpecular) {
            primary = sum;
            secondary = spec;
        } else {
            primary = sum + spec;
            primary.w = side.diffuse.w;
        }
    }
    primary = clamp01(primary);
    terms.lit = primary;
    if (mat.texture >= 0) {
        TextureLookupInfo info;
        Vec4 texel = sampleTexture(m_scene, sh, coneWidth, normalize(viewDir), m_settings.mip, &info);
        primary = clamp01(applyTexEnv(mat.texEnv, primary, texel, mat.texEnvColor));
        terms.textured = true;
        terms.texel = texel;
        terms.lod = info.lod;
        terms.footprint = info.footprint;
    }
    Vec3 c = primary.xyz();
    if (mat.separateSpecular) c = clamp01(c + secondary.xyz());
    terms.result = c;
    if (rec) rec->local(recId, terms);
    return c;
}

Vec3 Tracer::trace(const Ray& ray, const RayCone& cone, int depth, RayCounts& counts, TraceRecorder* rec,
                   int recId) const {
    Hit hit;
    if (!m_accel.intersect(ray, hit)) {
        if (rec) rec->endRay(recId, m_scene.background);
        return m_scene.background;
    }
    SurfaceHit sh = surfaceHit(ray, hit);
    if (rec) rec->hit(recId, hit, sh);
    float coneWidth = cone.widthAt(hit.t);
    Vec3 color = shadeLocal(sh, ray.dir, coneWidth, counts, rec, recId);
    const Material& mat = *sh.material;
    if (depth > 0 && mat.isMirror()) {
        Vec3 d = normalize(ray.dir);
        // Reflect about the shading normal turned towards the viewer; fall
        // back to the geometric normal if interpolation would send the ray
        // into the surface.
        Vec3 n = dot(sh.n, d) > 0.f ? -sh.n : sh.n;
        Vec3 r = reflect(d, n);
        Vec3 ngv = sh.frontFace ? sh.ng : -sh.ng;
        if (dot(r, ngv) <= 0.f) r = reflect(d, ngv);
        Ray refl;
        refl.origin = offsetRayOrigin(sh.point, sh.ng, r);
        refl.dir = r;
        ++counts.reflection;
        // A flat mirror keeps the cone's spread; its width carries on from the hit.
        RayCone reflCone{coneWidth, cone.spread};
        int childId = rec ? rec->beginRay(recId, RayKind::Reflection, refl, mat.reflective, depth - 1) : -1;
        color += mat.reflective * trace(refl, reflCone, depth - 1, counts, rec, childId);
    }
    if (rec) rec->endRay(recId, color);
    return color;
}

Ray Tracer::primaryRay(int x, int y) const {
    Ray ray;
    ray.origin = m_camera.eye();
    ray.dir = m_camera.direction(float(x) + 0.5f, float(y) + 0.5f);
    return ray;
}

Vec3 Tracer::tracePixel(int x, int y, RayCounts& counts, TraceRecorder* rec) const {
    Ray ray = primaryRay(x, y);
    ++counts.primary;
    RayCone cone{0.f, m_camera.pixelSpread()};
    int id = rec ? rec->beginRay(-1, RayKind::Primary, ray, Vec3(1.f), m_settings.depth) : -1;
    return trace(ray, cone, m_settings.depth, counts, rec, id);
}

}  // namespace specula
