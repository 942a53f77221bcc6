#pragma once
/// One frame over the ranks: every rank has the scene prepared and built
/// (replicated, image-parallel); rank 0 hands out the renderer's
/// centre-first tiles from the work queue and renders tiles too; each tile
/// comes back as its pixels, its render time and its ray counts, and rank 0
/// places it the moment it arrives (`onTile`: a display attached to rank 0
/// can show it). Tiles are rendered by the renderer's own renderTile, so
/// the image is the single-process image byte for byte.
#include <functional>
#include <vector>

#include "core/render/renderer.h"
#include "dist/session.h"

namespace specula::dist {

struct FrameOutcome {
    Image image;                         // rank 0
    RayCounts rays;                      // rank 0: summed over the tiles
    std::vector<RayCounts> raysPerRank;  // rank 0
    std::vector<double> tileSecondsPerRank;
    size_t tiles = 0;
    QueueOutcome queue;
};

/// Every rank calls it with its own prepared scene and the same settings.
/// With `shareImage`, the workers get the assembled image too (the sweep's
/// reference, which every rank compares its rows with).
FrameOutcome renderFrame(Session& session, const PreparedScene& ps, const RenderSettings& s, bool shareImage = false,
                         const std::function<void(const TileRect&, int rank)>& onTile = {});

}  // namespace specula::dist
