// `specula bench SCENE... [--accel LIST] [--threads LIST] [--width W --height H] [--depth D] [--repeat N]
//                [--out FILE.md|.csv|.json] [--with-thesis] [--vs-povray] [--none-budget SECONDS] [render flags]`
//                --vs-povray adds POV-Ray rows (eval/bench.h, eval/povray_run.h); it fails when povray is not on PATH
// `specula bench --scaling [--quick] [--accel LIST] [--threads LIST] [--repeat N] [--depth D]
//                [--triangles LIST] [--resolutions WxH,...] [--out FILE.csv|.md]`
// `specula bench SCENE --culling [--thresholds LIST] [--threads N] [--repeat N] [--out FILE.md|.csv|.json]
//                [render flags]`: rays and time saved per culling rule (eval/bench_culling.h)
// The measurement itself is eval/bench.h; this file parses flags and writes files.
#include <iostream>
#include <sstream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/plot_out.h"
#include "app/cli/progress.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "dist/comm.h"
#include "dist/commands.h"
#include "eval/bench.h"
#include "eval/bench_culling.h"
#include "eval/bench_rows.h"
#include "eval/povray_run.h"

namespace specula::cli {

namespace {

std::vector<std::string> splitList(const std::string& flag, const std::string& text) {
    std::vector<std::string> items;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) items.push_back(item);
    if (items.empty()) throw Error(flag + ": '" + text + "' lists nothing");
    return items;
}

std::vector<AccelKind> parseAccelList(const std::string& text) {
    std::vector<AccelKind> v;
    for (const std::string& s : splitList("--accel", text)) v.push_back(parseAccel(s, "--accel"));
    return v;
}

std::vector<int> parseThreadList(const std::string& text) {
    std::vector<int> v;
    for (const std::string& s : splitList("--threads", text)) {
        int n = parseInt("--threads", s, 0, kMaxThreads);
        v.push_back(n == 0 ? ThreadPool::hardwareThreads() : n);  // 0: all hardware threads, as for render
    }
    return v;
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string commandLine(int argc, char** argv) {
    std::string c = "specula";
    for (int i = 1; i < argc; ++i) c += std::string(" ") + argv[i];
    return c;
}

int scalingCommand(const Args& a, const RenderSettings& s, bool quiet) {
    if (!a.positional.empty()) throw Error("bench --scaling: generates its own scenes; give no SCENE");
    if (a.has("--vs-povray")) throw Error("bench --scaling: --vs-povray belongs to the table of given scenes");
    if (a.has("--width") || a.has("--height") || a.has("--with-thesis"))
        throw Error("bench --scaling: sizes come from --resolutions WxH,... (and there is no thesis row)");
    ScalingOptions o = a.has("--quick") ? ScalingOptions::quick() : ScalingOptions();
    if (auto v = a.get("--accel")) o.accels = parseAccelList(*v);
    if (auto v = a.get("--threads")) o.threads = parseThreadList(*v);
    if (auto v = a.get("--repeat")) o.repeat = parseInt("--repeat", *v, 1, 1000);
    if (auto v = a.get("--none-budget")) o.noneBudgetSeconds = parseFloat("--none-budget", *v);
    if (auto v = a.get("--triangles")) {
        o.triangles.clear();
        for (const std::string& t : splitList("--triangles", *v))
            o.triangles.push_back(size_t(parseInt("--triangles", t, 2, 50000000)));
    }
    if (auto v = a.get("--resolutions")) {
        o.resolutions.clear();
        for (const std::string& r : splitList("--resolutions", *v)) {
            size_t x = r.find('x');
            if (x == std::string::npos) throw Error("--resolutions: '" + r + "' is not WxH");
            o.resolutions.push_back({parseInt("--resolutions", r.substr(0, x), 1, kMaxImageSide),
                                     parseInt("--resolutions", r.substr(x + 1), 1, kMaxImageSide)});
        }
    }
    o.depth = s.depth;
    std::string csvPath, mdPath;
    if (auto out = a.get("--out")) {
        if (endsWith(*out, ".csv")) {
            csvPath = *out;
            mdPath = out->substr(0, out->size() - 4) + ".md";
        } else if (endsWith(*out, ".md")) {
            mdPath = *out;
            csvPath = out->substr(0, out->size() - 3) + ".csv";
        } else {
            throw Error("--out " + *out + ": the scaling study writes FILE.csv and FILE.md; name one of them");
        }
    }
    const std::string* plot = a.get("--plot");
    if (plot) checkPlotOutput(*plot);  // before measuring
    Progress progress("bench --scaling", "runs", quiet);
    o.progress = [&](const std::string& line) { progress.line(line); };
    o.onRun = [&](int done, int total) { progress.update(size_t(done), size_t(total)); };
    ScalingReport rep = runScaling(o);
    progress.finish();
    std::string summary = scalingMarkdown(rep);
    if (!csvPath.empty()) {
        writeTextFileAtomic(csvPath, scalingCsv(rep));
        writeTextFileAtomic(mdPath, summary);
    }
    if (plot) writePlot("scaling", scalingCsv(rep), *plot);
    std::cout << summary;
    if (!csvPath.empty()) std::cout << "\nwrote " << csvPath << " and " << mdPath << "\n";
    return 0;
}

int cullingCommand(const Args& a, const RenderSettings& s, bool quiet, const std::string& command) {
    if (a.has("--with-thesis") || a.has("--vs-povray") ||
        (a.has("--accel") && a.get("--accel")->find(',') != std::string::npos))
        throw Error(
            "bench --culling: --with-thesis, --vs-povray and accelerator lists belong to the accelerator table");
    if (a.positional.size() != 1) throw Error("bench --culling: expected exactly one SCENE file");
    CullingOptions o;
    o.scene = a.positional[0];
    o.base = s;
    if (auto v = a.get("--accel")) o.base.accel = parseAccel(*v, "--accel");
    if (auto v = a.get("--threads")) o.base.threads = parseInt("--threads", *v, 0, kMaxThreads);
    if (auto v = a.get("--repeat")) o.repeat = parseInt("--repeat", *v, 1, 1000);
    if (auto v = a.get("--thresholds")) {
        o.thresholds.clear();
        for (const std::string& t : splitList("--thresholds", *v)) {
            float f = parseFloat("--thresholds", t);
            if (!(f > 0.f && f <= 1.f)) throw Error("--thresholds: '" + t + "' is out of range (0, 1]");
            o.thresholds.push_back(f);
        }
    }
    if (auto v = a.get("--min-weights"))
        for (const std::string& t : splitList("--min-weights", *v)) {
            float f = parseFloat("--min-weights", t);
            if (!(f > 0.f && f <= 1.f)) throw Error("--min-weights: '" + t + "' is out of range (0, 1]");
            o.minWeights.push_back(f);
        }
    o.command = command;
    const std::string* out = a.get("--out");
    if (out) checkBenchOutputPath(*out);  // before measuring
    if (a.has("--plot")) throw Error("bench --culling: --plot belongs to the accelerator table and --scaling");
    Progress progress("bench --culling", "runs", quiet);
    o.progress = [&](const std::string& line) { progress.line(line); };
    CullingReport rep = runCullingBench(o);
    progress.finish();
    std::string md = cullingMarkdown(rep);
    if (out) {
        const std::string& p = *out;
        writeTextFileAtomic(p, endsWith(p, ".json")  ? cullingJson(rep).dump(2) + "\n"
                               : endsWith(p, ".csv") ? cullingCsv(rep)
                                                     : md);
    }
    std::cout << md;
    if (out) std::cout << "\nwrote " << *out << "\n";
    return 0;
}

}  // namespace

int benchCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("bench");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;

