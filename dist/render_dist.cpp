// `specula render ... --distributed`: one frame over the ranks (dist/frame.h).
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/base/error.h"
#include "core/base/image.h"
#include "dist/commands.h"
#include "dist/frame.h"
#include "dist/run.h"
#include "dist/wire.h"
#include "eval/report.h"

namespace specula::dist {

using nlohmann::json;

namespace {

json raysObject(const RayCounts& r) {
    return {{"primary", r.primary},
            {"shadow", r.shadow},
            {"reflection", r.reflection},
            {"refraction", r.refraction},
            {"total", r.total()}};
}

}  // namespace

int renderDistributed(const RenderRequest& q) {
    return runRanks("render", [&](Session& session) {
        std::optional<PreparedScene> ps;
        std::vector<RankReady> ready = session.prepare([&] {
            if (session.isRoot()) {  // refused before the render, as `specula render` does
                checkImageOutputPath(q.out);
                if (!q.timings.empty()) checkTextOutputPath(q.timings);
            }
            ps.emplace(prepareSceneFile(q.scene, q.settings));
            return Writer().put(ps->times.load).put(ps->times.prepare).put(ps->times.build).take();
        });
        if (session.isRoot())
            for (const auto& w : ps->warnings) printLine("warning: " + w);
        FrameOutcome f = renderFrame(session, *ps, q.settings);
        session.finish();
        if (!session.isRoot()) return 0;

        StageTimes t = ps->times;
        t.render = f.queue.wallSeconds;
        writeImage(f.image, q.out);
        const int slots = q.settings.threads > 0 ? q.settings.threads : ThreadPool::hardwareThreads();
        json ranks = json::array();
        double idle = 0, request = 0;
        uint64_t requests = 0;
        std::vector<int> lost;
        for (int r = 0; r < session.size(); ++r) {
            const RankQueueFigures& fig = f.queue.ranks[size_t(r)];
            json j{{"rank", r},
                   {"host", fig.host},
                   {"lost", fig.lost},
                   {"tiles", fig.items},
                   {"render_s", fig.busySeconds},
                   {"tile_s", f.tileSecondsPerRank[size_t(r)]},
                   {"idle_s", fig.idleSeconds},
                   {"request_round_trip_s", fig.requestSeconds},
                   {"requests", fig.requests},
                   {"rays", raysObject(f.raysPerRank[size_t(r)])}};
            if (ready[size_t(r)].ok) {
                std::string info = ready[size_t(r)].info;
                Reader rd(info);
                j["load_s"] = rd.get<double>();
                j["prepare_s"] = rd.get<double>();
                j["build_s"] = rd.get<double>();
            }
            ranks.push_back(j);
            idle += fig.idleSeconds;
            request += fig.requestSeconds;
            requests += fig.requests;
            if (fig.lost) lost.push_back(r);
        }
        json reissued = json::array();
        for (const auto& [tile, rank] : f.queue.reissued) reissued.push_back({{"tile", tile}, {"lost_rank", rank}});
        json distributed{{"ranks", session.size()},
                         {"threads_per_rank", slots},
                         {"tiles", f.tiles},
                         {"tile_size", q.settings.tileSize},
                         {"queue_wait_s", idle},
                         {"request_round_trip_mean_s", requests ? request / double(requests) : 0.0},
                         {"gather_s", f.queue.gatherSeconds},
                         {"bytes_moved", f.queue.bytesMoved},
                         {"wall_s", f.queue.wallSeconds},
                         {"lost_ranks", lost},
                         {"reissued_tiles", reissued}};
        if (!q.timings.empty()) {
            json j = timingJson(q.scene, q.settings, t, f.rays, slots);
            j["ranks"] = ranks;
            j["distributed"] = distributed;
            writeTextFileAtomic(q.timings, j.dump(2) + "\n");
        }
        std::cout << q.scene << " -> " << q.out << "  (" << q.settings.width << "x" << q.settings.height << ", depth "
                  << q.settings.depth << ", " << session.size() << " ranks x " << slots << " threads, "
                  << toString(q.settings.accel) << ")\n"
                  << timingTable(t, f.rays);
        std::cout << "distributed: " << f.tiles << " tiles, " << f.queue.bytesMoved << " bytes moved, gather "
                  << f.queue.gatherSeconds << " s\n";
        if (!f.queue.reissued.empty()) {
            std::cout << "re-ran " << f.queue.reissued.size() << " tiles of lost ranks:";
            for (const auto& [tile, rank] : f.queue.reissued) std::cout << " " << tile << "(rank " << rank << ")";
            std::cout << "\n";
        }
        return 0;
    });
}

}  // namespace specula::dist
