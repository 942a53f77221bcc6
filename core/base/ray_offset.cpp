#include "core/base/ray_offset.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/base/mutant.h"

namespace specula {

namespace {
// Bound on the relative error of the barycentric sum: gamma(7) in pbrt's
// notation is about 7 * 2^-24; twice that leaves margin for the
// intersector's own rounding when it re-tests the triangle.
constexpr float kRelErr = 16.f * std::numeric_limits<float>::epsilon() * 0.5f;

Vec3 absVec(Vec3 a) {
    return {std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)};
}

/// std::nextafter(v, +-inf) for the finite v an offset origin is, without
/// the library call (this runs for every secondary and shadow ray).
float nextToward(float v, bool up) {
    if (!std::isfinite(v)) return v;
    if (v == 0.f) return up ? std::numeric_limits<float>::denorm_min() : -std::numeric_limits<float>::denorm_min();
    uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    // Away from zero: one more ulp of magnitude; towards it: one less.
    if ((v > 0.f) == up)
        ++b;
    else
        --b;
    std::memcpy(&v, &b, sizeof v);
    return v;
}
}  // namespace

SurfacePoint surfacePoint(Vec3 p0, Vec3 p1, Vec3 p2, float u, float v) {
    float w = 1.f - u - v;
    SurfacePoint sp;
    sp.p = p0 * w + p1 * u + p2 * v;
    // The bound is made isotropic (the largest component's bound on every
    // axis): the intersector's own rounding in the plane distance depends on
    // all coordinates, so an axis-aligned plane whose coordinate happens to
    // be exact still needs a push of the size of the others.
    Vec3 sum = absVec(p0 * w) + absVec(p1 * u) + absVec(p2 * v);
    sp.error = Vec3(maxComponent(sum) * kRelErr);
    return sp;
}

OffsetOrigins::OffsetOrigins(const SurfacePoint& sp, Vec3 ng) : m_p(sp.p) {
    float len = length(ng);
    m_n = len > 0 ? ng / len : Vec3(0, 0, 1);
    m_offset = m_n * dot(absVec(m_n), sp.error) * (SPECULA_MUTANT("offset-none") ? 0.f : 1.f);
}

Vec3 OffsetOrigins::pushed(Vec3 offset) const {
    Vec3 po = m_p + offset;
    // Round away from the surface so the offset survives the addition.
    for (int i = 0; i < 3; ++i) {
        if (offset[i] > 0)
            po[i] = nextToward(po[i], true);
        else if (offset[i] < 0)
            po[i] = nextToward(po[i], false);
    }
    return po;
}

Vec3 offsetRayOrigin(const SurfacePoint& sp, Vec3 ng, Vec3 dir) {
    return OffsetOrigins(sp, ng).forDirection(dir);
}

}  // namespace specula
