#pragma once
/// GL's per-fragment operations beyond lighting and texturing, as the tracer
/// applies them at a hit (docs/rendering-model.md, "Transparency", "Alpha test",
/// "Culling and flat shading", "Fog"): the fragment's alpha, the alpha test
/// and face culling (as the accelerator's hit filter), fog, and blending
/// with the colour behind the surface.
#include <cstdint>

#include "core/accel/accelerator.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula {

class Tracer;
struct SurfaceHit;

/// Blended surfaces one ray passes through before what lies behind counts
/// as the background. A pass spends no bounce depth.
constexpr int kMaxBlendLayers = 64;

/// How a ray came to be, for the fragment state: camera rays (primary and
/// their passes behind blended surfaces) are culled and fogged by eye-space
/// depth; other rays are fogged by the length of their straight segment.
struct RayPass {
    bool camera = false;
    int layer = 0;        // blended surfaces passed so far
    float travelled = 0;  // segment length before this ray's origin (passes behind blended surfaces)
};

/// The fragment's alpha at a hit, as GL computes it before the alpha test
/// and blending: the diffuse alpha of the lit material side (or the
/// geometry colour's alpha where ColorMaterial or unlit geometry supplies
/// it), then the texture environment with the texel's alpha. The one place
/// the tracer reads a fragment's alpha. A material with texture units
/// (texgen, several units, combiners) takes the alpha after all its units,
/// in the eye frame `eye`, its view-dependent texgen per vertex from
/// `vertexEye` where set (UnitRay::vertexEye).
struct EyeFrame;
float fragmentAlpha(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mip,
                    const EyeFrame* eye = nullptr, const Vec3* vertexEye = nullptr);

/// GL_CULL_FACE at a hit: whether the face the ray sees is culled.
/// `ngTowardsRay`: the ray arrives on the side Ng points to (CCW front).
bool faceCulled(const Material& m, bool ngTowardsRay);

/// GL's fog factor f (1: no fog) at fog coordinate z, clamped to [0, 1].
float fogFactor(const FogState& fog, float z);

/// GL's blend of source colour `src` with alpha `srcAlpha` over the
/// destination `dst` (both clamped to [0, 1] as a fixed-point frame buffer
/// holds them), whose alpha is 1: the frame buffer has no alpha channel.
Vec3 blendColors(const BlendState& b, Vec3 src, float srcAlpha, Vec3 dst);

/// The accelerator's hit filter for the tracer's scene: face culling for
/// camera rays, then the alpha test.
class FragmentFilter final : public HitFilter {
public:
    explicit FragmentFilter(const Tracer& tracer) : m_tracer(tracer) {}
    bool accept(const Ray& ray, const Hit& candidate, const HitQuery& query) const override;

private:
    const Tracer& m_tracer;
};

}  // namespace specula
