#include "eval/sweep_rows.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"
#include "core/render/preset.h"
#include "eval/bench.h"
#include "eval/shard_parts.h"

namespace specula {

using nlohmann::json;

std::vector<SweepRow> sweepCombinations(const SweepOptions& opt) {
    std::vector<SweepRow> rows(1);
    rows[0].settings = opt.base;
    for (const auto& axis : opt.axes) {
        std::vector<SweepRow> next;
        for (const auto& r : rows)
            for (const auto& v : axis.values) {
                SweepRow n = r;
                applySettingValue(n.settings, axis.key, v);
                n.varied.push_back({axis.key, v});
                next.push_back(n);
            }
        rows.swap(next);
    }
    return rows;
}

PreparedScene& SweepScenes::get(const RenderSettings& s) {
    auto key = std::make_pair(int(s.accel), s.headlight);
    auto it = scenes.find(key);
    if (it == scenes.end()) it = scenes.emplace(key, prepareSceneFile(path, s)).first;
    return it->second;
}

double sweepRender(SweepScenes& scenes, const RenderSettings& s, Image* image, RayCounts* rays) {
    PreparedScene& ps = scenes.get(s);
    ThreadPool pool(s.threads);
    RenderOutcome o = renderPrepared(ps, s, pool);
    if (rays) *rays = o.rays;
    if (image) *image = std::move(o.image);
    return o.renderSeconds;
}

void runSweepRow(SweepScenes& scenes, SweepRow& row, const Image& reference, int repeat) {
    Image img;
    sweepRender(scenes, row.settings, &img, &row.rays);
    row.error = compareImagesPerceptual(img, reference);
    row.buildSeconds = scenes.get(row.settings).times.build;
    row.renderTimes.clear();
    for (int i = 0; i < repeat; ++i) row.renderTimes.push_back(sweepRender(scenes, row.settings, nullptr, nullptr));
}

namespace {
double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
json finiteOrNull(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}
json raysArray(const RayCounts& r) {
    return {r.primary, r.shadow, r.reflection, r.refraction, r.culledSpotCone, r.culledBackFacing, r.culledThreshold};
}
RayCounts raysFromArray(const json& r) {
    RayCounts c;
    c.primary = r.at(0);
    c.shadow = r.at(1);
    c.reflection = r.at(2);
    c.refraction = r.at(3);
    c.culledSpotCone = r.at(4);
    c.culledBackFacing = r.at(5);
    c.culledThreshold = r.at(6);
    return c;
}
}  // namespace

void finishSweepRows(SweepResult& r, const std::map<std::string, double>& referenceTimeByHost) {
    std::map<std::string, std::vector<SweepRow*>> byHost;
    for (SweepRow& row : r.rows) {
        row.timeMedian = median(row.renderTimes);
        auto it = referenceTimeByHost.find(row.host);
        row.speedup = it != referenceTimeByHost.end() && row.timeMedian > 0 ? it->second / row.timeMedian : 0;
        byHost[row.host].push_back(&row);
    }
    for (auto& [host, rows] : byHost) {
        std::vector<SweepRow> group;
        for (SweepRow* p : rows) group.push_back(*p);
        markPareto(group, r.metric);
        for (size_t i = 0; i < rows.size(); ++i) rows[i]->pareto = group[i].pareto;
    }
}

std::string hostName() {
    char name[256] = {};
    gethostname(name, sizeof name - 1);
    return name;
}

std::string machineLabel() {
    MachineInfo m = machineInfo();
    return hostName() + ": " + m.cpu + ", " + std::to_string(m.cores) + " hardware threads";
}

json sweepRowRecord(const SweepRow& row, size_t index) {
    json varied = json::array();
    for (const auto& [k, v] : row.varied) varied.push_back({k, v});
    return {{"index", index},
            {"settings", presetJson(row.settings)},
            {"varied", varied},
            {"times_s", row.renderTimes},
            {"build_s", row.buildSeconds},
            {"rays", raysArray(row.rays)},
            {"rmse", row.error.rmse},
            {"psnr", finiteOrNull(row.error.psnr)},
            {"max_error", row.error.maxError},
            {"frac_over_1_255", row.error.fracOver1_255},
            {"non_finite", row.error.nonFinite},
            {"ssim", finiteOrNull(row.error.ssim)},
            {"flip", finiteOrNull(row.error.flip)},
            {"rank", row.rank},
            {"host", row.host},
            {"machine", row.machine}};
}

SweepRow sweepRowFromRecord(const json& j, size_t* index) {
    SweepRow row;
    if (index) *index = j.at("index").get<size_t>();
    applyPresetJson(j.at("settings"), "a sweep row's settings", row.settings);
    for (const auto& kv : j.at("varied"))
        row.varied.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<std::string>());
    row.renderTimes = j.at("times_s").get<std::vector<double>>();
    row.buildSeconds = j.at("build_s").get<double>();
    row.rays = raysFromArray(j.at("rays"));
    row.error.rmse = j.at("rmse");
    row.error.psnr = j.at("psnr").is_null() ? INFINITY : j.at("psnr").get<double>();
    row.error.maxError = j.at("max_error");
    row.error.fracOver1_255 = j.at("frac_over_1_255");
    row.error.nonFinite = j.at("non_finite");
    auto optional = [&](const char* key) {
        return j.contains(key) && !j.at(key).is_null() ? j.at(key).get<double>() : NAN;
    };
    row.error.ssim = optional("ssim");
    row.error.flip = optional("flip");
    row.rank = j.at("rank");
    row.host = j.at("host");
    row.machine = j.at("machine");
    return row;
}

