#include "eval/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/base/error.h"
#include "core/render/preset.h"
#include "eval/report.h"
#include "eval/sweep_rows.h"

namespace specula {

using nlohmann::json;

SweepAxis parseSweepAxis(const std::string& text) {
    size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 >= text.size())
        throw Error("--vary: '" + text + "' is not KEY=V1,V2,...");
    SweepAxis a;
    a.key = text.substr(0, eq);
    std::stringstream ss(text.substr(eq + 1));
    std::string v;
    while (std::getline(ss, v, ','))
        if (!v.empty()) a.values.push_back(v);
    if (a.values.empty()) throw Error("--vary: '" + text + "' lists no values");
    if (a.key == "width" || a.key == "height")
        throw Error("--vary: '" + a.key + "' cannot be varied: every row is compared with a reference of one size");
    RenderSettings probe;
    for (const auto& val : a.values) applySettingValue(probe, a.key, val);  // validate early
    return a;
}

void applySettingValue(RenderSettings& s, const std::string& key, const std::string& value) {
    json v;
    char* end = nullptr;
    long i = std::strtol(value.c_str(), &end, 10);
    if (!value.empty() && *end == '\0')
        v = i;
    else if (value == "true" || value == "false")
        v = value == "true";
    else {
        double d = std::strtod(value.c_str(), &end);
        if (!value.empty() && *end == '\0')
            v = d;
        else
            v = value;
    }
    applyPresetJson(json{{key, v}}, "--vary " + key + "=" + value, s);
}

RenderSettings defaultReference(const RenderSettings& base) {
    RenderSettings r = base;
    r.spp = 16;
    r.depth = std::max(base.depth, 8);
    r.mip = MipMode::Aniso;
    r.accel = AccelKind::Embree;
    // The reference takes none of the approximations a row may vary.
    r.aa = AaMode::Fixed;
    r.minWeight = 0;
    return r;
}

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Prepared scenes are shared by the rows that extract and build alike.
struct SceneCache {
    std::string path;
    osg::Node* graph = nullptr;  // prepared instead of reading `path` when set
    std::map<std::pair<int, bool>, PreparedScene> scenes;
    PreparedScene& get(const RenderSettings& s) {
        auto key = std::make_pair(int(s.accel), s.headlight);
        auto it = scenes.find(key);
        if (it == scenes.end())
            it = scenes.emplace(key, graph ? prepareSceneGraph(graph, path, s) : prepareSceneFile(path, s)).first;
        return it->second;
    }
};

}  // namespace

void markPareto(std::vector<SweepRow>& rows, ErrorMetric metric) {
    for (auto& r : rows) {
        r.pareto = true;
        const double re = metricCost(r.error, metric);
        for (const auto& o : rows) {
            if (&o == &r) continue;
            const double oe = metricCost(o.error, metric);
            bool noWorse = o.timeMedian <= r.timeMedian && oe <= re;
            bool better = o.timeMedian < r.timeMedian || oe < re;
            if (noWorse && better) {
                r.pareto = false;
                break;
            }
        }
    }
}

