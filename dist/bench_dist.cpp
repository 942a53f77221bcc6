// `mpirun -n N specula bench SCENE...`: the table's units (scene x accelerator
// x threads) from the work queue, one at a time (dist/commands.h).
#include <iostream>

#include "core/base/error.h"
#include "dist/commands.h"
#include "dist/run.h"
#include "eval/bench_rows.h"

namespace specula::dist {

using nlohmann::json;

int benchDistributed(const BenchOptions& opt,
                     const std::function<void(const BenchReport&, const std::vector<RowOrigin>&)>& write) {
    const std::vector<BenchUnit> units = benchUnits(opt);
    return runRanks("bench", [&](Session& session) {
        // Every rank reads each scene once before any unit: a file unreadable on one rank is one message.
        session.prepare([&] {
            for (const std::string& s : opt.scenes) prepareSceneFile(s, opt.base);
            return std::string();
        });
        std::vector<BenchRow> rows(units.size());
        std::vector<RowOrigin> origins(units.size());
        size_t done = 0;
        QueueJob job;
        job.items = units.size();
        job.slots = 1;  // a unit uses its own thread count
        job.prefetch = 0;
        job.run = [&](size_t item, int) {
            return benchRowRecord(runBenchUnit(opt, units[item], session.rank()), item, session.rank(),
                                  session.comm().host())
                .dump();
        };
        job.collect = [&](size_t item, int rank, const std::string& bytes) {
            size_t index = 0;
            rows[item] = benchRowFromRecord(json::parse(bytes), &index, &origins[item]);
            if (opt.progress)
                opt.progress("bench: " + rows[item].label + " done (" + std::to_string(++done) + "/" +
                             std::to_string(units.size()) + ")");
        };
        QueueOutcome q = session.runQueue(job);
        session.finish();
        if (!session.isRoot()) return 0;
        BenchReport rep = assembleSpreadBench(opt, rows, origins,
                                              "Rows measured by " + std::to_string(session.size()) + " MPI ranks.");
        write(rep, origins);
        if (!q.reissued.empty()) {
            std::cout << "re-run after a rank was lost:";
            for (const auto& [item, rank] : q.reissued)
                std::cout << " " << units[item].scene << " " << toString(units[item].accel) << "/"
                          << units[item].threads << " (rank " << rank << ")";
            std::cout << "\n";
        }
        return 0;
    });
}

}  // namespace specula::dist
