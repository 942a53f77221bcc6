// `specula sweep ...` over the ranks: the reference over tiles, then the rows
// from the work queue (dist/commands.h).
#include <iostream>
#include <map>

#include "core/base/error.h"
#include "dist/commands.h"
#include "dist/frame.h"
#include "dist/run.h"
#include "eval/sweep_rows.h"

namespace specula::dist {

using nlohmann::json;

int sweepDistributed(const SweepOptions& opt, const std::function<void(const SweepResult&)>& write) {
    if (opt.repeat < 1) throw Error("sweep: --repeat must be at least 1");
    return runRanks("sweep", [&](Session& session) {
        SweepScenes scenes{opt.scene, {}};
        RenderSettings ref = opt.reference;
        ref.width = opt.base.width;
        ref.height = opt.base.height;
        std::vector<SweepRow> rows = sweepCombinations(opt);
        session.prepare([&] {
            scenes.get(ref);
            return std::string();
        });
        // The reference frame, shared with every rank for its comparisons.
        FrameOutcome f = renderFrame(session, scenes.get(ref), ref, true);
        const Image& reference = f.image;
        const std::string host = session.comm().host(), machine = machineLabel();
        std::vector<double> refTimes;
        std::string refHost;
        size_t done = 0;
        QueueJob job;
        job.items = rows.size() + 1;  // item 0: the reference's timed runs, the longest, first
        job.slots = 1;                // a row renders on all its threads
        job.prefetch = 0;             // rows are long: no rank holds one it is not running
        job.run = [&](size_t item, int) -> std::string {
            if (item == 0) {
                sweepRender(scenes, ref, nullptr, nullptr);  // warm-up
                std::vector<double> times;
                for (int i = 0; i < opt.repeat; ++i) times.push_back(sweepRender(scenes, ref, nullptr, nullptr));
                return json{{"times_s", times}, {"host", host}}.dump();
            }
            SweepRow row = rows[item - 1];
            row.rank = session.rank();
            row.host = host;
            row.machine = machine;
            runSweepRow(scenes, row, reference, opt.repeat);
            return sweepRowRecord(row, item - 1).dump();
        };
        job.collect = [&](size_t item, int rank, const std::string& bytes) {
            json j = json::parse(bytes);
            if (item == 0) {
                refTimes = j.at("times_s").get<std::vector<double>>();
                refHost = j.at("host");
            } else {
                size_t index = 0;
                rows[item - 1] = sweepRowFromRecord(j, &index);
            }
            printLine("sweep: " + (item == 0 ? std::string("reference timing") : "row " + std::to_string(item)) +
                      " done on rank " + std::to_string(rank) + " (" + std::to_string(++done) + "/" +
                      std::to_string(job.items) + ")");
        };
        QueueOutcome q = session.runQueue(job);
        session.finish();
        if (!session.isRoot()) return 0;

        SweepResult res;
        res.scene = opt.scene;
        res.reference = ref;
        res.referenceLabel = opt.referenceLabel;
        res.referenceRays = f.rays;
        res.metric = opt.metric;
        std::vector<double> sorted = refTimes;
        std::sort(sorted.begin(), sorted.end());
        size_t n = sorted.size();
        res.referenceTime = n == 0 ? 0 : n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
        res.rows = std::move(rows);
        finishSweepRows(res, {{refHost, res.referenceTime}});
        write(res);
        if (!f.queue.reissued.empty() || !q.reissued.empty()) {
            std::cout << "re-run after a rank was lost:";
            if (!f.queue.reissued.empty()) std::cout << " " << f.queue.reissued.size() << " reference tiles;";
            for (const auto& [item, rank] : q.reissued)
                std::cout << " " << (item == 0 ? std::string("reference timing") : "row " + std::to_string(item))
                          << " (rank " << rank << ")";
            std::cout << "\n";
        }
        return 0;
    });
}

}  // namespace specula::dist
