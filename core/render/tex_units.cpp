#include "core/render/tex_units.h"

#include <algorithm>
#include <cmath>

#include "core/base/mutant.h"
#include "core/render/interaction.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

Vec4 clamp01(Vec4 c) {
    return {clamp01(c.xyz()), c.w < 0.f ? 0.f : (c.w > 1.f ? 1.f : c.w)};
}

/// (s, t) on cube face `face` for direction r, by GL 2.1 table 3.21.
Vec2 faceCoords(Vec3 r, int face) {
    float sc = 0, tc = 0, ma = 1;
    switch (face) {
        case 0:
            sc = -r.z, tc = -r.y, ma = r.x;
            break;
        case 1:
            sc = r.z, tc = -r.y, ma = r.x;
            break;
        case 2:
            sc = r.x, tc = r.z, ma = r.y;
            break;
        case 3:
            sc = r.x, tc = -r.z, ma = r.y;
            break;
        case 4:
            sc = r.x, tc = -r.y, ma = r.z;
            break;
        default:
            sc = -r.x, tc = -r.y, ma = r.z;
            break;
    }
    const float a = std::fabs(ma);
    if (!(a > 0.f)) return {0.5f, 0.5f};
    return {0.5f * (sc / a + 1.f), 0.5f * (tc / a + 1.f)};
}

Vec4 mulRow(Vec4 c, const float* M) {
    return {c.x * M[0] + c.y * M[4] + c.z * M[8] + c.w * M[12], c.x * M[1] + c.y * M[5] + c.z * M[9] + c.w * M[13],
            c.x * M[2] + c.y * M[6] + c.z * M[10] + c.w * M[14], c.x * M[3] + c.y * M[7] + c.z * M[11] + c.w * M[15]};
}

Vec2 project(Vec4 c) {
    return c.w != 0.f ? Vec2{c.x / c.w, c.y / c.w} : Vec2{c.x, c.y};
}

/// Two unit vectors perpendicular to unit d and to each other.
void perpendiculars(Vec3 d, Vec3& a, Vec3& b) {
    const Vec3 other = std::fabs(d.x) < 0.9f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    a = normalize(cross(d, other));
    b = cross(d, a);
}

/// The generated coordinates of a view-dependent unit for eye-space
/// reflection vector r and normal n, the rest from `base`; then its TexMat.
Vec4 generate(const TexUnit& tu, Vec4 base, Vec3 r, Vec3 n) {
    float c[4] = {base.x, base.y, base.z, base.w};
    Vec2 sphere{0, 0};
    bool sphereDone = false;
    for (int i = 0; i < 4; ++i) {
        switch (tu.source[i]) {
            case TexCoordSource::SphereMap: {
                if (!sphereDone) {
                    const float m = 2.f * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1.f) * (r.z + 1.f));
                    sphere = m > 0.f ? Vec2{r.x / m + 0.5f, r.y / m + 0.5f} : Vec2{0.5f, 0.5f};
                    sphereDone = true;
                }
                c[i] = i == 0 ? sphere.x : sphere.y;
                break;
            }
            case TexCoordSource::ReflectionMap:
                c[i] = i == 0 ? r.x : i == 1 ? r.y : r.z;
                break;
            case TexCoordSource::NormalMap:
                c[i] = i == 0 ? n.x : i == 1 ? n.y : n.z;
                break;
            default:
                break;
        }
    }
    Vec4 out{c[0], c[1], c[2], c[3]};
    return tu.hasTexMat ? mulRow(out, tu.texMat) : out;
}

/// How fast the shading normal turns across the triangle (radians per
/// world unit): the largest change of the vertex normals along an edge.
float curvature(const RenderScene& scene, uint32_t prim) {
    const auto& tri = scene.triangles[prim];
    float k = 0.f;
    for (int e = 0; e < 3; ++e) {
        const uint32_t i = tri[e], j = tri[(e + 1) % 3];
        const float dp = length(scene.positions[i] - scene.positions[j]);
        const float dn = length(scene.normals[i] - scene.normals[j]);
        if (dp > 0.f && std::isfinite(dn)) k = std::max(k, dn / dp);
    }
    return k;
}

