#pragma once
/// The Whitted tracer of SPEC.md sections 3, 4 and 6: GL 2.1 local lighting
/// at every hit, one shadow ray per light, mirror bounces up to the depth.
/// Stateless and thread-safe: every worker calls the same const Tracer.
#include "core/accelerator.h"
#include "core/camera.h"
#include "core/ray_offset.h"
#include "core/scene.h"
#include "core/settings.h"

#include <cstdint>

namespace specula {

enum class RayKind { Primary, Shadow, Reflection, Refraction };

struct RayCounts {
    uint64_t primary = 0, shadow = 0, reflection = 0, refraction = 0;
    uint64_t total() const { return primary + shadow + reflection + refraction; }
    RayCounts& operator+=(const RayCounts& o) {
        primary += o.primary;
        shadow += o.shadow;
        reflection += o.reflection;
        refraction += o.refraction;
        return *this;
    }
};

/// Everything shading needs to know about one hit.
struct SurfaceHit {
    uint32_t prim = 0;
    const Material* material = nullptr;
    SurfacePoint point;
    Vec3 ng;        // unit geometric normal, (v1-v0)x(v2-v0) orientation
    Vec3 n;         // unit shading normal (interpolated; Ng where that is degenerate)
    bool frontFace = true;  // the ray arrived on the side Ng points to (GL's CCW front)
    Vec2 uv;
    Vec4 color;     // interpolated geometry colour
    float u = 0, v = 0, t = 0;
};

class Tracer {
public:
    Tracer(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings);

    /// Colour of pixel (x, y), y = 0 the top row. Unclamped sum of the
    /// clamped local terms and the weighted bounces.
    Vec3 tracePixel(int x, int y, RayCounts& counts) const;

    /// Colour seen along `ray`; `depth` bounces remain.
    Vec3 trace(const Ray& ray, int depth, RayCounts& counts) const;

    /// Interprets an accelerator hit: point, normals, uv, colour, material.
    SurfaceHit surfaceHit(const Ray& ray, const Hit& hit) const;

    /// GL 2.1 lighting plus texturing at a hit seen from direction -viewDir,
    /// shadow rays included (SPEC.md 3-5); clamped to [0,1] like GL.
    Vec3 shadeLocal(const SurfaceHit& sh, Vec3 viewDir, RayCounts& counts) const;

    const PinholeCamera& camera() const { return m_camera; }
    const RenderScene& scene() const { return m_scene; }

private:
    const RenderScene& m_scene;
    const Accelerator& m_accel;
    const RenderSettings& m_settings;
    PinholeCamera m_camera;
};

}  // namespace specula