SweepResult runSweep(const SweepOptions& opt, const std::function<void(const std::string&)>& progress,
                     const std::atomic<bool>* cancel) {
    if (opt.repeat < 1) throw Error("sweep: --repeat must be at least 1");
    SweepResult res;
    res.scene = opt.scene;
    res.reference = opt.reference;
    res.reference.width = opt.base.width;
    res.reference.height = opt.base.height;
    res.referenceLabel = opt.referenceLabel;
    res.metric = opt.metric;

    std::vector<SweepRow> rows = sweepCombinations(opt);  // every combination, first axis slowest

    SceneCache cache{opt.scene, opt.graph.get(), {}};
    auto checkCancel = [&] {
        if (cancel && cancel->load()) throw Error("sweep: cancelled");
    };
    const int totalRenders = int(rows.size() + 1) * (opt.repeat + 1);
    int rendersDone = 0;
    auto renderOnce = [&](const RenderSettings& s, RayCounts* rays, Image* img) {
        checkCancel();
        PreparedScene& ps = cache.get(s);
        ThreadPool pool(s.threads);
        RenderControl control;
        control.cancel = cancel;
        RenderOutcome o = renderPrepared(ps, s, pool, control);
        if (!o.completed) throw Error("sweep: cancelled");
        if (opt.onRender) opt.onRender(++rendersDone, totalRenders);
        if (rays) *rays = o.rays;
        if (img) *img = std::move(o.image);
        return o.renderSeconds;
    };

    Image reference;
    renderOnce(res.reference, &res.referenceRays, &reference);  // warm-up and the reference image
    std::vector<Image> images(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) {
        renderOnce(rows[i].settings, &rows[i].rays, &images[i]);  // warm-up and the row's image
        rows[i].error = compareImagesPerceptual(images[i], reference, opt.keepErrorMaps ? &rows[i].flipMap : nullptr);
        rows[i].buildSeconds = cache.get(rows[i].settings).times.build;
    }
    std::vector<double> refTimes;
    for (int rep = 0; rep < opt.repeat; ++rep) {
        refTimes.push_back(renderOnce(res.reference, nullptr, nullptr));
        for (size_t i = 0; i < rows.size(); ++i) {
            rows[i].renderTimes.push_back(renderOnce(rows[i].settings, nullptr, nullptr));
            if (progress) {
                char line[160];
                std::snprintf(line, sizeof line, "repeat %d/%d row %zu/%zu: %.4f s", rep + 1, opt.repeat, i + 1,
                              rows.size(), rows[i].renderTimes.back());
                progress(line);
            }
        }
    }
    res.referenceTime = median(refTimes);
    for (auto& r : rows) {
        r.timeMedian = median(r.renderTimes);
        r.speedup = r.timeMedian > 0 ? res.referenceTime / r.timeMedian : 0;
    }
    markPareto(rows, opt.metric);
    res.rows = std::move(rows);
    return res;
}

namespace {
json finiteOrNull(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}
std::string variedText(const SweepRow& r) {
    std::string s;
    for (const auto& [k, v] : r.varied) s += (s.empty() ? "" : " ") + k + "=" + v;
    return s.empty() ? "base" : s;
}
}  // namespace

json sweepJson(const SweepResult& r) {
    json j;
    j["scene"] = r.scene;
    j["reference"] = {{"label", r.referenceLabel},
                      {"settings", presetJson(r.reference)},
                      {"time_s", r.referenceTime},
                      {"rays", r.referenceRays.total()}};
    json rows = json::array();
    for (const auto& row : r.rows) {
        json s = presetJson(row.settings);
        json varied = json::object();
        for (const auto& [k, v] : row.varied) varied[k] = v;
        rows.push_back({{"settings", s},
                        {"varied", varied},
                        {"time_s", row.timeMedian},
                        {"times_s", row.renderTimes},
                        {"build_s", row.buildSeconds},
                        {"speedup", row.speedup},
                        {"rmse", row.error.rmse},
                        {"psnr", finiteOrNull(row.error.psnr)},
                        {"max_error", row.error.maxError},
                        {"frac_over_1_255", row.error.fracOver1_255},
                        {"rays", row.rays.total()},
                        {"pareto", row.pareto},
                        {"ssim", finiteOrNull(row.error.ssim)},
                        {"flip", finiteOrNull(row.error.flip)}});
        if (!row.host.empty()) {
            rows.back()["rank"] = row.rank;
            rows.back()["host"] = row.host;
            rows.back()["machine"] = row.machine;
        }
    }
    j["rows"] = rows;
    j["metric"] = toString(r.metric);
    return j;
}

namespace {
bool spread(const SweepResult& r) {
    for (const auto& row : r.rows)
        if (!row.host.empty()) return true;
    return false;
}
}  // namespace