/// One unit's texel at the hit.
Vec4 lookup(const RenderScene& scene, const EyeFrame& eye, const SurfaceHit& sh, const TexUnit& tu, const UnitRay& ray,
            MipMode mode, TextureLookupInfo* info) {
    const auto& tri = scene.triangles[sh.prim];
    const auto& arr = scene.texCoords[tu.unit];
    const float w = 1.f - sh.u - sh.v;
    Vec4 c0 = arr[tri[0]], c1 = arr[tri[1]], c2 = arr[tri[2]];
    bool viewDependent = tu.viewDependent();
    if (viewDependent && ray.vertexEye) {
        // GL's vertex stage: each vertex's coordinates from its own eye-space
        // direction and its normal at the length GL transforms it to (unit
        // only under GL_NORMALIZE or where the transform keeps it so: the
        // stored normal's, docs/rendering-model.md, "Normal lengths"); then
        // they are linear across the triangle, and are read as the linear
        // modes are (the one-unit path's footprint, or the cube map's
        // per-vertex directions). A NaN normal takes the hit's.
        Vec4* cs[3] = {&c0, &c1, &c2};
        for (int k = 0; k < 3; ++k) {
            const Vec3 u = normalize(eye.toEye(scene.positions[tri[k]] - *ray.vertexEye));
            Vec3 n = eye.toEye(scene.normals[tri[k]]);
            if (!isFinite(n)) n = eye.toEye(sh.n);
            *cs[k] = generate(tu, *cs[k], u - n * (2.f * dot(n, u)), n);
        }
        viewDependent = false;
    }
    const Vec4 c = c0 * w + c1 * sh.u + c2 * sh.v;
    if (!viewDependent && !tu.cube) {
        // Linear coordinates: the ray-cone footprint against the unit's own
        // per-vertex coordinates, exactly as the one-unit path.
        const Vec2 tc[3] = {project(c0), project(c1), project(c2)};
        return sampleTextureCoords(scene, scene.textures[size_t(tu.texture)], sh.prim, kNoInstance, tc, project(c),
                                   ray.coneWidth, ray.dir, mode, info);
    }
    // Directional lookups: the coordinates at the hit, and the angular width
    // of the direction they come from, from the ray cone (docs/rendering-model.md, section 6).
    Vec4 q = c;
    Vec3 r, n;
    float alphaR = 0.f, alphaN = 0.f;
    if (viewDependent) {
        const Vec3 u = eye.toEye(ray.dir);
        n = eye.toEye(sh.n);
        r = u - n * (2.f * dot(n, u));
        q = generate(tu, c, r, n);
        // A reflected direction turns by the cone's spread plus twice the
        // normal's turn across the footprint; a normal by the latter alone.
        const float turn = curvature(scene, sh.prim) * ray.coneWidth;
        alphaR = ray.coneSpread + 2.f * turn;
        alphaN = turn;
    } else {
        // A cube map read with the vertices' own directions: their turn
        // per world unit times the footprint's width.
        float k = 0.f;
        const Vec4 cs[3] = {c0, c1, c2};
        for (int e = 0; e < 3; ++e) {
            const Vec3 a = normalize(cs[e].xyz()), b = normalize(cs[(e + 1) % 3].xyz());
            const float dp = length(scene.positions[tri[e]] - scene.positions[tri[(e + 1) % 3]]);
            const float ang = std::acos(std::clamp(dot(a, b), -1.f, 1.f));
            if (dp > 0.f && std::isfinite(ang)) k = std::max(k, ang / dp);
        }
        alphaR = k * ray.coneWidth;
    }
    int face = 0;
    Vec2 st;
    if (tu.cube)
        face = cubeFace(q.xyz(), st);
    else
        st = project(q);
    const Texture& tex = scene.textures[size_t(tu.texture) + size_t(face)];
    // The footprint in texels: the lookup position moved by the direction
    // turning through its angular width, across two perpendicular axes.
    Vec3 ra, rb, na, nb;
    const Vec3 dir = viewDependent ? r : normalize(q.xyz());
    perpendiculars(normalize(dir), ra, rb);
    if (viewDependent) perpendiculars(n, na, nb);
    float texels = 0.f;
    for (int k = 0; k < 2; ++k) {
        Vec4 qk;
        if (viewDependent) {
            const Vec3 rk = r + (k == 0 ? ra : rb) * (alphaR * length(r));
            const Vec3 nk = n + (k == 0 ? na : nb) * alphaN;
            qk = generate(tu, c, rk, nk);
        } else {
            const Vec3 d = q.xyz() + (k == 0 ? ra : rb) * (alphaR * length(q.xyz()));
            qk = {d.x, d.y, d.z, q.w};
        }
        const Vec2 sk = tu.cube ? faceCoords(qk.xyz(), face) : project(qk);
        const float dx = (sk.x - st.x) * float(tex.width()), dy = (sk.y - st.y) * float(tex.height());
        if (std::isfinite(dx) && std::isfinite(dy)) texels = std::max(texels, std::sqrt(dx * dx + dy * dy));
    }
    if (info) info->footprint = ray.coneWidth;
    Vec4 t = sampleTextureFootprint(tex, st, texels, mode, info);
    if (info) info->footprint = ray.coneWidth;
    return t;
}

