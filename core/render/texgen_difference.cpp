#include "core/render/texgen_difference.h"

#include <algorithm>
#include <cmath>

#include "core/render/gl_lighting_difference.h"
#include "core/render/interaction.h"
#include "core/render/named_drawables.h"
#include "core/render/tex_units.h"
#include "core/render/view_points.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

bool hasViewDependentUnit(const RenderScene& scene, const Material& m) {
    for (uint32_t k = 0; k < m.unitCount && m.firstUnit + k < scene.texUnits.size(); ++k)
        if (scene.texUnits[m.firstUnit + k].viewDependent()) return true;
    return false;
}

}  // namespace

double texgenDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                        uint32_t minStep) {
    if (d.material >= scene.materials.size()) return 0.0;
    const Material& m = scene.materials[d.material];
    if (!hasViewDependentUnit(scene, m)) return 0.0;
    return meanOverViewPoints(scene, d, width, height, 1024, minStep, [&](const ViewPoint& p) {
        const SurfaceHit sh = viewPointHit(p, m);
        const UnitRay perHit{p.dir, p.spread * p.dist, p.spread};
        UnitRay perVertex = perHit;
        perVertex.vertexEye = p.eye;
        float diff = 0.f;
        for (uint32_t k = 0; k < m.unitCount; ++k) {
            const TexUnit& tu = scene.texUnits[m.firstUnit + k];
            if (!tu.viewDependent()) continue;
            diff = std::max(diff, largestChannel(unitTexel(scene, *p.frame, sh, tu, perHit, mode),
                                                 unitTexel(scene, *p.frame, sh, tu, perVertex, mode)));
        }
        return diff;
    });
}

std::vector<std::string> texgenWarnings(const RenderScene& scene, TexgenAt at, MipMode mode, int width, int height) {
    if (at == TexgenAt::Vertex || !scene.features.texGen) return {};
    // The mip-filter warning's stride: each triangle here is 16 points too.
    const uint32_t stride = sceneSampleStride(scene) * 4;
    NamedDrawables named;
    for (const DrawableRecord& d : scene.drawables)
        named.add(texgenDifference(scene, d, mode, width, height, stride), kTexgenWarnAbove, d);
    if (!named.count) return {};
    return {"differs from GL (texgen-per-hit): " + std::to_string(named.count) +
            (named.count == 1 ? " drawable's" : " drawables'") +
            " view-dependent texgen (sphere, reflection or normal maps) is evaluated at every hit with --texgen hit "
            "(the default), the GL view at the vertices with the coordinates interpolated; they differ by up to " +
            named.worstFigure() + " on average over what the camera sees of them, before the texture environment (at " +
            named.at->pathString() + "); --texgen vertex draws them as the GL view does"};
}

}  // namespace specula
