#pragma once
/// `specula bench`: the thesis's table 4.1 measured again (docs/performance.md),
/// for several accelerators and thread counts side by side, and the scaling
/// study over generated scenes. The CLI verb (app/cli/bench_cmd.cpp) only
/// parses flags and writes what these functions return.
///
/// Method. Each scene is loaded once (loading is not part of the thesis's
/// total). Every configuration then runs prepare (extraction) + build (the
/// accelerator) + render from that graph, once as a warm-up and `repeat`
/// times measured. The measured runs are interleaved (run 1 of every
/// configuration, then run 2 of every configuration, ...) so that drift on a
/// shared machine hits all configurations alike; each stage reports the
/// median, min and max over the runs. Total = prepare + build + render.
///
/// `--vs-povray` (BenchOptions::vsPovray) adds one POV-Ray row per thread
/// count: the scene as `specula export-pov` writes it (same camera,
/// resolution and depth), rendered by Debian's `povray` (eval/povray_run.h)
/// without antialiasing and with `+WT<threads>`. Its warm-up and measured runs
/// are interleaved with Specula's. Its stages are POV-Ray's own reported
/// times: prepare = "Parse Time", build = "Bounding Time", render = "Trace
/// Time", total = their sum; render CPU = the trace CPU seconds POV-Ray
/// reports. It reports no ray counts by kind: `rays` and `mrays_per_s` are
/// null in the JSON (POV-Ray's own "Rays" and "Shadow Ray Tests" counts are
/// under `povray`, with the process's wall and CPU time and the export time).
///
/// `none` (OSG without kd-trees) is so slow on big images that a full
/// render can take hours. Its warm-up traces every 16th row; if the full
/// image would then take longer than `noneBudgetSeconds`, its measured runs
/// trace every k-th row (k chosen to fit the budget, rows k/2, k/2 + k, ...)
/// and the row is marked extrapolated: render time and ray counts are the
/// traced part's divided by the traced fraction of the pixels.
#include <functional>
#include <nlohmann/json.hpp>
#include <osg/Node>
#include <osg/ref_ptr>
#include <string>
#include <vector>

#include "core/render/renderer.h"
#include "core/render/settings.h"

