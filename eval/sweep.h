#pragma once
/// The speed/accuracy sweep: every combination of the varied
/// settings is rendered (timed over repeats, interleaved so machine drift
/// hits all rows alike) and compared with a reference render; rows on the
/// Pareto front of (time, RMSE) are marked.
#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <osg/Node>
#include <osg/ref_ptr>
#include <string>
#include <vector>

#include "core/render/renderer.h"
#include "eval/image_compare.h"
#include "eval/perceptual.h"

namespace specula {

struct SweepAxis {
    std::string key;                  // a preset key: depth, mip, accel, spp, threads, specular, ...
    std::vector<std::string> values;  // as typed: "2", "trilinear", "true"
};

/// Parses "KEY=V1,V2,..." (throws specula::Error naming the text).
SweepAxis parseSweepAxis(const std::string& text);
/// Sets one preset key from its textual value, with the preset's validation.
void applySettingValue(RenderSettings& s, const std::string& key, const std::string& value);

struct SweepOptions {
    std::string scene;  // the file, or the name standing for `graph`
    /// When set, the sweep prepares this graph instead of reading `scene`
    /// (the workbench passes a deep copy of the graph being edited, so the
    /// sweep thread shares no node with the UI thread).
    osg::ref_ptr<osg::Node> graph;
    RenderSettings base;
    std::vector<SweepAxis> axes;
    RenderSettings reference;  // rendered at the base resolution
    std::string referenceLabel;
    int repeat = 3;
    /// Optional: called after every render (warm-ups, the reference and the
    /// timed repeats) with the number done and the total.
    std::function<void(int done, int total)> onRender;
    /// The error the Pareto front is taken on (`--metric`), and whether each
    /// row keeps its FLIP map (SweepRow::flipMap, for `--error-maps`).
    ErrorMetric metric = ErrorMetric::Rmse;
    bool keepErrorMaps = false;
};

/// The default reference: the base settings with 16 samples per pixel,
/// depth 8 and anisotropic filtering.
RenderSettings defaultReference(const RenderSettings& base);

struct SweepRow {
    RenderSettings settings;
    std::vector<std::pair<std::string, std::string>> varied;  // key, value of this row
    std::vector<double> renderTimes;
    double timeMedian = 0;
    double buildSeconds = 0;
    double speedup = 0;  // reference time / this row's time
    RayCounts rays;
    ImageError error;
    bool pareto = false;
    /// Where the row ran, when the sweep was spread over processes (dist/,
    /// --shard): the MPI rank (-1 for a shard), the host, and the machine
    /// (host: CPU, hardware threads). Empty host: this process.
    int rank = -1;
    std::string host, machine;
    ErrorMap flipMap;  // per pixel, when SweepOptions::keepErrorMaps
};

struct SweepResult {
    std::string scene;
    std::vector<SweepRow> rows;
    RenderSettings reference;
    std::string referenceLabel;
    double referenceTime = 0;
    RayCounts referenceRays;
    ErrorMetric metric = ErrorMetric::Rmse;  // what `pareto` was marked on
};

/// Runs the sweep; `progress` (optional) gets a line per finished render;
/// `cancel` (optional) stops between renders and between the tiles of a
/// render (throws specula::Error "sweep: cancelled").
SweepResult runSweep(const SweepOptions& opt, const std::function<void(const std::string&)>& progress = {},
                     const std::atomic<bool>* cancel = nullptr);
/// Marks rows not dominated in (time, error), the error being `metric`
/// (lower RMSE or FLIP, higher PSNR or SSIM is better).
void markPareto(std::vector<SweepRow>& rows, ErrorMetric metric = ErrorMetric::Rmse);
/// `--error-maps DIR`: the file name of row `index`'s heat map,
/// "03_depth=4_spp=1.png" (index, then the varied settings; "base" when none).
std::string errorMapFileName(const SweepRow& row, size_t index, size_t rowCount);
/// Writes every row's FLIP heat map (eval/perceptual.h, heatMapImage) into
/// `dir`, each file atomically; returns the paths written.
std::vector<std::string> writeErrorMaps(const SweepResult& r, const std::string& dir);
/// Throws specula::Error naming `dir` unless it is a writable folder.
void checkErrorMapsDir(const std::string& dir);

/// JSON (contract): rows[{settings, time_s, speedup, rmse, psnr, max_error,
/// frac_over_1_255, pareto, ..., ssim, flip}], reference{...}, metric.
nlohmann::json sweepJson(const SweepResult& r);
std::string sweepMarkdown(const SweepResult& r);
std::string sweepCsv(const SweepResult& r);

}  // namespace specula
