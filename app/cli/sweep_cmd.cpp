// `specula sweep SCENE --vary KEY=V1,V2,... [--vary ...] [--reference PRESET|FLAGS]
//                [--repeat N] [--out FILE.md|.csv|.json] [--distributed | --shard I/N] [render flags]`
// Under mpirun (or with --distributed) the rows are spread over the ranks
// (dist/commands.h); --shard runs one deterministic part for a batch
// scheduler's array job (eval/sweep_rows.h), joined by `specula merge`.
#include <iostream>
#include <sstream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/plot_out.h"
#include "app/cli/progress.h"
#include "core/base/error.h"
#include "core/render/preset.h"
#include "dist/comm.h"
#include "dist/commands.h"
#include "eval/sweep.h"
#include "eval/sweep_rows.h"

namespace specula::cli {

int sweepCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("sweep");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    std::vector<SweepAxis> axes;
    for (const std::string& v : a.repeated["--vary"]) axes.push_back(parseSweepAxis(v));
    if (a.positional.size() != 1) throw Error("sweep: expected exactly one SCENE file");
    if (axes.empty()) throw Error("sweep: give at least one --vary KEY=V1,V2,...");
    SweepOptions opt;
    opt.scene = a.positional[0];
    opt.axes = axes;
    applyRenderFlags(a, opt.base);
    if (auto v = a.get("--repeat")) opt.repeat = parseInt("--repeat", *v, 1, 1000);
    if (const std::string* ref = a.get("--reference")) {
        opt.reference = opt.base;
        if (ref->rfind("--", 0) == 0) {
            // Flags: "--spp 64 --depth 10" as one argument.
            std::vector<std::string> words{"specula", "sweep"};
            std::istringstream in(*ref);
            for (std::string w; in >> w;) words.push_back(w);
            std::vector<char*> ptrs;
            for (auto& w : words) ptrs.push_back(w.data());
            Args ra = parseArgs(int(ptrs.size()), ptrs.data(), 2, renderFlagsSpec());
            if (ra.help) throw Error("--reference: takes render flags, not --help");
            if (!ra.positional.empty()) throw Error("--reference: unexpected '" + ra.positional[0] + "'");
            applyRenderFlags(ra, opt.reference);
        } else {
            loadPreset(*ref, opt.reference);
        }
        opt.referenceLabel = *ref;
    } else {
        opt.reference = defaultReference(opt.base);
        opt.referenceLabel = "spp 16, depth 8, mip aniso";
    }
    const std::string* out = a.get("--out");
    std::string fmt = "md";
    if (out) {
        auto dot = out->rfind('.');
        fmt = dot == std::string::npos ? "" : out->substr(dot + 1);
        if (fmt != "md" && fmt != "csv" && fmt != "json") throw Error(*out + ": --out must end in .md, .csv or .json");
    }
    const std::string* plot = a.get("--plot");
    if (plot) checkPlotOutput(*plot);  // before the renders
    if (auto m = a.get("--metric")) opt.metric = parseErrorMetric(*m, "--metric");
    const std::string* maps = a.get("--error-maps");
    if (maps) {
        if (a.get("--shard") || a.has("--distributed") || dist::launchedWithRanks())
            throw Error("--error-maps: the maps are written by a sweep in one process, not with --shard or MPI ranks");
        checkErrorMapsDir(*maps);  // before the renders: a bad DIR gets no file at all
        opt.keepErrorMaps = true;
    }
    auto write = [&](const SweepResult& r) {
        std::string text = fmt == "json" ? sweepJson(r).dump(2) + "\n" : fmt == "csv" ? sweepCsv(r) : sweepMarkdown(r);
        if (out) writeTextFileAtomic(*out, text);
        if (plot) writePlot("sweep", sweepJson(r).dump(), *plot);
        if (maps) {
            std::vector<std::string> written = writeErrorMaps(r, *maps);
            std::cerr << "sweep: " << written.size() << " FLIP heat maps in " << *maps << "\n";
        }
        std::cout << sweepMarkdown(r);
    };
    if (const std::string* shard = a.get("--shard")) {
        if (a.has("--distributed")) throw Error("sweep: --shard is one process's part; it takes no --distributed");
        size_t slash = shard->find('/');
        if (slash == std::string::npos) throw Error("--shard: '" + *shard + "' is not I/N");
        int n = parseInt("--shard", shard->substr(slash + 1), 1, 1000000);
        int i = parseInt("--shard", shard->substr(0, slash), 0, n - 1);
        if (!out || fmt != "json") throw Error("sweep --shard: write the part with --out PART.json");
        checkTextOutputPath(*out);
        Progress progress("sweep", "renders", a.has("--quiet"));
        opt.onRender = [&](int done, int total) { progress.update(size_t(done), size_t(total)); };
        nlohmann::json part = runSweepShard(opt, i, n, [&](const std::string& line) { progress.line(line); });
        progress.finish();
        writeTextFileAtomic(*out, part.dump(1) + "\n");
        std::cout << "shard " << i << "/" << n << ": " << part["rows"].size() << " of " << part["rows_total"]
                  << " rows -> " << *out << " (join the parts with `specula merge`)\n";
        return 0;
    }
    if (out) checkTextOutputPath(*out);
    if (a.has("--distributed") || dist::launchedWithRanks()) return dist::sweepDistributed(opt, write);
    Progress progress("sweep", "renders", a.has("--quiet"));
    opt.onRender = [&](int done, int total) { progress.update(size_t(done), size_t(total)); };
    SweepResult r = runSweep(opt, [&](const std::string& line) { progress.line(line); });
    progress.finish();
    write(r);
    return 0;
}

}  // namespace specula::cli