Vec3 rgbArg(const CombineArg& a, Vec4 s) {
    switch (a.operand) {
        case CombineOperand::SrcColor:
            return s.xyz();
        case CombineOperand::OneMinusSrcColor:
            return Vec3(1.f) - s.xyz();
        case CombineOperand::SrcAlpha:
            return Vec3(s.w);
        case CombineOperand::OneMinusSrcAlpha:
            return Vec3(1.f - s.w);
    }
    return s.xyz();
}

float alphaArg(const CombineArg& a, Vec4 s) {
    // Alpha operands are SRC_ALPHA or ONE_MINUS_SRC_ALPHA (the colour
    // operands are errors in GL): read as the alpha they stand beside.
    return a.operand == CombineOperand::OneMinusSrcAlpha || a.operand == CombineOperand::OneMinusSrcColor ? 1.f - s.w
                                                                                                          : s.w;
}

float clamp1(float v) {
    return v < 0.f ? 0.f : (v > 1.f ? 1.f : v);
}

}  // namespace

int cubeFace(Vec3 r, Vec2& st) {
    const float ax = std::fabs(r.x), ay = std::fabs(r.y), az = std::fabs(r.z);
    int face;
    if (ax >= ay && ax >= az)
        face = r.x >= 0.f ? 0 : 1;
    else if (ay >= az)
        face = r.y >= 0.f ? 2 : 3;
    else
        face = r.z >= 0.f ? 4 : 5;
    st = faceCoords(r, face);
    return face;
}

Vec2 sphereMapCoords(Vec3 u, Vec3 n) {
    const Vec3 r = u - n * (2.f * dot(n, u));
    const float m = 2.f * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1.f) * (r.z + 1.f));
    return m > 0.f ? Vec2{r.x / m + 0.5f, r.y / m + 0.5f} : Vec2{0.5f, 0.5f};
}

