// `specula render SCENE --out IMAGE [render flags] [--timings FILE.json] [--aov NAME]`
// With --aov the AOV buffer NAME (core/inspect/aov.h) is written to IMAGE instead of the
// colour image, raw values for .exr/.hdr and the display encoding otherwise.
#include <atomic>
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/inspect/aov.h"
#include "core/inspect/aov_memory.h"
#include "core/render/memory.h"
#include "core/render/renderer.h"
#include "dist/comm.h"
#include "dist/commands.h"
#include "eval/bench.h"
#include "eval/budget.h"
#include "eval/report.h"

namespace specula::cli {

int renderCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("render");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("render: expected exactly one SCENE file");
    const std::string* out = a.get("--out");
    if (!out) throw Error("render: --out IMAGE is required");
    RenderSettings s;
    applyRenderFlags(a, s);
    const std::string* aovName = a.get("--aov");
    const AovKind aov = aovName ? parseAov(*aovName, "--aov") : AovKind::Depth;
    // Refuse unwritable outputs before the render, so a failed run leaves no
    // image without its timings (and wastes no render on a typo).
    checkImageOutputPath(*out);
    if (const std::string* tf = a.get("--timings")) checkTextOutputPath(*tf);
    const std::string* budgetFlag = a.get("--budget-ms");
    double budgetMs = 0;
    if (budgetFlag) {
        budgetMs = parseFloat("--budget-ms", *budgetFlag);
        if (!(budgetMs > 0 && budgetMs < 1e9)) throw Error("--budget-ms: '" + *budgetFlag + "' is not a positive time");
        if (aovName || a.has("--distributed"))
            throw Error(
                "render --budget-ms: chooses the settings of a colour render in one process; drop --aov and "
                "--distributed");
    }
    if (a.has("--distributed")) {
        if (aovName) throw Error("render: --aov is not distributed; render it without --distributed");
        const std::string* tf = a.get("--timings");
        return dist::renderDistributed({a.positional[0], *out, tf ? *tf : std::string(), s});
    }
    if (dist::launchedWithRanks())
        throw Error(
            "render: started as one of several MPI ranks: add --distributed (else every rank renders the "
            "whole frame and writes the same file)");

    Progress progress("render", "tiles", a.has("--quiet"));
    PreparedScene ps = prepareSceneFile(a.positional[0], s);
    for (const auto& w : ps.warnings) std::cerr << "warning: " << w << "\n";
    ThreadPool pool(s.threads);
    RenderControl control;
    std::atomic<size_t> tilesDone{0};
    const size_t tilesTotal = centreFirstTiles(s.width, s.height, s.tileSize).size();
    control.onTile = [&](const TileRect&, int) { progress.update(++tilesDone, tilesTotal); };
    RenderOutcome r;
    uint64_t frameBytes = 0;  // the frame's pixel buffers, for the memory figures
    BudgetResult budget;
    if (budgetFlag) {
        // Calibrated (or read from the cache) before the render; not part of its time.
        budget = chooseForBudget(ps.scene, *ps.accel, s, pool, budgetMs, budgetCacheDir());
        if (!budget.choice.fits) std::cerr << "warning: --budget-ms: " << budget.choice.warning << "\n";
        s = budget.settings;
    }
    if (aovName) {
        // The AOV pass re-traces every pixel instead of the colour render; its
        // time and rays stand in for the render's in the timings.
        AovBuffers buffers;
        double t0 = nowSeconds();
        computeAovs(ps.scene, *ps.accel, s, pool, buffers, control);
        r.renderSeconds = nowSeconds() - t0;
        r.rays = buffers.counts;
        r.threads = pool.size();
        r.image = aovImage(buffers, aov, aovEncodingForPath(*out));
        frameBytes = aovBufferBytes(buffers) + imageBytes(r.image);
    } else {
        const double cpu0 = processCpuSeconds();
        r = renderPrepared(ps, s, pool, control);
        budget.measuredCpuMs = (processCpuSeconds() - cpu0) * 1e3;
        frameBytes = imageBytes(r.image);
    }
    progress.finish();
    StageTimes t = ps.times;
    t.render = r.renderSeconds;

    writeImage(r.image, *out);
    budget.measuredMs = r.renderSeconds * 1e3;
    const MemoryUsage memory = measureMemory(ps.scene, *ps.accel, frameBytes);
    if (const std::string* tf = a.get("--timings")) {
        nlohmann::json j = timingJson(a.positional[0], s, t, r.rays, r.threads);
        j["memory"] = memoryJson(memory);
        j["instancing"] = instancingJson(ps.scene);
        if (budgetFlag) addBudgetJson(j, budget);
        writeTextFileAtomic(*tf, j.dump(2) + "\n");
    }
    if (budgetFlag) std::cout << budgetLine(budget) << "\n";

    std::cout << a.positional[0] << " -> " << *out << (aovName ? "  [aov " + *aovName + "]" : std::string()) << "  ("
              << s.width << "x" << s.height << ", depth " << s.depth << ", " << r.threads << " threads, "
              << toString(s.accel) << ")\n"
              << timingTable(t, r.rays) << memoryLine(memory);
    return 0;
}

}  // namespace specula::cli
