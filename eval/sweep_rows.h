#pragma once
/// A sweep taken apart: its rows run one at a time (by the ranks of an MPI
/// job, dist/, or by the shards of a batch-scheduler array, `--shard I/N`),
/// each row's full record as JSON, the part files of a sharded sweep and
/// their merge into one SweepResult. What `runSweep` measures in one process
/// (eval/sweep.h) is measured here row by row: a row's warm-up render gives
/// its image (compared with the reference) and ray counts, then its `repeat`
/// timed renders follow at once (not interleaved with other rows).
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/sweep.h"

namespace specula {

/// Every combination of the axes over the base settings, first axis slowest
/// (the rows runSweep measures, in its order).
std::vector<SweepRow> sweepCombinations(const SweepOptions& opt);

/// Prepared scenes kept across the rows a process runs, one per
/// (accelerator, headlight): what changes extraction or the build.
struct SweepScenes {
    std::string path;
    std::map<std::pair<int, bool>, PreparedScene> scenes;
    PreparedScene& get(const RenderSettings& s);
};

/// One render of `s`: seconds; the image and the rays when asked.
double sweepRender(SweepScenes& scenes, const RenderSettings& s, Image* image, RayCounts* rays);
/// A row alone: warm-up render (image compared with `reference`, rays, build
/// time), then `repeat` timed renders; fills the row's measured fields.
void runSweepRow(SweepScenes& scenes, SweepRow& row, const Image& reference, int repeat);
/// Sets time medians, speed-ups (against the reference time measured on the
/// row's own host; 0 where none was) and the Pareto marks, per host: timings
/// of different hosts are never compared.
void finishSweepRows(SweepResult& r, const std::map<std::string, double>& referenceTimeByHost);

/// This host's name, and its CPU model and hardware threads ("machine").
std::string hostName();
std::string machineLabel();

/// A row's full record, exact both ways (settings, varied, times, rays by kind, errors, rank, host, machine).
nlohmann::json sweepRowRecord(const SweepRow& row, size_t index);
SweepRow sweepRowFromRecord(const nlohmann::json& j, size_t* index);

/// What makes two part files parts of the same sweep.
nlohmann::json sweepIdentity(const SweepOptions& opt);

/// Shard `shard` of `shards` (0-based): the rows whose index % shards ==
/// shard, after the reference (rendered and timed here). Returns the part
/// file's JSON.
nlohmann::json runSweepShard(const SweepOptions& opt, int shard, int shards,
                             const std::function<void(const std::string&)>& progress = {});
/// Joins part files (JSON of runSweepShard; `names` for messages) into one
/// result. Throws specula::Error naming the file and the problem when a part
/// is missing, repeated, of another sweep or not a part file.
/// The front is taken on `metric` when given, else on the metric the first
/// part was run with (RMSE for parts that name none).
SweepResult mergeSweepParts(const std::vector<nlohmann::json>& parts, const std::vector<std::string>& names,
                            const ErrorMetric* metric = nullptr);

}  // namespace specula