json sweepIdentity(const SweepOptions& opt) {
    json axes = json::array();
    for (const SweepAxis& a : opt.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
    RenderSettings ref = opt.reference;
    ref.width = opt.base.width;
    ref.height = opt.base.height;
    return {{"scene", opt.scene},           {"base", presetJson(opt.base)},          {"axes", axes},
            {"reference", presetJson(ref)}, {"reference_label", opt.referenceLabel}, {"repeat", opt.repeat}};
}

json runSweepShard(const SweepOptions& opt, int shard, int shards,
                   const std::function<void(const std::string&)>& progress) {
    if (shards < 1 || shard < 0 || shard >= shards) throw Error("--shard: I/N needs 0 <= I < N");
    if (opt.repeat < 1) throw Error("sweep: --repeat must be at least 1");
    std::vector<SweepRow> rows = sweepCombinations(opt);
    SweepScenes scenes{opt.scene, {}};
    RenderSettings ref = opt.reference;
    ref.width = opt.base.width;
    ref.height = opt.base.height;
    Image reference;
    RayCounts refRays;
    sweepRender(scenes, ref, &reference, &refRays);  // warm-up and the reference image
    std::vector<double> refTimes;
    for (int i = 0; i < opt.repeat; ++i) refTimes.push_back(sweepRender(scenes, ref, nullptr, nullptr));
    const std::string host = hostName(), machine = machineLabel();
    json records = json::array();
    for (size_t i = 0; i < rows.size(); ++i) {
        if (int(i % size_t(shards)) != shard) continue;
        rows[i].host = host;
        rows[i].machine = machine;
        rows[i].rank = -1;
        runSweepRow(scenes, rows[i], reference, opt.repeat);
        records.push_back(sweepRowRecord(rows[i], i));
        if (progress)
            progress("shard " + std::to_string(shard) + "/" + std::to_string(shards) + ": row " +
                     std::to_string(i + 1) + "/" + std::to_string(rows.size()) + " done");
    }
    return {{"specula_part", "sweep"},
            {"shard", shard},
            {"shards", shards},
            {"rows_total", rows.size()},
            {"identity", sweepIdentity(opt)},
            {"reference", {{"host", host}, {"machine", machine}, {"times_s", refTimes}, {"rays", raysArray(refRays)}}},
            {"rows", records},
            {"metric", toString(opt.metric)}};
}

SweepResult mergeSweepParts(const std::vector<json>& parts, const std::vector<std::string>& names,
                            const ErrorMetric* metric) {
    SweepResult r;
    std::vector<SweepRow> rows;
    std::map<std::string, double> refTime;
    auto onPart = [&](const json& j, size_t p, const std::string& where) {
        if (p == 0) {
            const json& identity = j.at("identity");
            rows.resize(j.at("rows_total").get<size_t>());
            r.scene = identity.at("scene");
            r.referenceLabel = identity.at("reference_label");
            applyPresetJson(identity.at("reference"), where, r.reference);
            r.metric = metric ? *metric : parseErrorMetric(j.value("metric", std::string("rmse")), where);
        }
        const json& ref = j.at("reference");
        std::vector<double> rt = ref.at("times_s").get<std::vector<double>>();
        std::sort(rt.begin(), rt.end());
        double med = rt.empty()      ? 0
                     : rt.size() % 2 ? rt[rt.size() / 2]
                                     : 0.5 * (rt[rt.size() / 2 - 1] + rt[rt.size() / 2]);
        refTime.emplace(ref.at("host").get<std::string>(), med);
        if (j.at("shard").get<int>() == 0) {
            r.referenceTime = med;
            r.referenceRays = raysFromArray(ref.at("rays"));
        }
    };
    auto onRow = [&](const json& rec, size_t index) { rows[index] = sweepRowFromRecord(rec, nullptr); };
    walkShardParts("sweep", parts, names, onPart, onRow);
    r.rows = std::move(rows);
    finishSweepRows(r, refTime);
    return r;
}

}  // namespace specula
