// Tracer::surfaceHitInto for hits on instances (docs/rendering-model.md,
// "Instances"): the flat path's interpolation (core/render/interaction.h)
// over the instance's vertices, computed as flattening computes them.
#include "core/render/tracer.h"
#include "core/scene/instancing.h"

namespace specula {

void Tracer::instanceSurfaceHitInto(const Ray& ray, const Hit& hit, SurfaceHit& sh) const {
    HitTriangle tri;
    fetchInstanceTriangle(m_scene, hit.prim, hit.instance, tri);
    sh.material = &m_scene.materials[m_scene.instances[hit.instance].material];
    setHitGeometry(sh, ray.dir, tri.p[0], tri.p[1], tri.p[2]);
    const float w = 1.f - hit.u - hit.v;
    setShadingNormal(sh, barycentric(tri.n[0], tri.n[1], tri.n[2], w, hit.u, hit.v));
    if (m_scaledNormals) sh.normalScale = glNormalScale(tri.n[0], tri.n[1], tri.n[2], w, hit.u, hit.v);
    sh.uv = barycentric(tri.uv[0], tri.uv[1], tri.uv[2], w, hit.u, hit.v);
    sh.color = barycentric(tri.c[0], tri.c[1], tri.c[2], w, hit.u, hit.v);
}

}  // namespace specula
