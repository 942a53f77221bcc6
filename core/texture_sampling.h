#pragma once
/// Texture lookup at a ray hit, with the mip level chosen from the ray's
/// footprint (SPEC.md section 5). The tracer calls only this.
#include "core/scene.h"
#include "core/settings.h"

namespace specula {

struct SurfaceHit;

/// What the lookup reports back (for the inspector and the mip-level AOV).
struct TextureLookupInfo {
    float lod = 0;        // the continuous level of detail used (0 = level 0)
    float footprint = 0;  // world-space width of the ray cone at the hit
};

/// Samples unit 0 of `sh.material` (which must be textured). `coneWidth` is
/// the world-space width of the ray cone at the hit, `rayDir` the unit
/// direction of the ray that hit.
Vec4 sampleTexture(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mode,
                   TextureLookupInfo* info = nullptr);

}  // namespace specula
