#pragma once
/// The render pipeline of one frame, stage by stage with the timings the
/// thesis reports (docs/performance.md): load (osgDB), prepare (extraction: triangles, lights,
/// mirrors, textures), build (the accelerator), render (all rays, in tiles
/// on the thread pool, centre first).
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/settings.h"
#include "core/render/tracer.h"
#include "core/scene/extract_options.h"
#include "core/scene/scene.h"

namespace osg {
class Node;
}

namespace specula {

struct StageTimes {
    double load = 0, prepare = 0, build = 0, render = 0;       // seconds
    double total() const { return prepare + build + render; }  // as the thesis counts it
};

struct TileRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0,x1) x [y0,y1)
};

/// Tiles of the image ordered by distance of their centre from the image centre.
std::vector<TileRect> centreFirstTiles(int width, int height, int tileSize);

struct RenderControl {
    const std::atomic<bool>* cancel = nullptr;                // checked between tiles
    std::function<void(const TileRect&, int worker)> onTile;  // called on the worker when a tile is done
};

/// Renders the pixels of tile `t` into dst (row y of the tile at dst + (y - t.y0) * stride):
/// the per-tile step of renderImage, also used by the distributed render (dist/), so a
/// tile's pixels are the same bytes whoever renders it.
void renderTile(const Tracer& tracer, const TileRect& t, Vec3* dst, size_t stride, RayCounts& rays);

/// Renders every pixel of `out` (sized by the caller) with `tracer`.
/// Returns false when cancelled (some tiles then stay unrendered).
bool renderImage(const Tracer& tracer, ThreadPool& pool, int tileSize, Image& out, RayCounts& rays,
                 const RenderControl& control = {});

/// A loaded, prepared and built scene, ready to be rendered repeatedly.
/// Movable with any accelerator: none refers to `scene` or `graph` by
/// address (createAccelerator). A Tracer over it does, so make Tracers after
/// moving.
struct PreparedScene {
    RenderScene scene;
    /// The OSG graph `scene` came from, drawable by drawable
    /// (core/scene/scene_graph_map.h; include it to read this).
    std::shared_ptr<const SceneGraphBinding> graph;
    std::unique_ptr<Accelerator> accel;
    std::vector<std::string> warnings;
    StageTimes times;  // load, prepare, build filled
};

ExtractOptions extractOptionsFor(const RenderSettings& s);

/// Load + prepare + build. Throws specula::Error.
PreparedScene prepareSceneFile(const std::string& path, const RenderSettings& settings);
/// Prepare + build from a graph already in memory.
PreparedScene prepareSceneGraph(osg::Node* root, const std::string& name, const RenderSettings& settings);

/// What the settings draw differently from the GL view on this scene, each a
/// "differs from GL (...)" line: the specular model, per-pixel lighting, the
/// local viewer and the mip mode (specular_models.h, gl_lighting_difference.h,
/// mip_difference.h). prepareSceneGraph adds them to its warnings.
std::vector<std::string> glDifferenceWarnings(const RenderScene& scene, const RenderSettings& settings);

struct RenderOutcome {
    Image image;
    RayCounts rays;
    double renderSeconds = 0;
    int threads = 0;
    bool completed = true;
};

/// Renders a prepared scene with `settings` on `pool`.
RenderOutcome renderPrepared(const PreparedScene& ps, const RenderSettings& settings, ThreadPool& pool,
                             const RenderControl& control = {});

/// Seconds on a monotonic clock.
double nowSeconds();

}  // namespace specula
