#include "core/render/mip_difference.h"

#include <algorithm>
#include <cmath>

#include "core/render/gl_lighting_difference.h"
#include "core/render/interaction.h"
#include "core/render/named_drawables.h"
#include "core/render/tex_units.h"
#include "core/render/texture_sampling.h"
#include "core/render/view_points.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

/// The mode samples the texture exactly as its own min filter does.
bool ownFilter(const Texture& t, MipMode mode) {
    switch (mode) {
        case MipMode::Gl:
            return true;
        case MipMode::Off:
            return t.minMip == MipFilter::None;
        case MipMode::Nearest:
            return t.minMip == MipFilter::Nearest && t.maxAnisotropy <= 1.f;
        case MipMode::Trilinear:
            return t.minFilter == Filter::Linear && t.minMip == MipFilter::Linear && t.maxAnisotropy <= 1.f;
        case MipMode::Aniso:
            // GL's taps are the aniso mode's where the texture allows as many.
            return t.minFilter == Filter::Linear && t.minMip == MipFilter::Linear &&
                   t.maxAnisotropy >= float(kMaxAnisotropy);
    }
    return false;
}

/// The first texture of `m` (its one unit's, or in unit order) that `mode`
/// minifies otherwise than its own min filter; null where there is none.
const Texture* imposedTexture(const RenderScene& scene, const Material& m, MipMode mode) {
    auto imposed = [&](int index) -> const Texture* {
        if (index < 0 || size_t(index) >= scene.textures.size()) return nullptr;
        const Texture& t = scene.textures[size_t(index)];
        return ownFilter(t, mode) ? nullptr : &t;
    };
    if (m.unitCount == 0) return imposed(m.texture);
    for (uint32_t k = 0; k < m.unitCount && m.firstUnit + k < scene.texUnits.size(); ++k)
        if (const Texture* t = imposed(scene.texUnits[m.firstUnit + k].texture)) return t;
    return nullptr;
}

}  // namespace

double mipFilterDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                           uint32_t minStep) {
    if (d.material >= scene.materials.size()) return 0.0;
    const Material& m = scene.materials[d.material];
    if (!imposedTexture(scene, m, mode)) return 0.0;
    return meanOverViewPoints(scene, d, width, height, 1024, minStep, [&](const ViewPoint& p) {
        const float coneWidth = p.spread * p.dist;
        if (m.unitCount == 0) {
            const Texture& tex = scene.textures[size_t(m.texture)];
            const Vec2* tc = p.tri->uv;
            const Vec2 uv{tc[0].x * p.bw + tc[1].x * p.bu + tc[2].x * p.bv,
                          tc[0].y * p.bw + tc[1].y * p.bu + tc[2].y * p.bv};
            return largestChannel(
                sampleTextureCoords(scene, tex, p.prim, p.instance, tc, uv, coneWidth, p.dir, mode),
                sampleTextureCoords(scene, tex, p.prim, p.instance, tc, uv, coneWidth, p.dir, MipMode::Gl));
        }
        // Each unit at its own coordinates (texgen, TexMat, cube maps
        // included), as a camera ray meets the point; the largest.
        const SurfaceHit sh = viewPointHit(p, m);
        const UnitRay ray{p.dir, coneWidth, p.spread};
        float diff = 0.f;
        for (uint32_t u = 0; u < m.unitCount; ++u) {
            const TexUnit& tu = scene.texUnits[m.firstUnit + u];
            if (ownFilter(scene.textures[size_t(tu.texture)], mode)) continue;
            diff = std::max(diff, largestChannel(unitTexel(scene, *p.frame, sh, tu, ray, mode),
                                                 unitTexel(scene, *p.frame, sh, tu, ray, MipMode::Gl)));
        }
        return diff;
    });
}

std::vector<std::string> mipFilterWarnings(const RenderScene& scene, MipMode mode, int width, int height) {
    if (mode == MipMode::Gl) return {};
    // The lighting warnings' stride, four times as coarse: each triangle here is 16 points.
    const uint32_t stride = sceneSampleStride(scene) * 4;
    NamedDrawables named;
    for (const DrawableRecord& d : scene.drawables)
        named.add(mipFilterDifference(scene, d, mode, width, height, stride), kMipFilterWarnAbove, d);
    if (!named.count) return {};
    const Texture& tex = *imposedTexture(scene, scene.materials[named.at->material], mode);
    return {"differs from GL (mip-filter): " + std::to_string(named.count) +
            (named.count == 1 ? " drawable's texture is" : " drawables' textures are") + " minified with --mip " +
            toString(mode) + (mode == MipMode::Off ? " (the default)" : "") +
            ", the GL view with each texture's own min filter; they differ by up to " + named.worstFigure() +
            " on average over what the camera sees of them, before the texture environment (at " +
            named.at->pathString() + ", min filter " + minFilterName(tex.minFilter, tex.minMip) +
            (tex.maxAnisotropy > 1.f && tex.minMip != MipFilter::None
                 ? ", anisotropic up to " + std::to_string(anisotropyTaps(tex))
                 : std::string()) +
            "); --mip gl draws them as the GL view does"};
}

}  // namespace specula