namespace specula {

struct MachineInfo {
    std::string cpu;  // /proc/cpuinfo "model name"
    int cores = 0;    // hardware threads
};
MachineInfo machineInfo();
/// The 1-minute load average (/proc/loadavg), -1 when unknown. On a shared
/// machine a load above the core count stretches every wall-clock figure.
double loadAverage();
/// CPU seconds this process has used, all threads together.
double processCpuSeconds();

struct BenchStat {
    double median = 0, min = 0, max = 0;
};
/// Median (mean of the middle two for an even count), min and max.
BenchStat benchStat(std::vector<double> values);
/// {median, min, max} and {primary, shadow, reflection, refraction, total}:
/// the JSON forms every bench report writes.
nlohmann::json statJson(const BenchStat& s);
nlohmann::json raysJson(const RayCounts& r);

struct BenchRow {
    std::string scene;
    std::string label;          // "embree, 2 threads" or the thesis row's name
    bool quoted = false;        // the thesis's figure, not measured here
    bool extrapolated = false;  // `none` traced a subset of rows
    double tracedFraction = 1;  // of the image's pixels
    int rowStride = 1;          // traced rows: every rowStride-th
    RenderSettings settings;    // accel, width, height, depth, ...
    int threads = 1;
    BenchStat prepare, build, render, total;
    BenchStat renderCpu;        // CPU seconds of the render, all threads (extrapolated when marked)
    RayCounts rays;             // per render (extrapolated when marked)
    double mraysPerSecond = 0;  // rays.total() / render.median
    double speedup = 0;         // first row's total median / this row's
    int runs = 0;
    /// Set for a POV-Ray row (--vs-povray): the external renderer, not Specula.
    bool external = false;
    struct Povray {
        std::string executable;
        int maxTraceLevel = 0;               // as POV-Ray reports it (the export writes depth + 1)
        int traceThreads = 0;                // as POV-Ray reports it
        BenchStat wall;                      // the povray process, start to exit
        BenchStat processCpu;                // user + system seconds of the povray process
        double exportSeconds = 0;            // Specula writing the .pov (not in total)
        uint64_t rays = 0, shadowTests = 0;  // POV-Ray's own counts, last run
    } povray;
    /// Set for a floor row (--floor, eval/bench_floor.h): the frame's primary and
    /// shadow rays cast with no shading; prepare and build are 0, total = render.
    bool floor = false;
    /// On a floor row: the frame's secondary rays (its single-ray intersections:
    /// reflection, refraction, behind blended surfaces, shadow walks) and the
    /// floor cast with them, wall and CPU: every ray the tracer casts, bare.
    uint64_t secondaryRays = 0;
    BenchStat withSecondary, withSecondaryCpu;
    /// On Embree rows with a floor row at the same thread count: render median
    /// over the floor's, and the same of render CPU seconds; 0 elsewhere.
    double floorRatio = 0, floorRatioCpu = 0;
};

struct BenchReport {
    MachineInfo machine;
    std::vector<std::string> scenes;
    std::vector<BenchRow> rows;
    int repeat = 0;
    double loadBefore = -1, loadAfter = -1;  // 1-minute load average around the runs
    std::string command;                     // as given, for the table's caption
    std::vector<std::string> notes;          // what a reader must know (extrapolation, quoted rows)
};

struct BenchOptions {
    std::vector<std::string> scenes;
    /// When set, the one scene in `scenes` is this graph (the name stands for
    /// it) and no file is read: the workbench benches the graph being edited
    /// (a deep copy of it, owned by the bench).
    osg::ref_ptr<osg::Node> graph;
    std::vector<AccelKind> accels{AccelKind::Embree, AccelKind::KdTree, AccelKind::None};
    std::vector<int> threads{1, 2};
    RenderSettings base;  // width, height, depth and the other render settings
    int repeat = 3;
    bool withThesis = false;
    bool vsPovray = false;  // add POV-Ray rows; runBench throws when povray is not on PATH
    double noneBudgetSeconds = 30;
    std::string command;
    /// Put first in the report's notes (the workbench records its camera and settings there).
    std::vector<std::string> notes;
    /// One line per run; may be empty. It may throw to stop the bench
    /// between runs (the workbench's Cancel does).
    std::function<void(const std::string&)> progress;
    std::function<void(int done, int total)> onRun;  // after every run (warm-ups too); may be empty
    /// Add a floor row per Embree configuration (eval/bench_floor.h) and the
    /// tracer's ratio to it; runBench throws when `accels` has no Embree.
    bool floor = false;
};

/// One prepare + build + render of a loaded graph with `s`, tracing every
/// `rowStride`-th row (1: the whole image, through renderPrepared like
/// `specula render`). `fraction` is the part of the pixels traced.
struct BenchRun {
    StageTimes times;
    double renderCpu = 0;  // CPU seconds of the render, all threads
    RayCounts rays;
    double fraction = 1;
};
BenchRun benchRunOnce(osg::Node* root, const std::string& name, const RenderSettings& s, ThreadPool& pool,
                      int rowStride);
/// The row stride for `none`: 1 when the full render (estimated from a probe
/// that traced `probeFraction` of the pixels in `probeRender` seconds) fits
/// the budget, else the smallest stride that does.
int chooseRowStride(double probeRender, double probeFraction, int height, double budgetSeconds);

/// What a bench or scaling row reports of its runs: the stage statistics
/// (render, total and CPU scaled up by each run's traced fraction), the last
/// run's traced fraction and rays (scaled likewise when extrapolated) and the
/// rays per second of the median render.
struct RunSummary {
    BenchStat prepare, build, render, total, renderCpu;
    double tracedFraction = 1;
    bool extrapolated = false;
    RayCounts rays;
    double mraysPerSecond = 0;
};
RunSummary summariseRuns(const std::vector<BenchRun>& runs);
/// Sets those fields of a BenchRow or ScalingRow (they share the names).
template <class Row>
void setRunSummary(Row& row, const RunSummary& sum) {
    row.prepare = sum.prepare;
    row.build = sum.build;
    row.render = sum.render;
    row.total = sum.total;
    row.renderCpu = sum.renderCpu;
    row.tracedFraction = sum.tracedFraction;
    row.extrapolated = sum.extrapolated;
    row.rays = sum.rays;
    row.mraysPerSecond = sum.mraysPerSecond;
}
/// The stride of the probe run (`none`'s warm-up).
constexpr int kProbeRowStride = 16;

/// Runs the whole table. Throws specula::Error (bad scene, bad option).
BenchReport runBench(const BenchOptions& options);

/// The thesis's table 4.1 rows quoted at this resolution (none for others).
std::vector<BenchRow> thesisRows(int width, int height);

/// The contract JSON (fields are kept): machine, scene, rows[{settings, stages_s
/// {prepare, build, render, total: {median, min, max}}, rays, mrays_per_s,
/// speedup, ...}].
nlohmann::json benchJson(const BenchReport& report);
std::string benchCsv(const BenchReport& report);
std::string benchMarkdown(const BenchReport& report);
/// Writes the report in the format the extension names (.md, .csv, .json).
void writeBenchReport(const BenchReport& report, const std::string& path);
/// Throws specula::Error unless `path` ends in .md, .csv or .json.
void checkBenchOutputPath(const std::string& path);

// ---- the scaling study (eval/bench_scaling.cpp) --------------------------

struct ScalingOptions {
    std::vector<size_t> triangles{1000, 4000, 16000, 64000, 256000, 1000000};
    std::vector<std::pair<int, int>> resolutions{{256, 256}, {640, 360}, {1280, 720}, {1920, 1080}};
    std::vector<int> threads{1, 2};
    std::vector<AccelKind> accels{AccelKind::Embree};
    int depth = 2;
    int repeat = 3;
    double noneBudgetSeconds = 30;
    std::function<void(const std::string&)> progress;
    std::function<void(int done, int total)> onRun;  // after every run (warm-ups too); may be empty
    /// The bounded subset the tests use: 1k and 4k triangles, 64x64 and 96x54, 1 and 2 threads, one run.
    static ScalingOptions quick();
};

struct ScalingRow {
    size_t triangles = 0;  // as generated (close to the requested count)
    int width = 0, height = 0, threads = 1;
    AccelKind accel = AccelKind::Embree;
    BenchStat prepare, build, render, total;
    BenchStat renderCpu;  // CPU seconds of the render, all threads
    RayCounts rays;
    double mraysPerSecond = 0;
    bool extrapolated = false;
    double tracedFraction = 1;
};

struct ScalingReport {
    MachineInfo machine;
    int depth = 2, repeat = 0;
    std::vector<ScalingRow> rows;
};

/// The generated scene of about `triangles` triangles: a rippled height
/// field seen from above at an angle, a mirror standing behind it, two point
/// lights. Deterministic.
osg::ref_ptr<osg::Node> makeScalingScene(size_t triangles);

ScalingReport runScaling(const ScalingOptions& options);
std::string scalingCsv(const ScalingReport& report);
/// How cost grows: least-squares exponents of render cost against triangle
/// count and against pixel count, of build time against triangle count,
/// and where the local slope bends most. Render cost is the render's CPU
/// seconds (all threads), which a busy machine stretches far less than wall
/// time; the CSV has both.
std::string scalingMarkdown(const ScalingReport& report);

/// Least-squares slope of log(y) on log(x) and its R² (for the summary and tests).
struct PowerFit {
    double exponent = 0, r2 = 0;
    int points = 0;
};
PowerFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace specula
