#include "core/render/mip_difference.h"

#include <algorithm>
#include <cmath>

#include "core/render/camera.h"
#include "core/render/gl_lighting_difference.h"
#include "core/render/named_drawables.h"
#include "core/render/texture_sampling.h"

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

}  // namespace

double mipFilterDifference(const RenderScene& scene, const DrawableRecord& d, MipMode mode, int width, int height,
                           uint32_t minStep) {
    if (d.instance != DrawableRecord::kNotInstanced || d.triangleCount == 0 || d.material >= scene.materials.size())
        return 0.0;
    const Material& m = scene.materials[d.material];
    if (m.texture < 0 || size_t(m.texture) >= scene.textures.size() || m.unitCount > 0) return 0.0;
    const Texture& tex = scene.textures[size_t(m.texture)];
    if (ownFilter(tex, mode) || width <= 0 || height <= 0) return 0.0;
    // The render's camera, for what lies in the view and how large it looks.
    const PinholeCamera camera(scene.camera, width, height);
    const Vec3 eye = camera.eye(), forward = camera.forward();
    Vec3 right, up, back;
    camera.viewBasis(right, up, back);
    const float tanX = camera.tanHalfX(), tanY = camera.tanHalfY(), spread = camera.pixelSpread();
    constexpr uint32_t kAtMost = 1024;
    const uint32_t step = std::max({1u, d.triangleCount / kAtMost, minStep});
    double sum = 0.0, weight = 0.0;
    for (uint32_t i = 0; i < d.triangleCount; i += step) {
        const uint32_t prim = d.firstTriangle + i;
        const auto& t = scene.triangles[prim];
        const Vec3 p[3] = {scene.positions[t[0]], scene.positions[t[1]], scene.positions[t[2]]};
        const Vec2 tc[3] = {scene.uvs[t[0]], scene.uvs[t[1]], scene.uvs[t[2]]};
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
            const Vec2 uv{tc[0].x * bw + tc[1].x * bu + tc[2].x * bv, tc[0].y * bw + tc[1].y * bu + tc[2].y * bv};
            const Vec3 toward = at - eye;
            const float z = dot(toward, forward);
            if (!(z > 0.f) || std::fabs(dot(toward, right)) > tanX * z || std::fabs(dot(toward, up)) > tanY * z)
                continue;  // outside the view
            const float dist2 = dot(toward, toward), dist = std::sqrt(dist2);
            const Vec3 dir = toward * (1.f / dist);
            const double w = double(a) / 16.0 * std::fabs(dot(dir, n)) / double(dist2);
            if (!(w > 0.0) || !std::isfinite(w)) continue;
            const Vec4 imposed = sampleTextureCoords(scene, tex, prim, tc, uv, spread * dist, dir, mode);
            const Vec4 own = sampleTextureCoords(scene, tex, prim, tc, uv, spread * dist, dir, MipMode::Gl);
            const float diff = std::max({std::fabs(imposed.x - own.x), std::fabs(imposed.y - own.y),
                                         std::fabs(imposed.z - own.z), std::fabs(imposed.w - own.w)});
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
    const Texture& tex = scene.textures[size_t(scene.materials[named.at->material].texture)];
    return {"differs from GL (mip-filter): " + std::to_string(named.count) +
            (named.count == 1 ? " drawable's texture is" : " drawables' textures are") + " minified with --mip " +
            toString(mode) + (mode == MipMode::Off ? " (the default)" : "") +
            ", the GL view with each texture's own min filter; they differ by up to " + named.worstFigure() +
            " on average over what the camera sees of them, before the texture environment (at " +
            named.at->pathString() + ", min filter " + minFilterName(tex.minFilter, tex.minMip) +
            "); --mip gl draws them as the GL view does"};
}

}  // namespace specula
