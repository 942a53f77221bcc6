#include "eval/bench_rows.h"

#include <map>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/preset.h"
#include "eval/shard_parts.h"
#include "eval/sweep_rows.h"

namespace specula {

using nlohmann::json;

std::vector<BenchUnit> benchUnits(const BenchOptions& opt) {
    if (opt.vsPovray) throw Error("bench: --vs-povray rows are not spread over processes; run them in one");
    std::vector<BenchUnit> units;
    for (const std::string& s : opt.scenes)
        for (AccelKind a : opt.accels)
            for (int t : opt.threads) units.push_back({s, a, t > 0 ? t : ThreadPool::hardwareThreads()});
    return units;
}

BenchRow runBenchUnit(const BenchOptions& opt, const BenchUnit& unit, int rank) {
    BenchOptions one = opt;
    one.scenes = {unit.scene};
    one.accels = {unit.accel};
    one.threads = {unit.threads};
    one.withThesis = false;
    BenchReport r = runBench(one);
    if (r.rows.size() != 1) throw Error("bench: a unit gave " + std::to_string(r.rows.size()) + " rows");
    BenchRow row = r.rows[0];
    row.label += rank >= 0 ? " — rank " + std::to_string(rank) + ", " + hostName() : " — " + hostName();
    return row;
}

namespace {
json stat(const BenchStat& s) {
    return {s.median, s.min, s.max};
}
BenchStat stat(const json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
}  // namespace

json benchRowRecord(const BenchRow& r, size_t index, int rank, const std::string& host) {
    return {{"index", index},
            {"rank", rank},
            {"host", host},
            {"machine", machineLabel()},
            {"scene", r.scene},
            {"label", r.label},
            {"extrapolated", r.extrapolated},
            {"traced_fraction", r.tracedFraction},
            {"row_stride", r.rowStride},
            {"settings", presetJson(r.settings)},
            {"threads", r.threads},
            {"stats", {stat(r.prepare), stat(r.build), stat(r.render), stat(r.total), stat(r.renderCpu)}},
            {"rays",
             {r.rays.primary, r.rays.shadow, r.rays.reflection, r.rays.refraction, r.rays.culledSpotCone,
              r.rays.culledBackFacing, r.rays.culledThreshold, r.rays.transparent}},
            {"mrays_per_s", r.mraysPerSecond},
            {"runs", r.runs}};
}

BenchRow benchRowFromRecord(const json& j, size_t* index, RowOrigin* origin) {
    BenchRow r;
    if (index) *index = j.at("index");
    if (origin)
        *origin = {j.at("rank").get<int>(), j.at("host").get<std::string>(), j.at("machine").get<std::string>()};
    r.scene = j.at("scene");
    r.label = j.at("label");
    r.extrapolated = j.at("extrapolated");
    r.tracedFraction = j.at("traced_fraction");
    r.rowStride = j.at("row_stride");
    applyPresetJson(j.at("settings"), "a bench row's settings", r.settings);
    r.threads = j.at("threads");
    const json& s = j.at("stats");
    r.prepare = stat(s.at(0));
    r.build = stat(s.at(1));
    r.render = stat(s.at(2));
    r.total = stat(s.at(3));
    r.renderCpu = stat(s.at(4));
    const json& y = j.at("rays");
    r.rays.primary = y.at(0);
    r.rays.shadow = y.at(1);
    r.rays.reflection = y.at(2);
    r.rays.refraction = y.at(3);
    r.rays.culledSpotCone = y.at(4);
    r.rays.culledBackFacing = y.at(5);
    r.rays.culledThreshold = y.at(6);
    if (y.size() > 7) r.rays.transparent = y.at(7);
    r.mraysPerSecond = j.at("mrays_per_s");
    r.runs = j.at("runs");
    return r;
}

BenchReport assembleSpreadBench(const BenchOptions& opt, std::vector<BenchRow> rows,
                                const std::vector<RowOrigin>& origins, const std::string& how) {
    BenchReport rep;
    rep.machine = machineInfo();
    rep.scenes = opt.scenes;
    rep.repeat = opt.repeat;
    rep.command = opt.command;
    std::vector<BenchRow> out;
    for (const std::string& scene : opt.scenes) {
        std::vector<BenchRow> mine;
        if (opt.withThesis) {
            mine = thesisRows(opt.base.width, opt.base.height);
            for (BenchRow& t : mine) t.scene = scene;
        }
        std::map<std::string, double> firstByHost;  // speed-ups within a host
        for (size_t i = 0; i < rows.size(); ++i) {
            if (rows[i].scene != scene) continue;
            const std::string& host = origins[i].host;
            if (!firstByHost.count(host)) firstByHost[host] = rows[i].total.median;
            double first = firstByHost[host];
            rows[i].speedup = rows[i].total.median > 0 ? first / rows[i].total.median : 0;
            mine.push_back(rows[i]);
        }
        out.insert(out.end(), mine.begin(), mine.end());
    }
    rep.rows = std::move(out);
    rep.notes.push_back(how +
                        " Each configuration ran its warm-up and its runs back to back (not interleaved with the "
                        "others); speed-ups compare rows measured on one host only (the first such row of the "
                        "scene); each row's label names the rank and host that measured it.");
    rep.notes.push_back("Total = prepare + build + render; loading the file is not counted (as in the thesis).");
    return rep;
}

void writeSpreadBenchReport(const BenchReport& rep, const std::vector<RowOrigin>& origins, const std::string& path) {
    if (path.size() < 5 || path.compare(path.size() - 5, 5, ".json") != 0) return writeBenchReport(rep, path);
    json j = benchJson(rep);
    size_t measured = 0;
    for (json& row : j["rows"]) {
        if (row["quoted"].get<bool>()) continue;
        if (measured < origins.size()) {
            row["rank"] = origins[measured].rank;
            row["host"] = origins[measured].host;
            row["machine"] = origins[measured].machine;
        }
        ++measured;
    }
    writeTextFileAtomic(path, j.dump(2) + "\n");
}

json runBenchShard(const BenchOptions& opt, int shard, int shards) {
    if (shards < 1 || shard < 0 || shard >= shards) throw Error("--shard: I/N needs 0 <= I < N");
    std::vector<BenchUnit> units = benchUnits(opt);
    json rows = json::array();
    for (size_t i = 0; i < units.size(); ++i)
        if (int(i % size_t(shards)) == shard)
            rows.push_back(benchRowRecord(runBenchUnit(opt, units[i], -1), i, -1, hostName()));
    json scenes = opt.scenes;
    std::vector<std::string> accels;
    for (AccelKind a : opt.accels) accels.push_back(toString(a));
    return {{"specula_part", "bench"},
            {"shard", shard},
            {"shards", shards},
            {"rows_total", units.size()},
            {"identity",
             {{"scenes", scenes},
              {"accels", accels},
              {"threads", opt.threads},
              {"base", presetJson(opt.base)},
              {"repeat", opt.repeat},
              {"with_thesis", opt.withThesis}}},
            {"command", opt.command},
            {"rows", rows}};
}

BenchReport mergeBenchParts(const std::vector<json>& parts, const std::vector<std::string>& names,
                            std::vector<RowOrigin>& origins) {
    std::vector<BenchRow> rows;
    BenchOptions opt;
    auto onPart = [&](const json& j, size_t p, const std::string& where) {
        if (p != 0) return;
        const size_t total = j.at("rows_total");
        const json& identity = j.at("identity");
        rows.resize(total);
        origins.assign(total, RowOrigin());
        opt.scenes = identity.at("scenes").get<std::vector<std::string>>();
        opt.repeat = identity.at("repeat");
        opt.withThesis = identity.at("with_thesis");
        applyPresetJson(identity.at("base"), where, opt.base);
        opt.command = j.value("command", "");
    };
    auto onRow = [&](const json& rec, size_t index) {
        rows[index] = benchRowFromRecord(rec, nullptr, &origins[index]);
    };
    const int shards = walkShardParts("bench", parts, names, onPart, onRow);
    return assembleSpreadBench(opt, rows, origins,
                               "Rows measured by " + std::to_string(shards) + " shards (`--shard I/N`), merged.");
}

}  // namespace specula
