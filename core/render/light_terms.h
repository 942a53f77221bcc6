#pragma once
/// The parts of GL's lighting equation (docs/rendering-model.md, section 3)
/// that more than the tracer evaluates: the power rule, where a light is seen
/// from a point, and the specular factor. The tracer lights hits with them;
/// the per-pixel-lighting warning (gl_lighting_difference.h) lights centroids and
/// vertices with the same code.
#include <cmath>

#include "core/base/mutant.h"
#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// GL's lighting exponent: pow with 0^0 = 1 and negative bases clamped.
/// Whole exponents up to 128 (GL's range; shininess is almost always one)
/// by repeated squaring: at most 2 log2(e) roundings, a few ulp, against
/// the ~20 ns of powf in every lit hit's specular term.
inline float glPow(float base, float e) {
    if (e == 0.f && !(SPECULA_MUTANT("light-zero-pow-zero") && base <= 0.f)) return 1.f;
    if (base <= 0.f) return 0.f;
    if (e > 0.f && e <= 128.f && e == float(int(e))) {
        unsigned k = unsigned(e);
        float result = 1.f, b = base;
        for (;;) {
            if (k & 1u) result *= b;
            k >>= 1;
            if (!k) return result;
            b *= b;
        }
    }
    return std::pow(base, e);
}

/// GL_LIGHTi is on for the material (a light number outside the mask lights nothing).
inline bool lightEnabled(const Material& m, const Light& l) {
    return l.lightNum >= 0 && l.lightNum < 32 && ((m.lightMask >> l.lightNum) & 1u);
}

/// Where a light is, seen from point p with normal n: the unit direction
/// towards it, and GL's attenuation and spot factors.
struct LightGeometry {
    Vec3 l;
    float att = 1.f, spot = 1.f;
};

inline LightGeometry lightGeometry(const Light& light, Vec3 p, Vec3 n) {
    LightGeometry g;
    if (light.directional) {
        g.l = light.direction;
    } else {
        Vec3 toLight = light.position - p;
        float dist = length(toLight);
        g.l = dist > 0 ? toLight * (1.f / dist) : n;
        float denom =
            light.constantAttenuation + light.linearAttenuation * dist + light.quadraticAttenuation * dist * dist;
        // All coefficients zero would divide by zero in GL; treat as no attenuation.
        g.att = denom > 0.f && !SPECULA_MUTANT("light-no-attenuation") ? 1.f / denom : 1.f;
    }
    if (light.isSpot()) {
        float c = dot(-g.l, light.spotDirection);
        g.spot = c < light.cosSpotCutoff
                     ? 0.f
                     : glPow(std::fmax(c, 0.f), SPECULA_MUTANT("spot-no-exponent") ? 0.f : light.spotExponent);
    }
    return g;
}

/// GL's specular factor: (R.V)^s (Phong) or (N.H)^s (Blinn), 0^0 = 1.
inline float specularFactor(SpecularModel model, Vec3 n, Vec3 l, Vec3 v, float ndotl, float shininess) {
    if (model == SpecularModel::Phong) {
        Vec3 r = n * (2.f * ndotl) - l;
        return glPow(dot(r, v), shininess);
    }
    Vec3 h = normalize(l + v);
    return glPow(dot(n, h), shininess);
}

}  // namespace specula
