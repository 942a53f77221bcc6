#pragma once
/// The one place that decides where a secondary ray starts: no scattered
/// epsilons, one tested function.
///
/// The hit point is recomputed from the barycentrics, together with a
/// conservative bound on its rounding error that scales with the magnitude
/// of the triangle's vertices (pbrt-v4's approach, Pharr et al. 3.9). The
/// origin is then pushed along the geometric normal, to the side the new ray
/// leaves on, by that bound and rounded away from the surface. Because the
/// bound is relative, the same code holds from 1e-4 to 1e7 scene units and
/// far from the origin, with no scene-size epsilon anywhere.
#include "core/base/vec.h"

namespace specula {

struct SurfacePoint {
    Vec3 p;      // hit point computed from the barycentrics
    Vec3 error;  // per-component absolute error bound of p
};

/// p = (1-u-v) p0 + u p1 + v p2 and its error bound.
SurfacePoint surfacePoint(Vec3 p0, Vec3 p1, Vec3 p2, float u, float v);

/// Origin for a ray leaving the surface at `sp` in direction `dir`;
/// `ng` is the geometric normal (any length, any orientation).
Vec3 offsetRayOrigin(const SurfacePoint& sp, Vec3 ng, Vec3 dir);

/// The two origins offsetRayOrigin gives at one point, one per side of the
/// surface, for all the rays that leave it (a shadow ray per light): each
/// side is made the first time a ray leaves on it, and forDirection(dir) is
/// offsetRayOrigin(sp, ng, dir), bit for bit.
class OffsetOrigins {
public:
    OffsetOrigins(const SurfacePoint& sp, Vec3 ng);
    Vec3 forDirection(Vec3 dir) {
        const bool below = dot(m_n, dir) < 0;
        if (!m_made[below]) {
            m_origin[below] = pushed(below ? -m_offset : m_offset);
            m_made[below] = true;
        }
        return m_origin[below];
    }

private:
    Vec3 pushed(Vec3 offset) const;

    Vec3 m_p;          // the point
    Vec3 m_n;          // the unit normal the side is decided by
    Vec3 m_offset;     // the push along m_n
    Vec3 m_origin[2];  // [0] pushed along m_n, [1] against it
    bool m_made[2] = {false, false};
};

}  // namespace specula
