#include "core/render/mip_difference.h"

#include <algorithm>
#include <cmath>

#include "core/render/camera.h"
#include "core/render/gl_lighting_difference.h"
#include "core/render/interaction.h"
#include "core/render/named_drawables.h"
#include "core/render/tex_units.h"
#include "core/render/texture_sampling.h"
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
            return t.minMip == MipFilter::Nearest;
        case MipMode::Trilinear:
            return t.minFilter == Filter::Linear && t.minMip == MipFilter::Linear;
        case MipMode::Aniso:
            return false;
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

float largestChannel(Vec4 a, Vec4 b) {
    return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z), std::fabs(a.w - b.w)});
}

}  // namespace

double mipFilterDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                           uint32_t minStep) {
    const uint32_t count = drawableTriangleCount(scene, d);
    if (count == 0 || d.material >= scene.materials.size() || width <= 0 || height <= 0) return 0.0;
    const Material& m = scene.materials[d.material];
    if (!imposedTexture(scene, m, mode)) return 0.0;
    // The render's camera, for what lies in the view and how large it looks.
    const PinholeCamera camera(scene.camera, width, height);
    const Vec3 eye = camera.eye(), forward = camera.forward();
    EyeFrame frame;  // the units' eye space, as the tracer's camera rays have it
    camera.viewBasis(frame.right, frame.up, frame.back);
    const float tanX = camera.tanHalfX(), tanY = camera.tanHalfY(), spread = camera.pixelSpread();
    constexpr uint32_t kAtMost = 1024;
    const uint32_t step = std::max({1u, count / kAtMost, minStep});
    double sum = 0.0, weight = 0.0;
    HitTriangle tri;
    uint32_t prim = 0, instance = 0;
    for (uint32_t i = 0; i < count; i += step) {
        fetchDrawableTriangle(scene, d, i, tri, prim, instance);
        const Vec3* p = tri.p;
        const Vec2* tc = tri.uv;
        const Vec3 ng = cross(p[1] - p[0], p[2] - p[0]);
        const float a = 0.5f * length(ng);
        if (!(a > 0.f) || !std::isfinite(a)) continue;
        const Vec3 n = ng * (0.5f / a);
        // The centroids of the triangle's 16 sub-triangles (a 4 x 4 split), each
        // weighted by the solid angle it shows the camera: large triangles
        // vary in minification from end to end.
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
            const float bu = (float(ii) + off) / 4.f, bv = (float(jj) + off) / 4.f, bw = 1.f - bu - bv;
            const Vec3 at = p[0] * bw + p[1] * bu + p[2] * bv;
            const Vec3 toward = at - eye;
            const float z = dot(toward, forward);
            if (!(z > 0.f) || std::fabs(dot(toward, frame.right)) > tanX * z ||
                std::fabs(dot(toward, frame.up)) > tanY * z)
                continue;  // outside the view
            const float dist2 = dot(toward, toward), dist = std::sqrt(dist2);
            const Vec3 dir = toward * (1.f / dist);
            const double w = double(a) / 16.0 * std::fabs(dot(dir, n)) / double(dist2);
            if (!(w > 0.0) || !std::isfinite(w)) continue;
            float diff = 0.f;
            if (m.unitCount == 0) {
                const Texture& tex = scene.textures[size_t(m.texture)];
                const Vec2 uv{tc[0].x * bw + tc[1].x * bu + tc[2].x * bv, tc[0].y * bw + tc[1].y * bu + tc[2].y * bv};
                diff = largestChannel(
                    sampleTextureCoords(scene, tex, prim, instance, tc, uv, spread * dist, dir, mode),
                    sampleTextureCoords(scene, tex, prim, instance, tc, uv, spread * dist, dir, MipMode::Gl));
            } else {
                // Each unit at its own coordinates (texgen, TexMat, cube maps
                // included), as a camera ray meets the point; the largest.
                SurfaceHit sh;
                sh.prim = prim;
                sh.material = &m;
                sh.u = bu, sh.v = bv;
                sh.ng = n;
                setShadingNormal(sh, barycentric(tri.n[0], tri.n[1], tri.n[2], bw, bu, bv));
                sh.coneSpread = spread;
                sh.eye = &frame;
                const UnitRay ray{dir, spread * dist, spread};
                for (uint32_t u = 0; u < m.unitCount; ++u) {
                    const TexUnit& tu = scene.texUnits[m.firstUnit + u];
                    if (ownFilter(scene.textures[size_t(tu.texture)], mode)) continue;
                    diff = std::max(diff, largestChannel(unitTexel(scene, frame, sh, tu, ray, mode),
                                                         unitTexel(scene, frame, sh, tu, ray, MipMode::Gl)));
                }
            }
            if (!std::isfinite(diff)) continue;
            sum += w * diff;
            weight += w;
        }
    }
    return weight > 0.0 ? sum / weight : 0.0;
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
            "); --mip gl draws them as the GL view does"};
}

}  // namespace specula