    // --accel and --threads are lists here; every other render flag means what it means for `render`.
    Args rest = a;
    rest.values.erase("--accel");
    rest.values.erase("--threads");
    RenderSettings s;
    applyRenderFlags(rest, s);
    const bool quiet = a.has("--quiet");
    if (a.has("--floor") && (a.has("--scaling") || a.has("--culling")))
        throw Error("bench --floor: belongs to the accelerator table, not --scaling or --culling");
    if (a.has("--scaling")) return scalingCommand(a, s, quiet);
    if (a.has("--culling")) return cullingCommand(a, s, quiet, commandLine(argc, argv));
    if (a.has("--thresholds")) throw Error("bench: --thresholds belongs to --culling");
    if (a.has("--quick") || a.has("--triangles") || a.has("--resolutions"))
        throw Error("bench: --quick, --triangles and --resolutions belong to --scaling");

    BenchOptions o;
    o.scenes = a.positional;
    if (o.scenes.empty()) throw Error("bench: expected one or more SCENE files (or --scaling)");
    o.base = s;
    if (auto v = a.get("--accel")) o.accels = parseAccelList(*v);
    if (auto v = a.get("--threads")) o.threads = parseThreadList(*v);
    if (auto v = a.get("--repeat")) o.repeat = parseInt("--repeat", *v, 1, 1000);
    if (auto v = a.get("--none-budget")) {
        o.noneBudgetSeconds = parseFloat("--none-budget", *v);
        if (!(o.noneBudgetSeconds > 0)) throw Error("--none-budget: must be positive seconds");
    }
    o.withThesis = a.has("--with-thesis");
    o.floor = a.has("--floor");
    if (o.floor && (a.has("--shard") || a.has("--distributed") || dist::launchedWithRanks()))
        throw Error(
            "bench --floor: the floor row is measured beside its tracer rows in one process; drop --shard "
            "and --distributed");
    o.vsPovray = a.has("--vs-povray");
    if (o.vsPovray) requirePovray("bench --vs-povray");  // before loading or measuring anything
    o.command = commandLine(argc, argv);
    const std::string* out = a.get("--out");
    if (out) checkBenchOutputPath(*out);  // before the minutes of measuring
    const std::string* plot = a.get("--plot");
    if (plot) checkPlotOutput(*plot);
    Progress progress("bench", "runs", quiet);
    o.progress = [&](const std::string& line) { progress.line(line); };
    o.onRun = [&](int done, int total) { progress.update(size_t(done), size_t(total)); };

