#include "core/render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/accel/osg_accel.h"
#include "core/base/error.h"
#include "core/render/adaptive_aa.h"
#include "core/render/gl_lighting_difference.h"
#include "core/render/mip_difference.h"
#include "core/render/specular_models.h"
#include "core/render/texgen_difference.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "core/scene/scene_graph_map.h"

namespace specula {

double nowSeconds() {
    using clock = std::chrono::steady_clock;
    return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

std::vector<TileRect> centreFirstTiles(int width, int height, int tileSize) {
    std::vector<TileRect> tiles;
    for (int y = 0; y < height; y += tileSize)
        for (int x = 0; x < width; x += tileSize)
            tiles.push_back({x, y, std::min(x + tileSize, width), std::min(y + tileSize, height)});
    const double cx = width * 0.5, cy = height * 0.5;
    auto dist2 = [&](const TileRect& t) {
        double dx = (t.x0 + t.x1) * 0.5 - cx, dy = (t.y0 + t.y1) * 0.5 - cy;
        return dx * dx + dy * dy;
    };
    std::stable_sort(tiles.begin(), tiles.end(),
                     [&](const TileRect& a, const TileRect& b) { return dist2(a) < dist2(b); });
    return tiles;
}

void renderTile(const Tracer& tracer, const TileRect& t, Vec3* dst, size_t stride, RayCounts& rays) {
    // Adaptive antialiasing shares the corners of the whole tile.
    if (tracer.settings().aa == AaMode::Adaptive)
        return adaptiveSpan(tracer, t.x0, t.x1, t.y0, t.y1, dst, stride, rays);
    for (int y = t.y0; y < t.y1; ++y) tracer.traceSpan(t.x0, t.x1, y, dst + size_t(y - t.y0) * stride, rays);
}

bool renderImage(const Tracer& tracer, ThreadPool& pool, int tileSize, Image& out, RayCounts& rays,
                 const RenderControl& control) {
    std::vector<TileRect> tiles = centreFirstTiles(out.width, out.height, tileSize);
    // Per-worker counters, padded apart so workers do not share cache lines.
    struct alignas(64) Counter {
        RayCounts c;
    };
    std::vector<Counter> perWorker(size_t(pool.size()));
    std::atomic<bool> stopped{false};
    pool.parallelFor(tiles.size(), [&](size_t i, int worker) {
        if (control.cancel && control.cancel->load(std::memory_order_relaxed)) {
            stopped = true;
            return;
        }
        const TileRect& t = tiles[i];
        RayCounts& rc = perWorker[size_t(worker)].c;
        renderTile(tracer, t, &out.at(t.x0, t.y0), size_t(out.width), rc);
        if (control.onTile) control.onTile(t, worker);
    });
    for (const auto& w : perWorker) rays += w.c;
    return !stopped;
}

ExtractOptions extractOptionsFor(const RenderSettings& s) {
    ExtractOptions o;
    o.headlight = s.headlight;
    o.camera = s.camera;
    o.width = s.width;
    o.height = s.height;
    o.time = s.time;
    o.instancing = s.instancing == InstancingMode::Auto && s.accel == AccelKind::Embree;
    o.threads = s.threads;
    return o;
}

std::vector<std::string> glDifferenceWarnings(const RenderScene& scene, const RenderSettings& settings) {
    std::vector<std::string> out = specularModelWarnings(scene, settings.specular);
    for (auto& w : glLightingWarnings(scene, settings.lighting, settings.viewer)) out.push_back(std::move(w));
    for (auto& w : mipFilterWarnings(scene, settings.mip, settings.width, settings.height)) out.push_back(std::move(w));
    for (auto& w : texgenWarnings(scene, settings.texgen, settings.mip, settings.width, settings.height))
        out.push_back(std::move(w));
    return out;
}

PreparedScene prepareSceneGraph(osg::Node* root, const std::string& name, const RenderSettings& settings) {
    PreparedScene ps;
    double t0 = nowSeconds();
    auto graph = std::make_shared<SceneGraphBinding>();
    ps.scene = extractScene(root, name, extractOptionsFor(settings), ps.warnings, graph.get());
    ps.graph = std::move(graph);
    double t1 = nowSeconds();
    ps.accel = createAccelerator(settings.accel, ps.scene, ps.graph.get(), settings.threads);
    double t2 = nowSeconds();
    if (settings.accel != AccelKind::Embree && !ps.scene.widePrims.empty())
        ps.warnings.push_back(std::string("not traced (points-lines): ") + std::to_string(ps.scene.widePrims.size()) +
                              " points and line segments are drawn by the embree accelerator only; " +
                              toString(settings.accel) + " does not trace them");
    if (settings.accel != AccelKind::Embree) {
        // A text label's glyph quads are bound to a geometry of their own,
        // not the osgText drawable the OSG accelerators' graph walk meets.
        size_t labels = 0;
        for (const DrawableLink& d : ps.graph->drawables)
            labels += !d.nodePath.empty() && d.nodePath.back() != d.drawable.get();
        size_t unreadable = 0;
        for (const DrawableLink& d : ps.graph->drawables)
            unreadable += d.drawable && d.drawable->asGeometry() && !osgTraversalReads(d.drawable.get());
        if (unreadable)
            ps.warnings.push_back("not traced (vertex-arrays): " + std::to_string(unreadable) +
                                  " geometries with vertex arrays other than float Vec3Array are drawn by the embree "
                                  "accelerator only; OSG's intersector and kd-tree, used by " +
                                  toString(settings.accel) + ", cannot read them");
        if (labels)
            ps.warnings.push_back("not traced (text-labels): " + std::to_string(labels) +
                                  " osgText label parts are drawn by the embree accelerator only; " +
                                  toString(settings.accel) + " does not trace them");
    }
    for (auto& w : glDifferenceWarnings(ps.scene, settings)) ps.warnings.push_back(std::move(w));
    ps.times.prepare = t1 - t0;
    ps.times.build = t2 - t1;
    return ps;
}

PreparedScene prepareSceneFile(const std::string& path, const RenderSettings& settings) {
    double t0 = nowSeconds();
    std::vector<std::string> loadWarnings;  // texture images that could not be read
    osg::ref_ptr<osg::Node> root = loadSceneFile(path, defaultLoadOptions(), &loadWarnings);
    double t1 = nowSeconds();
    // Built in place (guaranteed elision): an accelerator may refer to the
    // scene it was built over, so a PreparedScene is never moved.
    auto prepare = [&]() -> PreparedScene {
        try {
            return prepareSceneGraph(root.get(), path, settings);
        } catch (const Error& e) {
            // A scene emptied by refused references says why.
            if (loadWarnings.empty()) throw;
            throw Error(std::string(e.what()) + " (the load warned: " + loadWarnings.front() +
                        (loadWarnings.size() > 1 ? "; and " + std::to_string(loadWarnings.size() - 1) + " more" : "") +
                        ")");
        }
    };
    PreparedScene ps = prepare();
    ps.warnings.insert(ps.warnings.begin(), loadWarnings.begin(), loadWarnings.end());
    ps.times.load = t1 - t0;
    return ps;
}

RenderOutcome renderPrepared(const PreparedScene& ps, const RenderSettings& settings, ThreadPool& pool,
                             const RenderControl& control) {
    RenderOutcome r;
    r.image = Image(settings.width, settings.height);
    r.threads = pool.size();
    Tracer tracer(ps.scene, *ps.accel, settings);
    double t0 = nowSeconds();
    r.completed = renderImage(tracer, pool, settings.tileSize, r.image, r.rays, control);
    r.renderSeconds = nowSeconds() - t0;
    return r;
}

}  // namespace specula