Vec4 applyCombine(const TexCombine& c, Vec4 primary, Vec4 previous, Vec4 texel, Vec4 constant, const Vec4* texels) {
    auto source = [&](uint8_t s) -> Vec4 {
        switch (s) {
            case uint8_t(CombineSource::Texture):
                return texel;
            case uint8_t(CombineSource::Constant):
                return constant;
            case uint8_t(CombineSource::Primary):
                return primary;
            case uint8_t(CombineSource::Previous):
                return previous;
            default:
                return texels[std::min<int>(s - uint8_t(CombineSource::Texture0), 7)];
        }
    };
    Vec3 a[3];
    float b[3];
    for (int i = 0; i < 3; ++i) {
        a[i] = rgbArg(c.rgbArg[i], source(c.rgbArg[i].source));
        b[i] = alphaArg(c.alphaArg[i], source(c.alphaArg[i].source));
    }
    Vec3 rgb;
    bool dotAlpha = false;
    float dot3 = 0.f;
    switch (c.rgb) {
        case CombineFunc::Replace:
            rgb = a[0];
            break;
        case CombineFunc::Modulate:
            rgb = a[0] * a[1];
            break;
        case CombineFunc::Add:
            rgb = a[0] + a[1];
            break;
        case CombineFunc::AddSigned:
            rgb = a[0] + a[1] - Vec3(0.5f);
            break;
        case CombineFunc::Interpolate:
            rgb = a[0] * a[2] + a[1] * (Vec3(1.f) - a[2]);
            break;
        case CombineFunc::Subtract:
            rgb = a[0] - a[1];
            break;
        case CombineFunc::Dot3Rgb:
        case CombineFunc::Dot3Rgba: {
            const Vec3 d0 = a[0] - Vec3(0.5f), d1 = a[1] - Vec3(0.5f);
            dot3 = 4.f * (d0.x * d1.x + d0.y * d1.y + d0.z * d1.z);
            rgb = Vec3(dot3);
            dotAlpha = c.rgb == CombineFunc::Dot3Rgba;
            break;
        }
    }
    float alpha = 0.f;
    if (dotAlpha) {
        alpha = dot3;  // DOT3_RGBA: COMBINE_ALPHA is ignored
    } else {
        switch (c.alpha) {
            case CombineFunc::Replace:
                alpha = b[0];
                break;
            case CombineFunc::Modulate:
            case CombineFunc::Dot3Rgb:  // not valid for alpha in GL
            case CombineFunc::Dot3Rgba:
                alpha = b[0] * b[1];
                break;
            case CombineFunc::Add:
                alpha = b[0] + b[1];
                break;
            case CombineFunc::AddSigned:
                alpha = b[0] + b[1] - 0.5f;
                break;
            case CombineFunc::Interpolate:
                alpha = b[0] * b[2] + b[1] * (1.f - b[2]);
                break;
            case CombineFunc::Subtract:
                alpha = b[0] - b[1];
                break;
        }
    }
    const float rs = SPECULA_MUTANT("combine-rgb-scale-ignored") ? 1.f : c.rgbScale;
    return {clamp1(rgb.x * rs), clamp1(rgb.y * rs), clamp1(rgb.z * rs), clamp1(alpha * c.alphaScale)};
}

Vec4 unitTexel(const RenderScene& scene, const EyeFrame& eye, const SurfaceHit& sh, const TexUnit& tu,
               const UnitRay& ray, MipMode mode) {
    return lookup(scene, eye, sh, tu, ray, mode, nullptr);
}

Vec4 applyTextureUnits(const RenderScene& scene, const EyeFrame& eye, const SurfaceHit& sh, Vec4 primary,
                       const UnitRay& ray, MipMode mode, TextureLookupInfo* info, Vec4* texel0) {
    const Material& m = *sh.material;
    Vec4 texels[8] = {};
    // Every lookup first: a combiner may read any unit's texel (TEXTUREn).
    for (uint32_t k = 0; k < m.unitCount; ++k) {
        const TexUnit& tu = scene.texUnits[m.firstUnit + k];
        texels[tu.unit] = lookup(scene, eye, sh, tu, ray, mode, k == 0 ? info : nullptr);
        if (k == 0 && texel0) *texel0 = texels[tu.unit];
    }
    Vec4 previous = primary;
    for (uint32_t k = 0; k < m.unitCount; ++k) {
        const TexUnit& tu = scene.texUnits[m.firstUnit + k];
        const Vec4 t = texels[tu.unit];
        if (tu.combine)
            previous = applyCombine(tu.comb, primary, previous, t, tu.envColor, texels);
        else
            previous =
                clamp01(applyTexEnv(tu.env, scene.textures[size_t(tu.texture)].baseFormat, previous, t, tu.envColor));
    }
    return previous;
}

}  // namespace specula