    if (const std::string* shard = a.get("--shard")) {
        // One deterministic part for a batch scheduler's array job; `specula merge` joins the parts.
        size_t slash = shard->find('/');
        if (slash == std::string::npos) throw Error("--shard: '" + *shard + "' is not I/N");
        int n = parseInt("--shard", shard->substr(slash + 1), 1, 1000000);
        int i = parseInt("--shard", shard->substr(0, slash), 0, n - 1);
        if (!out || !endsWith(*out, ".json")) throw Error("bench --shard: write the part with --out PART.json");
        nlohmann::json part = runBenchShard(o, i, n);
        writeTextFileAtomic(*out, part.dump(1) + "\n");
        std::cout << "shard " << i << "/" << n << ": " << part["rows"].size() << " of " << part["rows_total"]
                  << " configurations -> " << *out << " (join the parts with `specula merge`)\n";
        return 0;
    }
    if (a.has("--distributed") || dist::launchedWithRanks()) {
        return dist::benchDistributed(o, [&](const BenchReport& rep, const std::vector<RowOrigin>& origins) {
            if (out) writeSpreadBenchReport(rep, origins, *out);
            std::cout << benchMarkdown(rep);
            if (out) std::cout << "\nwrote " << *out << "\n";
        });
    }
    BenchReport rep = runBench(o);
    progress.finish();
    if (out) writeBenchReport(rep, *out);
    if (plot) writePlot("bench", benchJson(rep).dump(), *plot);
    std::cout << benchMarkdown(rep);
    if (out) std::cout << "\nwrote " << *out << "\n";
    return 0;
}

}  // namespace specula::cli
