#include "dist/frame.h"

#include <cstring>

#include "core/base/error.h"
#include "dist/wire.h"

namespace specula::dist {

FrameOutcome renderFrame(Session& session, const PreparedScene& ps, const RenderSettings& s, bool shareImage,
                         const std::function<void(const TileRect&, int rank)>& onTile) {
    FrameOutcome f;
    const std::vector<TileRect> tiles = centreFirstTiles(s.width, s.height, s.tileSize);
    f.tiles = tiles.size();
    const Tracer tracer(ps.scene, *ps.accel, s);
    if (session.isRoot()) {
        f.image = Image(s.width, s.height);
        f.raysPerRank.resize(size_t(session.size()));
        f.tileSecondsPerRank.resize(size_t(session.size()));
    }
    QueueJob job;
    job.items = tiles.size();
    job.slots = s.threads > 0 ? s.threads : ThreadPool::hardwareThreads();
    job.prefetch = job.slots;  // a tile in hand per slot while the next request travels
    job.guided = true;
    job.run = [&](size_t item, int) {
        const TileRect& t = tiles[item];
        const size_t w = size_t(t.x1 - t.x0), h = size_t(t.y1 - t.y0);
        std::vector<Vec3> px(w * h);
        RayCounts rc;
        double t0 = nowSeconds();
        renderTile(tracer, t, px.data(), w, rc);
        double seconds = nowSeconds() - t0;
        return Writer().put(rc).put(seconds).raw(px.data(), px.size() * sizeof(Vec3)).take();
    };
    job.collect = [&](size_t item, int rank, const std::string& bytes) {
        const TileRect& t = tiles[item];
        const size_t w = size_t(t.x1 - t.x0);
        Reader rd(bytes);
        RayCounts rc = rd.get<RayCounts>();
        double seconds = rd.get<double>();
        const char* px = rd.raw(w * size_t(t.y1 - t.y0) * sizeof(Vec3));
        for (int y = t.y0; y < t.y1; ++y)
            std::memcpy(&f.image.at(t.x0, y), px + size_t(y - t.y0) * w * sizeof(Vec3), w * sizeof(Vec3));
        f.rays += rc;
        f.raysPerRank[size_t(rank)] += rc;
        f.tileSecondsPerRank[size_t(rank)] += seconds;
        if (onTile) onTile(t, rank);
    };
    if (shareImage)
        job.donePayload = [&] {
            return std::string(reinterpret_cast<const char*>(f.image.pixels.data()),
                               f.image.pixels.size() * sizeof(Vec3));
        };
    f.queue = session.runQueue(job);
    if (shareImage && !session.isRoot()) {
        f.image = Image(s.width, s.height);
        if (f.queue.payload.size() != f.image.pixels.size() * sizeof(Vec3))
            throw Error("the shared image from rank 0 has the wrong size");
        std::memcpy(f.image.pixels.data(), f.queue.payload.data(), f.queue.payload.size());
    }
    return f;
}

}  // namespace specula::dist
