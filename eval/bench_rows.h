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
BenchRow benchRowFromRecord(const nlohmann::json& j, size_t* index, int* rank, std::string* host);

/// The report from the units' rows (in unit order): thesis rows when asked,
/// per-host speed-ups, notes. `hosts` and `ranks` are per row.
BenchReport assembleSpreadBench(const BenchOptions& opt, std::vector<BenchRow> rows,
                                const std::vector<std::string>& hosts, const std::vector<int>& ranks,
                                const std::string& how);
/// Writes the report as writeBenchReport does; JSON rows gain rank, host, machine.
void writeSpreadBenchReport(const BenchReport& rep, const std::vector<std::string>& hosts,
                            const std::vector<int>& ranks, const std::string& path);

/// Shard `shard` of `shards` (0-based): units shard, shard + shards, ...
nlohmann::json runBenchShard(const BenchOptions& opt, int shard, int shards);
/// Joins bench part files; `rows`' hosts and ranks are returned beside.
BenchReport mergeBenchParts(const std::vector<nlohmann::json>& parts, const std::vector<std::string>& names,
                            std::vector<std::string>& hosts, std::vector<int>& ranks);

}  // namespace specula
