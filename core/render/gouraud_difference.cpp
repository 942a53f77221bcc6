#include "core/render/gouraud_difference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/render/light_terms.h"
#include "core/render/tracer.h"

namespace specula {

namespace {

struct Vertex {
    Vec3 p, n;
    Vec4 c;
};

/// GL's equation at one point, unshadowed, clamped, with the tracer's own
/// light geometry and specular factor (light_terms.h): the largest-channel
/// figure only needs the three colour channels.
Vec3 litAt(const RenderScene& scene, const Material& m, const Vertex& at, Vec3 infiniteViewer) {
    const MaterialSide s = applyColorMode(m.front, m.colorMode, at.c);
    const Vec3 v = m.localViewer ? normalize(scene.camera.eye - at.p) : infiniteViewer;
    Vec4 sum = s.emission + m.globalAmbient * s.ambient;
    for (const Light& l : scene.lights) {
        if (!lightEnabled(m, l)) continue;
        const LightGeometry g = lightGeometry(l, at.p, at.n);
        const float k = g.att * g.spot;
        if (k == 0.f) continue;
        sum = sum + (l.ambient * s.ambient) * k;
        const float ndotl = dot(at.n, g.l);
        if (ndotl <= 0.f) continue;
        sum = sum + (l.diffuse * s.diffuse) * (k * ndotl);
        sum = sum +
              (l.specular * s.specular) * (k * specularFactor(SpecularModel::Blinn, at.n, g.l, v, ndotl, s.shininess));
    }
    return {std::clamp(sum.x, 0.f, 1.f), std::clamp(sum.y, 0.f, 1.f), std::clamp(sum.z, 0.f, 1.f)};
}

}  // namespace

double perVertexLightingDifference(const RenderScene& scene, const DrawableRecord& d) {
    if (d.instance != DrawableRecord::kNotInstanced || d.triangleCount == 0 || d.material >= scene.materials.size())
        return 0.0;
    const Material& m = scene.materials[d.material];
    if (!m.lighting || scene.lights.empty()) return 0.0;
    const Vec3 infiniteViewer = normalize(scene.camera.eye - scene.camera.center);
    constexpr uint32_t kAtMost = 4096;
    const uint32_t step = std::max<uint32_t>(1, d.triangleCount / kAtMost);
    double weighted = 0.0, area = 0.0;
    for (uint32_t i = 0; i < d.triangleCount; i += step) {
        const auto& t = scene.triangles[d.firstTriangle + i];
        Vertex v[3];
        for (int j = 0; j < 3; ++j) v[j] = {scene.positions[t[j]], scene.normals[t[j]], scene.colors[t[j]]};
        const float a = 0.5f * length(cross(v[1].p - v[0].p, v[2].p - v[0].p));
        if (!(a > 0.f) || !std::isfinite(a)) continue;
        const Vec3 mixed = (litAt(scene, m, v[0], infiniteViewer) + litAt(scene, m, v[1], infiniteViewer) +
                            litAt(scene, m, v[2], infiniteViewer)) *
                           (1.f / 3.f);
        // At the centroid: the normal interpolated, at its interpolated length (as the tracer lights it).
        const Vec3 n = (v[0].n + v[1].n + v[2].n) * (1.f / 3.f);
        const float len = length(n);
        const float scale = (length(v[0].n) + length(v[1].n) + length(v[2].n)) / 3.f;
        const Vertex centre{(v[0].p + v[1].p + v[2].p) * (1.f / 3.f), len > 0.f ? n * (scale / len) : n,
                            (v[0].c + v[1].c + v[2].c) * (1.f / 3.f)};
        const Vec3 pixel = litAt(scene, m, centre, infiniteViewer);
        const Vec3 diff = pixel - mixed;
        weighted += double(a) * std::max({std::fabs(diff.x), std::fabs(diff.y), std::fabs(diff.z)});
        area += a;
    }
    return area > 0.0 ? weighted / area : 0.0;
}

std::vector<std::string> lightingAtWarnings(const RenderScene& scene, LightingAt at) {
    if (at != LightingAt::Pixel) return {};
    size_t count = 0;
    double worst = 0.0;
    const DrawableRecord* worstAt = nullptr;
    for (const DrawableRecord& d : scene.drawables) {
        const double diff = perVertexLightingDifference(scene, d);
        if (!(diff > kPerVertexWarnAbove)) continue;
        ++count;
        if (diff > worst) worst = diff, worstAt = &d;
    }
    if (!count) return {};
    char figure[64];
    std::snprintf(figure, sizeof figure, "%.0f/255", worst * 255.0);
    return {"differs from GL (per-pixel-lighting): " + std::to_string(count) +
            (count == 1 ? " drawable's lighting varies inside its triangles"
                        : " drawables' lighting varies inside their triangles") +
            ", which the GL view lights at the vertices only and blends; they differ by up to " + figure +
            " on average at the triangles' centres (at " + worstAt->pathString() +
            "); --lighting vertex draws them as the GL view does"};
}

}  // namespace specula
