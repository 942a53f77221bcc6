#include "core/texture_sampling.h"

#include "core/tracer.h"

namespace specula {

Vec4 sampleTexture(const RenderScene& scene, const SurfaceHit& sh, float coneWidth, Vec3 rayDir, MipMode mode,
                   TextureLookupInfo* info) {
    const Texture& tex = scene.textures[size_t(sh.material->texture)];
    if (info) {
        info->lod = 0;
        info->footprint = coneWidth;
    }
    (void)rayDir;
    (void)mode;
    return tex.sampleLevel(0, sh.uv, tex.magFilter);
}

}  // namespace specula
