#pragma once
/// The accelerator table of `specula bench` taken apart, for runs spread
/// over processes (dist/ over MPI ranks, `--shard I/N` for batch
/// schedulers): a unit is one scene at one accelerator and thread count,
/// measured by runBench itself (its warm-up, then `repeat` runs — the runs of
/// different units are then not interleaved, and every unit loads its scene
/// anew, unmeasured as ever). Rows come back as exact records, are joined in
/// the single-process order, and each is labelled with the rank and host that
/// measured it; speed-ups compare rows of one host only.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/bench.h"

namespace specula {

/// Where a spread row was measured.
struct RowOrigin {
    int rank = -1;  // MPI rank; -1 for a shard
    std::string host, machine;
};

struct BenchUnit {
    std::string scene;
    AccelKind accel = AccelKind::Embree;
    int threads = 1;
};
/// Every unit of the table, in its row order (scene, accelerator, threads).
/// Throws specula::Error for what cannot be spread (--vs-povray).
std::vector<BenchUnit> benchUnits(const BenchOptions& opt);
/// Measures one unit; its row, labelled with `rank` (-1: a shard) and this host.
BenchRow runBenchUnit(const BenchOptions& opt, const BenchUnit& unit, int rank);

nlohmann::json benchRowRecord(const BenchRow& row, size_t index, int rank, const std::string& host);
BenchRow benchRowFromRecord(const nlohmann::json& j, size_t* index, RowOrigin* origin);

/// The report from the units' rows (in unit order): thesis rows when asked,
/// per-host speed-ups, notes. `origins` are per row.
BenchReport assembleSpreadBench(const BenchOptions& opt, std::vector<BenchRow> rows,
                                const std::vector<RowOrigin>& origins, const std::string& how);
/// Writes the report as writeBenchReport does; JSON rows gain rank, host, machine.
void writeSpreadBenchReport(const BenchReport& rep, const std::vector<RowOrigin>& origins, const std::string& path);

/// Shard `shard` of `shards` (0-based): units shard, shard + shards, ...
nlohmann::json runBenchShard(const BenchOptions& opt, int shard, int shards);
/// Joins bench part files; where each measured row ran is returned beside.
BenchReport mergeBenchParts(const std::vector<nlohmann::json>& parts, const std::vector<std::string>& names,
                            std::vector<RowOrigin>& origins);

}  // namespace specula
