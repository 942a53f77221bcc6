#include "eval/bench.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "eval/bench_floor.h"
#include "eval/format.h"
#include "eval/povray_export.h"
#include "eval/povray_run.h"
#include "eval/report.h"

namespace specula {

using text::csvField;
using text::fmtFactor;
using text::fmtSeconds;

using nlohmann::json;

MachineInfo machineInfo() {
    MachineInfo m;
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.compare(0, 10, "model name") != 0) continue;
        size_t colon = line.find(':');
        if (colon != std::string::npos) m.cpu = line.substr(line.find_first_not_of(" \t", colon + 1));
        break;
    }
    if (m.cpu.empty()) m.cpu = "unknown";
    m.cores = int(std::thread::hardware_concurrency());
    return m;
}

double loadAverage() {
    std::ifstream in("/proc/loadavg");
    double v = -1;
    if (!(in >> v)) return -1;
    return v;
}

double processCpuSeconds() {
    timespec t{};
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0;
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

BenchStat benchStat(std::vector<double> v) {
    BenchStat s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    s.min = v.front();
    s.max = v.back();
    return s;
}

json statJson(const BenchStat& s) {
    return {{"median", s.median}, {"min", s.min}, {"max", s.max}};
}

json raysJson(const RayCounts& r) {
    return {{"primary", r.primary},
            {"shadow", r.shadow},
            {"reflection", r.reflection},
            {"refraction", r.refraction},
            {"total", r.total()}};
}

namespace {

/// Traces rows stride/2, stride/2 + stride, ... of the image; the rays go to
/// `rays`, the number of traced pixels to `pixels`. Returns seconds.
double renderRows(const Tracer& tracer, ThreadPool& pool, int width, int height, int stride, RayCounts& rays,
                  size_t& pixels) {
    std::vector<int> rows;
    for (int y = stride / 2; y < height; y += stride) rows.push_back(y);
    struct alignas(64) Counter {
        RayCounts c;
    };
    std::vector<Counter> perWorker(size_t(pool.size()));
    double t0 = nowSeconds();
    pool.parallelFor(rows.size(), [&](size_t i, int worker) {
        for (int x = 0; x < width; ++x) tracer.tracePixel(x, rows[i], perWorker[size_t(worker)].c);
    });
    double seconds = nowSeconds() - t0;
    for (const auto& w : perWorker) rays += w.c;
    pixels = rows.size() * size_t(width);
    return seconds;
}

RayCounts scaleRays(const RayCounts& r, double fraction) {
    auto sc = [&](uint64_t v) { return uint64_t(std::llround(double(v) / fraction)); };
    RayCounts o;
    o.primary = sc(r.primary);
    o.shadow = sc(r.shadow);
    o.reflection = sc(r.reflection);
    o.refraction = sc(r.refraction);
    return o;
}

}  // namespace

RunSummary summariseRuns(const std::vector<BenchRun>& runs) {
    RunSummary sum;
    std::vector<double> pre, bld, ren, tot, cpu;
    for (const BenchRun& r : runs) {
        double render = r.times.render / r.fraction;
        pre.push_back(r.times.prepare);
        bld.push_back(r.times.build);
        ren.push_back(render);
        tot.push_back(r.times.prepare + r.times.build + render);
        cpu.push_back(r.renderCpu / r.fraction);
    }
    sum.prepare = benchStat(pre);
    sum.build = benchStat(bld);
    sum.render = benchStat(ren);
    sum.total = benchStat(tot);
    sum.renderCpu = benchStat(cpu);
    const BenchRun& last = runs.back();
    sum.tracedFraction = last.fraction;
    sum.extrapolated = last.fraction < 1.0;
    sum.rays = sum.extrapolated ? scaleRays(last.rays, last.fraction) : last.rays;
    sum.mraysPerSecond = sum.render.median > 0 ? double(sum.rays.total()) / sum.render.median / 1e6 : 0.0;
    return sum;
}

namespace {

std::string threadsLabel(int n) {
    return std::to_string(n) + (n == 1 ? " thread" : " threads");
}

std::string fmtLoad(double v) {
    return text::fmt("%.2f", v);
}

std::string fmtStat(const BenchStat& s, bool quoted) {
    if (quoted) return fmtSeconds(s.median);
    return fmtSeconds(s.median) + " (" + fmtSeconds(s.min) + "–" + fmtSeconds(s.max) + ")";
}

std::string num(double v) {
    return text::fmt("%.9g", v);
}

std::string statCells(const BenchStat& s) {
    return text::csvStatCells("%.9g", s.median, s.min, s.max);
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// The row of `accel` with `threads`, or null.
const BenchRow* findRow(const std::vector<const BenchRow*>& rows, AccelKind accel, int threads) {
    for (const BenchRow* r : rows)
        if (!r->quoted && !r->external && r->settings.accel == accel && r->threads == threads) return r;
    return nullptr;
}

}  // namespace

BenchRun benchRunOnce(osg::Node* root, const std::string& name, const RenderSettings& s, ThreadPool& pool,
                      int rowStride) {
    PreparedScene ps = prepareSceneGraph(root, name, s);
    BenchRun r;
    r.times = ps.times;
    double cpu0 = processCpuSeconds();
    if (rowStride <= 1) {
        // The same path as `specula render`.
        RenderOutcome o = renderPrepared(ps, s, pool);
        r.times.render = o.renderSeconds;
        r.rays = o.rays;
    } else {
        Tracer tracer(ps.scene, *ps.accel, s);
        size_t pixels = 0;
        r.times.render = renderRows(tracer, pool, s.width, s.height, rowStride, r.rays, pixels);
        r.fraction = double(pixels) / (double(s.width) * double(s.height));
    }
    r.renderCpu = processCpuSeconds() - cpu0;
    return r;
}

int chooseRowStride(double probeRender, double probeFraction, int height, double budgetSeconds) {
    double fullRender = probeRender / probeFraction;
    if (fullRender <= budgetSeconds) return 1;
    return std::max(1, std::min(height, int(std::ceil(fullRender / budgetSeconds))));
}

std::vector<BenchRow> thesisRows(int width, int height) {
    // The thesis's table 4.1: one thread, depth 2, scene
    // "Mirror light intensity" (recreated as scenes/mirror-lights.osgt).
    struct Quoted {
        const char* label;
        AccelKind accel;
        int w, h;
        double prepare, build, render, total;
    };
    static const Quoted quoted[] = {
        {"thesis: with kd-trees (quoted, not measured)", AccelKind::KdTree, 510, 302, 0.31, 0.16, 353.23, 353.7},
        {"thesis: without kd-trees (quoted, not measured)", AccelKind::None, 510, 302, 0.29, 0.18, 404.78, 405.25},
        {"thesis: with kd-trees (quoted, not measured)", AccelKind::KdTree, 1240, 754, 0.34, 0.8, 25383.56, 25384.7},
    };
    std::vector<BenchRow> rows;
    for (const Quoted& q : quoted) {
        if (q.w != width || q.h != height) continue;
        BenchRow r;
        r.label = q.label;
        r.quoted = true;
        r.settings.accel = q.accel;
        r.settings.width = q.w;
        r.settings.height = q.h;
        r.settings.depth = 2;
        r.threads = 1;
        r.settings.threads = 1;
        auto one = [](double v) { return BenchStat{v, v, v}; };
        r.prepare = one(q.prepare);
        r.build = one(q.build);
        r.render = one(q.render);
        r.total = one(q.total);
        r.runs = 0;
        rows.push_back(r);
    }
    return rows;
}

namespace {

/// One measured configuration of a scene: an accelerator at a thread count.
struct BenchConfig {
    AccelKind accel = AccelKind::Embree;
    int threads = 1;
    int stride = 1;  // `none`: every stride-th image row is traced
    std::vector<BenchRun> runs;
};

/// POV-Ray at one thread count, on the scene exported once.
struct PovConfig {
    int threads = 1;
    std::vector<PovrayRun> runs;
};

/// The floor at one thread count: the scene prepared once, its rays recorded once.
struct FloorConfig {
    int threads = 1;
    std::unique_ptr<PreparedScene> ps;
    FloorRays rays;
    std::vector<double> wall, cpu;
    std::vector<double> allWall, allCpu;  // with the secondary rays
};

/// The plan for one scene: what to measure, and the POV-Ray export when asked.
struct ScenePlan {
    std::string name;
    osg::ref_ptr<osg::Node> root;
    std::vector<BenchConfig> configs;
    std::vector<PovConfig> povConfigs;
    std::vector<FloorConfig> floorConfigs;
    std::unique_ptr<ScratchDir> povDir;  // removed afterwards
    std::string povFile = "scene.pov";
    double exportSeconds = 0;
};

RenderSettings settingsOf(const BenchOptions& opt, const BenchConfig& c) {
    RenderSettings s = opt.base;
    s.accel = c.accel;
    s.threads = c.threads;
    return s;
}

ScenePlan planScene(const BenchOptions& opt, const std::string& sceneName, BenchReport& report) {
    ScenePlan plan;
    plan.name = sceneName;
    plan.root = opt.graph ? opt.graph : loadSceneFile(sceneName);
    for (AccelKind a : opt.accels)
        for (int t : opt.threads) {
            BenchConfig c;
            c.accel = a;
            c.threads = t > 0 ? t : ThreadPool::hardwareThreads();  // 0: all, as for render
            plan.configs.push_back(c);
        }
    // POV-Ray: the scene exported once (threads do not change the .pov), in a
    // folder of its own.
    if (opt.vsPovray) {
        plan.povDir = std::make_unique<ScratchDir>("specula-bench-pov");
        double t0 = nowSeconds();
        std::vector<std::string> warnings;
        ExtractOptions eo = extractOptionsFor(opt.base);
        eo.instancing = false;  // POV-Ray gets every path's triangles
        RenderScene scene = extractScene(plan.root.get(), sceneName, eo, warnings);
        exportPov(scene, opt.base, plan.povDir->path() + "/" + plan.povFile, warnings);
        plan.exportSeconds = nowSeconds() - t0;
        for (const std::string& w : warnings) report.notes.push_back("POV-Ray export of " + sceneName + ": " + w);
        for (const BenchConfig& c : plan.configs) {
            bool seen = false;
            for (const PovConfig& p : plan.povConfigs) seen |= p.threads == c.threads;
            if (!seen) plan.povConfigs.push_back(PovConfig{c.threads, {}});
        }
    }
    if (opt.floor)
        for (const BenchConfig& c : plan.configs) {
            if (c.accel != AccelKind::Embree) continue;
            FloorConfig f;
            f.threads = c.threads;
            RenderSettings s = settingsOf(opt, c);
            f.ps = std::make_unique<PreparedScene>(prepareSceneGraph(plan.root.get(), sceneName, s));
            f.rays = collectFloorRays(*f.ps, s);
            plan.floorConfigs.push_back(std::move(f));
        }
    return plan;
}

/// Thread pools made once per thread count and kept across scenes.
class PoolSet {
public:
    ThreadPool& get(int n) {
        for (auto& p : m_pools)
            if (p->size() == n) return *p;
        m_pools.push_back(std::make_unique<ThreadPool>(n));
        return *m_pools.back();
    }

private:
    std::vector<std::unique_ptr<ThreadPool>> m_pools;
};

/// Warm-up, then the measured runs interleaved across the configurations.
void measureScene(const BenchOptions& opt, ScenePlan& plan, PoolSet& pools, const std::string& povray, int& done,
                  int total) {
    auto say = [&](const std::string& s) {
        if (opt.onRun) opt.onRun(++done, total);
        if (opt.progress) opt.progress(s);
    };
    auto runPov = [&](const PovConfig& p) {
        return runPovray(povray, plan.povDir->path(), plan.povFile, opt.base.width, opt.base.height, p.threads);
    };
    const std::string& sceneName = plan.name;
    // Warm-up; for `none` it doubles as the probe that picks the row stride.
    for (BenchConfig& c : plan.configs) {
        RenderSettings s = settingsOf(opt, c);
        ThreadPool& pool = pools.get(c.threads);
        int probe = c.accel == AccelKind::None ? std::min(kProbeRowStride, s.height) : 1;
        BenchRun w = benchRunOnce(plan.root.get(), sceneName, s, pool, probe);
        if (c.accel == AccelKind::None)
            c.stride = chooseRowStride(w.times.render, w.fraction, s.height, opt.noneBudgetSeconds);
        say(sceneName + ": warm-up " + toString(c.accel) + ", " + threadsLabel(c.threads) +
            (c.stride > 1 ? " (will trace every " + std::to_string(c.stride) + "th row)" : ""));
    }
    for (PovConfig& p : plan.povConfigs) {
        (void)runPov(p);
        say(sceneName + ": warm-up povray, " + threadsLabel(p.threads));
    }
    auto runFloor = [&](FloorConfig& f, bool keep) {
        RenderSettings s = opt.base;
        s.accel = AccelKind::Embree;
        s.threads = f.threads;
        double cpu = 0, allCpu = 0;
        double wall = castFloorRays(*f.ps, s, f.rays, pools.get(f.threads), cpu);
        double allWall = castFloorRays(*f.ps, s, f.rays, pools.get(f.threads), allCpu, true);
        if (keep) {
            f.wall.push_back(wall);
            f.cpu.push_back(cpu);
            f.allWall.push_back(allWall);
            f.allCpu.push_back(allCpu);
        }
        return wall;
    };
    for (FloorConfig& f : plan.floorConfigs) {
        runFloor(f, false);
        say(sceneName + ": warm-up floor, " + threadsLabel(f.threads));
    }
    for (int rep = 0; rep < opt.repeat; ++rep) {
        for (BenchConfig& c : plan.configs) {
            BenchRun r = benchRunOnce(plan.root.get(), sceneName, settingsOf(opt, c), pools.get(c.threads), c.stride);
            c.runs.push_back(r);
            say(sceneName + ": run " + std::to_string(rep + 1) + "/" + std::to_string(opt.repeat) + " " +
                toString(c.accel) + ", " + threadsLabel(c.threads) + ": total " + fmtSeconds(r.times.total()) + " s");
        }
        for (PovConfig& p : plan.povConfigs) {
            PovrayRun r = runPov(p);
            p.runs.push_back(r);
            say(sceneName + ": run " + std::to_string(rep + 1) + "/" + std::to_string(opt.repeat) + " povray, " +
                threadsLabel(p.threads) + ": trace " + fmtSeconds(r.stats.trace) + " s, wall " +
                fmtSeconds(r.wallSeconds) + " s");
        }
        for (FloorConfig& f : plan.floorConfigs) {
            double wall = runFloor(f, true);
            say(sceneName + ": run " + std::to_string(rep + 1) + "/" + std::to_string(opt.repeat) + " floor, " +
                threadsLabel(f.threads) + ": " + fmtSeconds(wall) + " s");
        }
    }
}

BenchRow assembleFloorRow(const BenchOptions& opt, const std::string& sceneName, const FloorConfig& f) {
    BenchRow row;
    row.scene = sceneName;
    row.floor = true;
    row.settings = opt.base;
    row.settings.accel = AccelKind::Embree;
    row.settings.threads = f.threads;
    row.threads = f.threads;
    row.label = "floor (embree, primary + shadow rays only), " + threadsLabel(f.threads);
    row.runs = int(f.wall.size());
    row.render = benchStat(f.wall);
    row.total = row.render;
    row.renderCpu = benchStat(f.cpu);
    row.rays = f.rays.counts;
    row.mraysPerSecond = row.render.median > 0 ? double(row.rays.total()) / row.render.median / 1e6 : 0.0;
    row.secondaryRays = f.rays.secondaryCount;
    row.withSecondary = benchStat(f.allWall);
    row.withSecondaryCpu = benchStat(f.allCpu);
    return row;
}

BenchRow assembleRow(const BenchOptions& opt, const std::string& sceneName, const BenchConfig& c) {
    BenchRow row;
    row.scene = sceneName;
    row.settings = settingsOf(opt, c);
    row.threads = c.threads;
    row.label = std::string(toString(c.accel)) + ", " + threadsLabel(c.threads);
    row.rowStride = c.stride;
    row.runs = int(c.runs.size());
    setRunSummary(row, summariseRuns(c.runs));
    return row;
}

BenchRow assemblePovRow(const BenchOptions& opt, const ScenePlan& plan, const PovConfig& p, const std::string& povray) {
    BenchRow row;
    row.scene = plan.name;
    row.external = true;
    row.settings = opt.base;
    row.settings.threads = p.threads;
    row.threads = p.threads;
    row.label = "POV-Ray (external), " + threadsLabel(p.threads);
    row.runs = int(p.runs.size());
    std::vector<double> pre, bld, ren, tot, cpu, wall, pcpu;
    for (const PovrayRun& r : p.runs) {
        // A stage POV-Ray did not report counts as 0 (it always reports all three).
        double parse = std::max(0.0, r.stats.parse), bounding = std::max(0.0, r.stats.bounding);
        pre.push_back(parse);
        bld.push_back(bounding);
        ren.push_back(r.stats.trace);
        tot.push_back(parse + bounding + r.stats.trace);
        cpu.push_back(std::max(0.0, r.stats.traceCpu));
        wall.push_back(r.wallSeconds);
        pcpu.push_back(r.processCpuSeconds);
    }
    row.prepare = benchStat(pre);
    row.build = benchStat(bld);
    row.render = benchStat(ren);
    row.total = benchStat(tot);
    row.renderCpu = benchStat(cpu);
    row.povray.executable = povray;
    row.povray.wall = benchStat(wall);
    row.povray.processCpu = benchStat(pcpu);
    row.povray.exportSeconds = plan.exportSeconds;
    const PovrayStats& last = p.runs.back().stats;
    row.povray.maxTraceLevel = last.maxTraceLevel;
    row.povray.traceThreads = last.traceThreads;
    row.povray.rays = last.rays;
    row.povray.shadowTests = last.shadowTests;
    return row;
}

/// The scene's rows: the thesis's quoted ones first when asked, then the
/// measured ones, then POV-Ray's; speed-ups against the first row.
std::vector<BenchRow> assembleScene(const BenchOptions& opt, const ScenePlan& plan, const std::string& povray,
                                    BenchReport& report, bool& anyExtrapolated) {
    std::vector<BenchRow> rows;
    if (opt.withThesis) {
        rows = thesisRows(opt.base.width, opt.base.height);
        if (rows.empty() && plan.name == opt.scenes.front())
            report.notes.push_back("The thesis quoted no figures at " + std::to_string(opt.base.width) + "x" +
                                   std::to_string(opt.base.height) + " (only 510x302 and 1240x754).");
    }
    for (BenchRow& r : rows) r.scene = plan.name;
    for (const BenchConfig& c : plan.configs) {
        rows.push_back(assembleRow(opt, plan.name, c));
        anyExtrapolated |= rows.back().extrapolated;
    }
    for (const PovConfig& p : plan.povConfigs) rows.push_back(assemblePovRow(opt, plan, p, povray));
    for (const FloorConfig& f : plan.floorConfigs) rows.push_back(assembleFloorRow(opt, plan.name, f));
    for (BenchRow& r : rows) {
        if (r.quoted || r.external || r.floor || r.settings.accel != AccelKind::Embree) continue;
        for (const BenchRow& f : rows)
            if (f.floor && f.threads == r.threads && f.render.median > 0 && f.renderCpu.median > 0) {
                r.floorRatio = r.render.median / f.render.median;
                r.floorRatioCpu = r.renderCpu.median / f.renderCpu.median;
            }
    }
    for (BenchRow& r : rows) r.speedup = r.total.median > 0 ? rows.front().total.median / r.total.median : 0;
    return rows;
}

/// What a reader of the table needs to know about how it was measured.
void addNotes(const BenchOptions& opt, const std::string& povray, bool anyExtrapolated, BenchReport& report) {
    if (opt.withThesis)
        report.notes.push_back(
            "Quoted rows are the thesis's own figures (table 4.1: one thread, 2013 hardware, its "
            "scene \"Mirror light intensity\"), not measured here.");
    if (anyExtrapolated)
        report.notes.push_back("Extrapolated rows (`none`): to stay within " + fmtSeconds(opt.noneBudgetSeconds) +
                               " s per render, every k-th image row was traced (rows k/2, k/2+k, ...); render time "
                               "and ray counts are the traced part's divided by the traced fraction of pixels.");
    if (report.loadBefore > report.machine.cores || report.loadAfter > report.machine.cores)
        report.notes.push_back("The machine was busy (load average " + fmtLoad(report.loadBefore) + " before, " +
                               fmtLoad(report.loadAfter) + " after, on " + std::to_string(report.machine.cores) +
                               " hardware threads): wall-clock times are stretched; render CPU seconds are not.");
    if (opt.vsPovray)
        report.notes.push_back(
            "POV-Ray rows: the scene as `specula export-pov` writes it, rendered by " + povray + " -F -D -A +W" +
            std::to_string(opt.base.width) + " +H" + std::to_string(opt.base.height) +
            " +WT<threads> (no image file, no display, no antialiasing), max_trace_level = depth + 1 = " +
            std::to_string(opt.base.depth + 1) +
            " (POV-Ray counts the primary ray as level 1). Its columns are "
            "POV-Ray's own reported times: prepare = Parse Time, build = Bounding Time, render = Trace Time, "
            "total = their sum; render CPU = the trace CPU seconds it reports. It counts no rays by kind (its own "
            "Rays and Shadow Ray Tests counts are shown instead). Its process wall time (start-up to exit) is in the "
            "lines below the table and in the JSON/CSV; the .pov export by Specula is not counted. POV-Ray reports "
            "its times to the millisecond (a 0 there is under 0.5 ms). By design it "
            "differs: two-sided lighting, shadows through glass tinted, its own bounding hierarchy (built on one "
            "thread), and POV-Ray's full parse of a text file where Specula extracts from the loaded graph.");
    if (opt.floor)
        report.notes.push_back(
            "Floor rows: the frame's own primary rays (the tracer's packets of 8) and shadow rays (recorded from "
            "one render of the frame) cast through the same Embree scene with no shading, per tile on the same "
            "threads; prepare and build are not repeated (0), total = render. Floor ratio: an Embree row's render "
            "median over the floor's at the same thread count (render CPU in brackets). Every ray bare: the floor "
            "cast again with the frame's secondary rays (every single-ray intersection of the same render: "
            "reflection, refraction, behind blended surfaces, shadow walks through glass or blended surfaces; cast "
            "one by one with no hit filter) after each tile's shadow rays, measured "
            "beside it: its ratio to the floor is the floor ratio of a tracer whose shading took no time.");
    report.notes.push_back(
        "Total = prepare + build + render; loading the file is not counted (as in the thesis). "
        "Each Embree BVH build uses all cores whatever the thread count; the thread count is the "
        "render's, and also that of prepare and of concurrent bottom-level builds of instanced scenes.");
}

}  // namespace

BenchReport runBench(const BenchOptions& opt) {
    if (opt.scenes.empty()) throw Error("bench: no SCENE given");
    if (opt.graph && opt.scenes.size() != 1) throw Error("bench: a graph in memory stands for exactly one scene");
    if (opt.accels.empty()) throw Error("bench: --accel lists no accelerator");
    if (opt.threads.empty()) throw Error("bench: --threads lists no thread count");
    if (opt.repeat < 1) throw Error("bench: --repeat must be at least 1");
    if (opt.floor && std::find(opt.accels.begin(), opt.accels.end(), AccelKind::Embree) == opt.accels.end())
        throw Error("bench --floor: the floor casts through Embree; add embree to --accel");
    if (opt.floor && opt.base.aa != AaMode::Fixed)
        throw Error("bench --floor: the floor regenerates the fixed sample pattern; drop --aa adaptive");
    opt.base.validate();
    // Before any measuring: --vs-povray needs povray.
    const std::string povray = opt.vsPovray ? requirePovray("bench --vs-povray") : std::string();

    BenchReport report;
    report.machine = machineInfo();
    report.scenes = opt.scenes;
    report.repeat = opt.repeat;
    report.command = opt.command;
    report.notes = opt.notes;
    report.loadBefore = loadAverage();

    PoolSet pools;
    bool anyExtrapolated = false;
    int runsDone = 0, runsTotal = 0;
    for (const std::string& sceneName : opt.scenes) {
        ScenePlan plan = planScene(opt, sceneName, report);
        // Every scene has the same configurations: the first one's count gives the total.
        if (runsTotal == 0)
            runsTotal =
                int(opt.scenes.size() * (plan.configs.size() + plan.povConfigs.size() + plan.floorConfigs.size())) *
                (opt.repeat + 1);
        measureScene(opt, plan, pools, povray, runsDone, runsTotal);
        std::vector<BenchRow> rows = assembleScene(opt, plan, povray, report, anyExtrapolated);
        report.rows.insert(report.rows.end(), rows.begin(), rows.end());
    }
    report.loadAfter = loadAverage();
    addNotes(opt, povray, anyExtrapolated, report);
    return report;
}

// ---- formats ------------------------------------------------------------------

json benchJson(const BenchReport& rep) {
    json j;
    j["tool"] = "specula bench";
    j["machine"] = {{"cpu", rep.machine.cpu},
                    {"cores", rep.machine.cores},
                    {"load_average_before", rep.loadBefore},
                    {"load_average_after", rep.loadAfter}};
    j["scene"] = rep.scenes.empty() ? std::string() : rep.scenes.front();
    j["scenes"] = rep.scenes;
    j["repeat"] = rep.repeat;
    j["warmup"] = 1;
    j["command"] = rep.command;
    j["notes"] = rep.notes;
    json rows = json::array();
    for (const BenchRow& r : rep.rows) {
        json s;
        if (r.external) {
            // Only what applies to POV-Ray: Specula's own switches (mip, Fresnel, culling, ...) do not.
            s = {{"accel", "povray"},
                 {"renderer", "POV-Ray 3.7 (external)"},
                 {"external", true},
                 {"threads", r.threads},
                 {"depth", r.settings.depth},
                 {"max_trace_level", r.settings.depth + 1},
                 {"antialias", false},
                 {"specular", toString(r.settings.specular)},
                 {"headlight", r.settings.headlight}};
        } else {
            s = settingsJson(r.settings, r.threads);
        }
        s["width"] = r.settings.width;
        s["height"] = r.settings.height;
        json row{{"scene", r.scene},
                 {"label", r.label},
                 {"quoted", r.quoted},
                 {"extrapolated", r.extrapolated},
                 {"traced_fraction", r.tracedFraction},
                 {"row_stride", r.rowStride},
                 {"runs", r.runs},
                 {"settings", s},
                 {"stages_s",
                  {{"prepare", statJson(r.prepare)},
                   {"build", statJson(r.build)},
                   {"render", statJson(r.render)},
                   {"total", statJson(r.total)}}},
                 {"speedup", r.speedup},
                 {"external", r.external},
                 {"floor", r.floor}};
        row["floor_ratio"] = r.floorRatio > 0 ? json(r.floorRatio) : json(nullptr);
        row["floor_ratio_cpu"] = r.floorRatioCpu > 0 ? json(r.floorRatioCpu) : json(nullptr);
        if (r.floor) {
            row["secondary_rays"] = r.secondaryRays;
            row["with_secondary_s"] = statJson(r.withSecondary);
            row["with_secondary_cpu_s"] = statJson(r.withSecondaryCpu);
        }
        row["render_cpu_s"] = r.quoted ? json(nullptr) : statJson(r.renderCpu);
        if (r.external) {
            row["rays"] = nullptr;  // POV-Ray counts no rays by kind; its own counts are under "povray"
            row["mrays_per_s"] = nullptr;
            row["povray"] = {{"executable", r.povray.executable},
                             {"stage_source",
                              {{"prepare", "Parse Time"},
                               {"build", "Bounding Time"},
                               {"render", "Trace Time"},
                               {"total", "Parse + Bounding + Trace"},
                               {"render_cpu_s", "the Trace Time's CPU-seconds"}}},
                             {"wall_s", statJson(r.povray.wall)},
                             {"process_cpu_s", statJson(r.povray.processCpu)},
                             {"export_s", r.povray.exportSeconds},
                             {"rays", r.povray.rays},
                             {"shadow_ray_tests", r.povray.shadowTests},
                             {"max_trace_level", r.povray.maxTraceLevel},
                             {"trace_threads", r.povray.traceThreads}};
        } else if (r.quoted) {
            row["rays"] = nullptr;  // the thesis gave none
            row["mrays_per_s"] = nullptr;
        } else {
            row["rays"] = raysJson(r.rays);
            row["mrays_per_s"] = r.mraysPerSecond;
        }
        rows.push_back(row);
    }
    j["rows"] = rows;
    return j;
}

std::string benchCsv(const BenchReport& rep) {
    std::ostringstream o;
    o << "scene,label,quoted,extrapolated,traced_fraction,accel,threads,width,height,depth,runs"
      << text::csvStageColumns();
    o << ",rays_primary,rays_shadow,rays_reflection,rays_refraction,rays_total,mrays_per_s,speedup,cpu,cores";
    o << ",external,povray_wall_s,povray_wall_min_s,povray_wall_max_s,povray_rays,povray_shadow_ray_tests,"
         "povray_export_s,floor,floor_ratio,floor_ratio_cpu,floor_secondary_rays,floor_with_secondary_s,"
         "floor_with_secondary_cpu_s\n";
    for (const BenchRow& r : rep.rows) {
        o << csvField(r.scene) << "," << csvField(r.label) << "," << (r.quoted ? 1 : 0) << ","
          << (r.extrapolated ? 1 : 0) << "," << num(r.tracedFraction) << ","
          << (r.external ? "povray" : toString(r.settings.accel)) << "," << r.threads << "," << r.settings.width << ","
          << r.settings.height << "," << r.settings.depth << "," << r.runs;
        for (const BenchStat* s : {&r.prepare, &r.build, &r.render, &r.total}) o << statCells(*s);
        if (r.quoted) {
            o << ",,,,,,,,,";  // the thesis gave no CPU time or ray counts
        } else if (r.external) {
            o << statCells(r.renderCpu);
            o << ",,,,,,";  // POV-Ray counts no rays by kind
        } else {
            o << statCells(r.renderCpu);
            o << "," << r.rays.primary << "," << r.rays.shadow << "," << r.rays.reflection << "," << r.rays.refraction
              << "," << r.rays.total() << "," << num(r.mraysPerSecond);
        }
        o << "," << num(r.speedup) << "," << csvField(rep.machine.cpu) << "," << rep.machine.cores;
        o << "," << (r.external ? 1 : 0);
        if (r.external)
            o << "," << num(r.povray.wall.median) << "," << num(r.povray.wall.min) << "," << num(r.povray.wall.max)
              << "," << r.povray.rays << "," << r.povray.shadowTests << "," << num(r.povray.exportSeconds);
        else
            o << ",,,,,,";
        o << "," << (r.floor ? 1 : 0) << "," << (r.floorRatio > 0 ? num(r.floorRatio) : std::string()) << ","
          << (r.floorRatioCpu > 0 ? num(r.floorRatioCpu) : std::string());
        if (r.floor)
            o << "," << r.secondaryRays << "," << num(r.withSecondary.median) << "," << num(r.withSecondaryCpu.median)
              << "\n";
        else
            o << ",,,\n";
    }
    return o.str();
}

std::string benchMarkdown(const BenchReport& rep) {
    std::ostringstream o;
    for (const std::string& scene : rep.scenes) {
        std::vector<const BenchRow*> rows;
        for (const BenchRow& r : rep.rows)
            if (r.scene == scene) rows.push_back(&r);
        if (rows.empty()) continue;
        const RenderSettings& s = rows.back()->settings;
        o << "### " << scene << " — " << s.width << "×" << s.height << ", depth " << s.depth << "\n\n";
        o << "Machine: " << rep.machine.cpu << ", " << rep.machine.cores << " hardware threads. Each configuration "
          << "ran once as a warm-up, then " << rep.repeat << " times, interleaved; seconds as median (min–max).\n";
        if (!rep.command.empty()) o << "Command: `" << rep.command << "`\n";
        o << "\n| configuration | prepare [s] | build [s] | render [s] | total [s] | render CPU [s] | rays primary / "
             "shadow / reflection / refraction | Mrays/s | speed-up |\n";
        o << "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for (const BenchRow* r : rows) {
            std::string label = r->label;
            if (r->extrapolated) {
                char buf[64];
                std::snprintf(buf, sizeof buf, " (extrapolated from %.1f%% of the pixels)", 100.0 * r->tracedFraction);
                label += buf;
            }
            o << "| " << label << " | " << (r->floor ? "—" : fmtStat(r->prepare, r->quoted)) << " | "
              << (r->floor ? "—" : fmtStat(r->build, r->quoted)) << " | " << fmtStat(r->render, r->quoted) << " | "
              << fmtStat(r->total, r->quoted) << " | ";
            if (r->quoted) {
                o << "— | — | — | ";
            } else if (r->external) {
                o << fmtSeconds(r->renderCpu.median) << " | POV-Ray's own count: " << r->povray.rays << " rays, "
                  << r->povray.shadowTests << " shadow tests | — | ";
            } else {
                char mr[32];
                std::snprintf(mr, sizeof mr, "%.3g", r->mraysPerSecond);
                o << fmtSeconds(r->renderCpu.median) << " | " << r->rays.primary << " / " << r->rays.shadow << " / "
                  << r->rays.reflection << " / " << r->rays.refraction << " | " << mr << " | ";
            }
            o << fmtFactor(r->speedup) << " |\n";
        }
        o << "\nSpeed-up: the first row's total median divided by the row's. Render CPU: CPU seconds of all "
             "render threads (median), which a busy machine does not stretch.\n";
        // The comparisons a reader looks for first, when the rows are there.
        int maxThreads = 0;
        for (const BenchRow* r : rows) maxThreads = std::max(maxThreads, r->quoted ? 0 : r->threads);
        const BenchRow* embree = findRow(rows, AccelKind::Embree, maxThreads);
        const BenchRow* kd = findRow(rows, AccelKind::KdTree, maxThreads);
        const BenchRow* thesisKd = nullptr;
        for (const BenchRow* r : rows)
            if (r->quoted && r->settings.accel == AccelKind::KdTree) thesisKd = r;
        if (embree && kd)
            o << "Embree against OSG's kd-tree path, both " << threadsLabel(maxThreads)
              << ", this run: " << fmtFactor(kd->total.median / embree->total.median) << " in total, "
              << fmtFactor(kd->render.median / embree->render.median) << " in render time.\n";
        if (embree && thesisKd)
            o << "Embree with " << threadsLabel(maxThreads) << " against the thesis's quoted kd-tree time: "
              << fmtFactor(thesisKd->total.median / embree->total.median) << " in total, "
              << fmtFactor(thesisKd->render.median / embree->render.median) << " in render time.\n";
        for (const BenchRow* r : rows)
            if (r->floorRatio > 0)
                o << "Floor ratio, " << r->label << ": " << text::fmt("%.2f", r->floorRatio)
                  << "× the floor's render time (" << text::fmt("%.2f", r->floorRatioCpu) << "× in render CPU).\n";
        for (const BenchRow* r : rows)
            if (r->floor && r->render.median > 0 && r->renderCpu.median > 0)
                o << "Every ray bare, " << threadsLabel(r->threads) << ": " << fmtSeconds(r->withSecondary.median)
                  << " s (the floor and its " << r->secondaryRays << " secondary rays), "
                  << text::fmt("%.2f", r->withSecondary.median / r->render.median) << "× the floor ("
                  << text::fmt("%.2f", r->withSecondaryCpu.median / r->renderCpu.median)
                  << "× in render CPU): the floor ratio of a tracer whose shading took no time.\n";
        for (const BenchRow* r : rows) {
            if (!r->external) continue;
            o << "POV-Ray, " << threadsLabel(r->threads) << ": process wall time " << fmtStat(r->povray.wall, false)
              << " s (start-up, parse, bounding, trace, exit), process CPU " << fmtSeconds(r->povray.processCpu.median)
              << " s; max_trace_level " << r->povray.maxTraceLevel << ", traced with " << r->povray.traceThreads
              << " thread(s) by its own report; .pov export " << fmtSeconds(r->povray.exportSeconds) << " s.\n";
            const BenchRow* e = findRow(rows, AccelKind::Embree, r->threads);
            if (e)
                o << "Embree against POV-Ray, both " << threadsLabel(r->threads) << ": "
                  << fmtFactor(r->total.median / e->total.median) << " in total, "
                  << fmtFactor(r->render.median / e->render.median) << " in render (trace) time.\n";
        }
        o << "\n";
    }
    for (const std::string& n : rep.notes) o << "- " << n << "\n";
    return o.str();
}

void checkBenchOutputPath(const std::string& path) {
    if (!endsWith(path, ".md") && !endsWith(path, ".csv") && !endsWith(path, ".json"))
        throw Error("--out " + path + ": the file name must end in .md, .csv or .json");
}

void writeBenchReport(const BenchReport& report, const std::string& path) {
    checkBenchOutputPath(path);
    std::string text = endsWith(path, ".json")  ? benchJson(report).dump(2) + "\n"
                       : endsWith(path, ".csv") ? benchCsv(report)
                                                : benchMarkdown(report);
    writeTextFileAtomic(path, text);
}

}  // namespace specula
