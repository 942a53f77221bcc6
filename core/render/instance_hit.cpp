// Tracer::surfaceHit for hits on instances (docs/rendering-model.md,
// "Instances"): the same interpolation as the flat path, term for term, over
// the instance's vertices computed as flattening computes them.
#include "core/render/tracer.h"
#include "core/scene/instancing.h"

namespace specula {

SurfaceHit Tracer::instanceSurfaceHit(const Ray& ray, const Hit& hit) const {
    SurfaceHit sh;
    sh.prim = hit.prim;
    sh.instance = hit.instance;
    sh.u = hit.u;
    sh.v = hit.v;
    sh.t = hit.t;
    HitTriangle tri;
    fetchInstanceTriangle(m_scene, hit.prim, hit.instance, tri);
    sh.material = &m_scene.materials[m_scene.instances[hit.instance].material];
    const Vec3& p0 = tri.p[0];
    const Vec3& p1 = tri.p[1];
    const Vec3& p2 = tri.p[2];
    sh.point = surfacePoint(p0, p1, p2, hit.u, hit.v);
    sh.ng = normalizeByReciprocal(cross(p1 - p0, p2 - p0));
    sh.frontFace = dot(sh.ng, ray.dir) < 0.f;
    float w = 1.f - hit.u - hit.v;
    Vec3 n = tri.n[0] * w + tri.n[1] * hit.u + tri.n[2] * hit.v;
    float len = length(n);
    sh.n = (len > 1e-20f && std::isfinite(len)) ? n * (1.f / len) : sh.ng;
    const Vec2& t0 = tri.uv[0];
    const Vec2& t1 = tri.uv[1];
    const Vec2& t2 = tri.uv[2];
    sh.uv = {t0.x * w + t1.x * hit.u + t2.x * hit.v, t0.y * w + t1.y * hit.u + t2.y * hit.v};
    sh.color = tri.c[0] * w + tri.c[1] * hit.u + tri.c[2] * hit.v;
    return sh;
}

}  // namespace specula
