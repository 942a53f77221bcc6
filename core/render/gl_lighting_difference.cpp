#include "core/render/gl_lighting_difference.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/render/light_terms.h"
#include "core/render/named_drawables.h"
#include "core/render/tracer.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

struct Vertex {
    Vec3 p, n;
    Vec4 c;
};

/// GL's equation at one point seen from direction v, unshadowed, clamped,
/// with the tracer's own light geometry and specular factor (light_terms.h):
/// the largest-channel figures only need the three colour channels.
Vec3 litAt(const RenderScene& scene, const Material& m, const Vertex& at, Vec3 v) {
    const MaterialSide s = applyColorMode(m.front, m.colorMode, at.c);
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

float maxAbs(Vec3 d) {
    return std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
}

}  // namespace

GlLightingDifference glLightingDifference(const RenderScene& scene, const DrawableRecord& d, bool withViewer,
                                          uint32_t minStep) {
    GlLightingDifference r;
    const uint32_t count = drawableTriangleCount(scene, d);
    if (count == 0 || d.material >= scene.materials.size()) return r;
    const Material& m = scene.materials[d.material];
    if (!m.lighting || scene.lights.empty()) return r;
    const Vec3 eye = scene.camera.eye;
    const Vec3 infinite = normalize(eye - scene.camera.center);
    auto glViewer = [&](Vec3 p) { return m.localViewer ? normalize(eye - p) : infinite; };
    constexpr uint32_t kAtMost = 4096;
    const uint32_t step = std::max({1u, count / kAtMost, minStep});
    double vertexSum = 0.0, viewerSum = 0.0, area = 0.0;
    HitTriangle t;
    uint32_t prim = 0, instance = 0;
    for (uint32_t i = 0; i < count; i += step) {
        fetchDrawableTriangle(scene, d, i, t, prim, instance);
        Vertex v[4];
        for (int j = 0; j < 3; ++j) v[j] = {t.p[j], t.n[j], t.c[j]};
        const float a = 0.5f * length(cross(v[1].p - v[0].p, v[2].p - v[0].p));
        if (!(a > 0.f) || !std::isfinite(a)) continue;
        // The centroid: the normal interpolated, at its interpolated length (as the tracer lights it).
        const Vec3 n = (v[0].n + v[1].n + v[2].n) * (1.f / 3.f);
        const float len = length(n);
        const float scale = (length(v[0].n) + length(v[1].n) + length(v[2].n)) / 3.f;
        v[3] = {(v[0].p + v[1].p + v[2].p) * (1.f / 3.f), len > 0.f ? n * (scale / len) : n,
                (v[0].c + v[1].c + v[2].c) * (1.f / 3.f)};
        Vec3 gl[4];
        for (int j = 0; j < 4; ++j) gl[j] = litAt(scene, m, v[j], glViewer(v[j].p));
        const float vertex = maxAbs(gl[3] - (gl[0] + gl[1] + gl[2]) * (1.f / 3.f));
        float viewer = 0.f;
        if (withViewer && !m.localViewer)
            for (int j = 0; j < 4; ++j)
                viewer += 0.25f * maxAbs(litAt(scene, m, v[j], normalize(eye - v[j].p)) - gl[j]);
        // A point at the eye has no direction to it: its triangle tells nothing.
        if (!std::isfinite(vertex) || !std::isfinite(viewer)) continue;
        ++r.samples;
        vertexSum += double(a) * vertex;
        viewerSum += double(a) * viewer;
        area += a;
    }
    if (area > 0.0) r.perVertex = vertexSum / area, r.viewer = viewerSum / area;
    return r;
}

uint32_t sceneSampleStride(const RenderScene& scene) {
    uint64_t total = 0;
    for (const DrawableRecord& d : scene.drawables) total += drawableTriangleCount(scene, d);
    return uint32_t(std::min<uint64_t>(UINT32_MAX, std::max<uint64_t>(1, (total + kSceneSamples - 1) / kSceneSamples)));
}

GlLightingNotes glLightingNotes(const RenderScene& scene, LightingAt at, ViewerModel viewer) {
    const bool pixel = at == LightingAt::Pixel, local = viewer == ViewerModel::Local;
    GlLightingNotes notes;
    if (!pixel && !local) return notes;
    const uint32_t stride = sceneSampleStride(scene);
    NamedDrawables vertexNamed, viewerNamed;
    for (const DrawableRecord& d : scene.drawables) {
        const GlLightingDifference diff = glLightingDifference(scene, d, local, stride);
        vertexNamed.add(diff.perVertex, kPerVertexWarnAbove, d);
        viewerNamed.add(diff.viewer, kLocalViewerWarnAbove, d);
    }
    if (pixel && vertexNamed.count)
        notes.perPixelLighting = "differs from GL (per-pixel-lighting): " + std::to_string(vertexNamed.count) +
                                 (vertexNamed.count == 1 ? " drawable's lighting varies inside its triangles"
                                                         : " drawables' lighting varies inside their triangles") +
                                 ", which the GL view lights at the vertices only and blends; they differ by up to " +
                                 vertexNamed.worstFigure() + " on average at the triangles' centres (at " +
                                 vertexNamed.at->pathString() + "); --lighting vertex draws them as the GL view does";
    if (local && viewerNamed.count)
        notes.localViewer = "differs from GL (local-viewer): " + std::to_string(viewerNamed.count) +
                            (viewerNamed.count == 1 ? " drawable's highlights are" : " drawables' highlights are") +
                            " seen from the camera's eye (--viewer local, the default), the GL view sees them from an "
                            "infinite viewer (its LightModel does not ask for a local one); they differ by up to " +
                            viewerNamed.worstFigure() + " on average at the triangles' vertices and centres (at " +
                            viewerNamed.at->pathString() + "); --viewer gl draws them as the GL view does";
    return notes;
}

std::vector<std::string> glLightingWarnings(const RenderScene& scene, LightingAt at, ViewerModel viewer) {
    GlLightingNotes notes = glLightingNotes(scene, at, viewer);
    std::vector<std::string> out;
    for (std::string* w : {&notes.perPixelLighting, &notes.localViewer})
        if (!w->empty()) out.push_back(std::move(*w));
    return out;
}

std::vector<std::string> lightingAtWarnings(const RenderScene& scene, LightingAt at) {
    if (at != LightingAt::Pixel) return {};
    return glLightingWarnings(scene, at, ViewerModel::Gl);
}

std::vector<std::string> viewerWarnings(const RenderScene& scene, ViewerModel viewer) {
    if (viewer != ViewerModel::Local) return {};
    return glLightingWarnings(scene, LightingAt::Vertex, viewer);
}

}  // namespace specula
