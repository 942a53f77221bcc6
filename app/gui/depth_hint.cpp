#include "app/gui/depth_hint.h"

#include <algorithm>
#include <map>
#include <vector>

#include "core/inspect/inspect.h"
#include "core/render/renderer.h"

namespace specula::gui {

namespace {

bool inGlass(const RayNode& n) {
    return n.hit && n.hit->material.refractiveIndex > 0;
}

/// The ray that carries the view through the glass after `n`'s hit: its
/// refraction ray, or its reflection when it reflects totally. Null when
/// the tracer spawned neither (the depth ran out).
const RayNode* throughGlass(const RayTree& t, const RayNode& n) {
    const RayNode* reflection = nullptr;
    for (int c : n.children) {
        const RayNode& k = t.nodes[size_t(c)];
        if (k.kind == RayKind::Refraction) return &k;
        if (k.kind == RayKind::Reflection) reflection = &k;
    }
    return reflection;
}

}  // namespace

std::string DepthHint::text() const {
    return "Depth " + std::to_string(depth) + " stops the rays inside the glass (" + glass + ") at " +
           std::to_string(cutPixels) + " of " + std::to_string(sampled) + " sampled pixels: raise depth to " +
           std::to_string(suggested) + " to see through it.";
}

std::optional<DepthHint> computeDepthHint(const RenderScene& scene, const Accelerator& accel,
                                          const RenderSettings& settings) {
    if (settings.width <= 0 || settings.height <= 0) return std::nullopt;
    RenderSettings probe = settings;
    probe.depth = std::max(settings.depth, kProbeDepth);
    probe.spp = 1;  // the pixel centre's primary ray
    const double t0 = nowSeconds();
    DepthHint h;
    h.depth = settings.depth;
    std::vector<int> needed;                 // bounces, per resolved glass pixel
    std::map<std::string, int> cutByObject;  // which glass the cut pixels see
    for (int j = 0; j < kHintRows; ++j)
        for (int i = 0; i < kHintColumns; ++i) {
            const int x = std::min(settings.width - 1, int((i + 0.5) * settings.width / kHintColumns));
            const int y = std::min(settings.height - 1, int((j + 0.5) * settings.height / kHintRows));
            ++h.sampled;
            const RayTree t = inspectPixel(scene, accel, probe, x, y);
            const RayNode* n = &t.root();
            if (!inGlass(*n)) continue;
            ++h.glassPixels;
            const std::string object = n->hit->object.path;
            int bounces = 0;
            while (n && inGlass(*n)) {
                n = throughGlass(t, *n);
                ++bounces;
            }
            if (!n) {
                ++h.unresolved;
                continue;
            }
            needed.push_back(bounces);
            if (bounces > settings.depth) {
                ++h.cutPixels;
                ++cutByObject[object];
            }
        }
    if (needed.empty() || h.cutPixels == 0) return std::nullopt;
    std::sort(needed.begin(), needed.end());
    h.suggested = needed[std::min(needed.size() - 1, size_t(0.9 * double(needed.size())))];
    if (h.suggested <= settings.depth) return std::nullopt;
    h.seconds = nowSeconds() - t0;
    int most = 0;
    for (const auto& [object, count] : cutByObject)
        if (count > most) most = count, h.glass = object;
    return h;
}

}  // namespace specula::gui
