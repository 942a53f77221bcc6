#include "core/render/view_points.h"

#include <algorithm>
#include <cmath>

#include "core/render/camera.h"
#include "core/render/interaction.h"
#include "core/scene/instancing.h"

namespace specula {

double meanOverViewPoints(const RenderScene& scene, const DrawableRecord& d, int width, int height, uint32_t atMost,
                          uint32_t minStep, const std::function<float(const ViewPoint&)>& diff) {
    const uint32_t count = drawableTriangleCount(scene, d);
    if (count == 0 || width <= 0 || height <= 0) return 0.0;
    // The render's camera, for what lies in the view and how large it looks.
    const PinholeCamera camera(scene.camera, width, height);
    const Vec3 eye = camera.eye(), forward = camera.forward();
    EyeFrame frame;  // the units' eye space, as the tracer's camera rays have it
    camera.viewBasis(frame.right, frame.up, frame.back);
    const float tanX = camera.tanHalfX(), tanY = camera.tanHalfY(), spread = camera.pixelSpread();
    const uint32_t step = std::max({1u, count / std::max(1u, atMost), minStep});
    double sum = 0.0, weight = 0.0;
    HitTriangle tri;
    ViewPoint vp;
    vp.tri = &tri;
    vp.spread = spread;
    vp.frame = &frame;
    vp.eye = &eye;
    for (uint32_t i = 0; i < count; i += step) {
        fetchDrawableTriangle(scene, d, i, tri, vp.prim, vp.instance);
        const Vec3* p = tri.p;
        const Vec3 ng = cross(p[1] - p[0], p[2] - p[0]);
        const float a = 0.5f * length(ng);
        if (!(a > 0.f) || !std::isfinite(a)) continue;
        vp.ng = ng * (0.5f / a);
        // Large triangles vary from end to end: 16 points each.
        for (int k = 0; k < 16; ++k) {
            const int row = k < 10 ? 0 : 1;  // 10 upright sub-triangles, then 6 inverted
            int idx = row ? k - 10 : k, ii = 0, jj = 0;
            for (int r = 0, n4 = row ? 3 : 4; r < n4; ++r) {
                if (idx < n4 - r) {
                    ii = r, jj = idx;
                    break;
                }
                idx -= n4 - r;
            }
            const float off = row ? 2.f / 3.f : 1.f / 3.f;
            vp.bu = (float(ii) + off) / 4.f, vp.bv = (float(jj) + off) / 4.f, vp.bw = 1.f - vp.bu - vp.bv;
            const Vec3 at = p[0] * vp.bw + p[1] * vp.bu + p[2] * vp.bv;
            const Vec3 toward = at - eye;
            const float z = dot(toward, forward);
            if (!(z > 0.f) || std::fabs(dot(toward, frame.right)) > tanX * z ||
                std::fabs(dot(toward, frame.up)) > tanY * z)
                continue;  // outside the view
            const float dist2 = dot(toward, toward);
            vp.dist = std::sqrt(dist2);
            vp.dir = toward * (1.f / vp.dist);
            const double w = double(a) / 16.0 * std::fabs(dot(vp.dir, vp.ng)) / double(dist2);
            if (!(w > 0.0) || !std::isfinite(w)) continue;
            const float dv = diff(vp);
            if (!std::isfinite(dv)) continue;
            sum += w * dv;
            weight += w;
        }
    }
    return weight > 0.0 ? sum / weight : 0.0;
}

SurfaceHit viewPointHit(const ViewPoint& p, const Material& m) {
    SurfaceHit sh;
    sh.prim = p.prim;
    sh.material = &m;
    sh.u = p.bu, sh.v = p.bv;
    sh.ng = p.ng;
    setShadingNormal(sh, barycentric(p.tri->n[0], p.tri->n[1], p.tri->n[2], p.bw, p.bu, p.bv));
    sh.coneSpread = p.spread;
    sh.eye = p.frame;
    return sh;
}

}  // namespace specula