std::string sweepMarkdown(const SweepResult& r) {
    std::ostringstream o;
    const bool where = spread(r);  // rows run by several processes: say which
    o << "Sweep of `" << r.scene << "` at " << r.reference.width << "x" << r.reference.height
      << "; reference: " << r.referenceLabel << " (" << r.referenceTime << " s). Times are render-stage medians; the "
      << "Pareto front is on time and " << toString(r.metric) << ".\n\n";
    // Rows timed on different hosts go in separate tables: their times are not comparable.
    std::vector<std::string> hosts;
    for (const auto& row : r.rows)
        if (std::find(hosts.begin(), hosts.end(), row.host) == hosts.end()) hosts.push_back(row.host);
    for (const std::string& host : hosts) {
        if (hosts.size() > 1) o << "Rows timed on " << host << ":\n\n";
        // SSIM and FLIP come last: the columns before them are the table's older contract.
        o << "| settings | time [s] | speed-up | rays | RMSE | PSNR [dB] | max error | > 1/255 | Pareto |"
          << (where ? " rank | host |" : "") << " SSIM | FLIP |\n";
        o << "|---|---|---|---|---|---|---|---|---|" << (where ? "---|---|" : "") << "---|---|\n";
        char buf[256];
        for (const auto& row : r.rows) {
            if (row.host != host) continue;
            std::snprintf(buf, sizeof buf, "| %s | %.4f | %.2f | %llu | %.5f | %s | %.4f | %.2f%% | %s |",
                          variedText(row).c_str(), row.timeMedian, row.speedup, (unsigned long long)row.rays.total(),
                          row.error.rmse,
                          std::isfinite(row.error.psnr) ? std::to_string(row.error.psnr).substr(0, 6).c_str() : "inf",
                          row.error.maxError, 100.0 * row.error.fracOver1_255, row.pareto ? "yes" : "");
            o << buf;
            if (where) o << " " << (row.rank >= 0 ? std::to_string(row.rank) : "shard") << " | " << row.host << " |";
            std::snprintf(buf, sizeof buf, " %.4f | %.4f |", row.error.ssim, row.error.flip);
            o << buf << "\n";
        }
        if (hosts.size() > 1) o << "\n";
    }
    return o.str();
}

std::string sweepCsv(const SweepResult& r) {
    std::ostringstream o;
    const bool where = spread(r);
    o << "settings,time_s,speedup,rays,rmse,psnr,max_error,frac_over_1_255,pareto"
      << (where ? ",rank,host,machine" : "") << ",ssim,flip\n";
    for (const auto& row : r.rows) {
        o << '"' << variedText(row) << "\"," << row.timeMedian << ',' << row.speedup << ',' << row.rays.total() << ','
          << row.error.rmse << ',' << (std::isfinite(row.error.psnr) ? std::to_string(row.error.psnr) : "inf") << ','
          << row.error.maxError << ',' << row.error.fracOver1_255 << ',' << (row.pareto ? "true" : "false");
        if (where) o << ',' << row.rank << ",\"" << row.host << "\",\"" << row.machine << '"';
        o << ',' << row.error.ssim << ',' << row.error.flip;
        o << "\n";
    }
    return o.str();
}

std::string errorMapFileName(const SweepRow& row, size_t index, size_t rowCount) {
    const int digits = int(std::to_string(rowCount > 0 ? rowCount - 1 : 0).size());
    std::string name = std::to_string(index);
    name.insert(0, size_t(std::max(0, digits - int(name.size()))), '0');
    std::string settings;
    for (const auto& [k, v] : row.varied) settings += (settings.empty() ? "" : "_") + k + "=" + v;
    if (settings.empty()) settings = "base";
    // Only characters that are safe in every file system; anything else becomes '-'.
    for (char& c : settings)
        if (!std::isalnum((unsigned char)c) && c != '=' && c != '_' && c != '.' && c != '-') c = '-';
    return name + "_" + settings + ".png";
}

void checkErrorMapsDir(const std::string& dir) {
    std::error_code ec;
    if (!std::filesystem::exists(dir, ec)) throw Error(dir + ": --error-maps: no such folder");
    if (!std::filesystem::is_directory(dir, ec)) throw Error(dir + ": --error-maps: not a folder");
    if (access(dir.c_str(), W_OK | X_OK) != 0) throw Error(dir + ": --error-maps: folder is not writable");
    checkImageOutputPath((std::filesystem::path(dir) / "map.png").string());
}

std::vector<std::string> writeErrorMaps(const SweepResult& r, const std::string& dir) {
    checkErrorMapsDir(dir);
    std::vector<std::string> paths;
    for (size_t i = 0; i < r.rows.size(); ++i)
        if (r.rows[i].flipMap.values.empty())
            throw Error("--error-maps: row " + std::to_string(i) + " kept no error map");
    try {
        for (size_t i = 0; i < r.rows.size(); ++i) {
            std::string path = (std::filesystem::path(dir) / errorMapFileName(r.rows[i], i, r.rows.size())).string();
            writeImage(heatMapImage(r.rows[i].flipMap), path);  // atomic: temporary file, then rename
            paths.push_back(path);
        }
    } catch (...) {
        // All or nothing: a map that cannot be written takes the ones written before it away.
        for (const std::string& p : paths) std::remove(p.c_str());
        throw;
    }
    return paths;
}

}  // namespace specula
