#pragma once
/// `specula bench SCENE --culling`: what each shadow-ray culling rule saves
/// ("model only what a scene requires"), measured side by side.
///
/// The scene is prepared once (extraction and BVH do not depend on culling),
/// then every configuration renders it: no culling at all, each exact rule
/// alone, all exact rules (the default), and the exact rules plus the
/// approximate threshold at each value asked for. One unmeasured render per
/// configuration gives its image and ray counts, then `repeat` measured
/// renders, interleaved across configurations. Each row reports the render
/// time (median, min, max), the shadow rays cast, the rays and the render
/// time saved against the no-culling row, the shadow rays each rule skipped
/// (RayCounts::culled*), and the image against the no-culling image: exact
/// rules must give identical bytes, the threshold's error is measured.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/bench.h"
#include "eval/image_compare.h"

namespace specula {

struct CullingRow {
    std::string label;
    RenderSettings settings;
    bool exact = true;  // only exact rules: the image must not change
    BenchStat render;
    RayCounts rays;
    double raysSaved = 0;     // shadow rays: no-culling row's minus this row's
    double secondsSaved = 0;  // render median: no-culling row's minus this row's
    ImageError error;         // against the no-culling image (float colour)
    bool identical8 = false;  // the 8-bit images are the same bytes
};

struct CullingReport {
    MachineInfo machine;
    std::string scene;
    int threads = 1;
    int repeat = 0;
    double loadBefore = -1, loadAfter = -1;
    std::string command;
    std::vector<CullingRow> rows;  // rows[0] is the no-culling baseline
};

struct CullingOptions {
    std::string scene;
    RenderSettings base;  // resolution, depth, accelerator, threads, ...
    std::vector<float> thresholds{0.01f, 0.05f, 0.1f};
    int repeat = 5;
    std::string command;
    std::function<void(const std::string&)> progress;
    /// A row per value: the exact rules plus --min-weight (secondary rays
    /// cut, RayCounts::cutMinWeight); none by default.
    std::vector<float> minWeights;
};

/// Throws specula::Error (unreadable scene, bad option).
CullingReport runCullingBench(const CullingOptions& options);

std::string cullingMarkdown(const CullingReport& r);
std::string cullingCsv(const CullingReport& r);
nlohmann::json cullingJson(const CullingReport& r);

}  // namespace specula
