#pragma once
/// `specula render --budget-ms B` and the workbench's time budget: the settings
/// predicted to give the least error within B milliseconds on this scene and
/// machine (docs/performance.md, "How the budget chooses").
///
/// The candidate space is data (BudgetSpace): the values of each varied
/// setting, crossed; a setting the scene cannot use is not varied (depth
/// without mirrors or glass, mip without textures, the culling threshold
/// with one light).
/// The calibration renders every candidate at a low resolution (a quarter
/// of each side) and the adaptive-antialiasing and 1-spp candidates also at
/// half of each side; it measures each one's CPU milliseconds (the workers' thread
/// time over its tiles, which the machine's load does not stretch), its rays
/// and its RMSE against a high-quality render at the quarter size. A least-
/// squares cost per pixel and per ray (BudgetCostModel) and the rays
/// extrapolated to the full size (extrapolateRays) predict each candidate's
/// full-size CPU time; that is cached per scene content, settings and
/// machine (budgetCacheDir()). What the cache cannot hold is the load: before
/// each choice a probe renders the cheapest candidate at the full size and
/// its wall time per predicted CPU millisecond converts every prediction to
/// wall-clock time now (BudgetProbe).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/render/renderer.h"

namespace specula {

/// One point of the candidate space: the settings the budget may change.
struct BudgetCandidate {
    int depth = 2;
    int spp = 1;
    MipMode mip = MipMode::Off;
    float cullThreshold = 0;
    float minWeight = 0;
    AaMode aa = AaMode::Fixed;  // Adaptive: aaThreshold and aaDepth apply, spp does not
    float aaThreshold = 0.1f;
    int aaDepth = 2;
};
bool operator==(const BudgetCandidate& a, const BudgetCandidate& b);

/// One way to sample a pixel: a fixed pattern of `spp`, or adaptive
/// antialiasing with its threshold and depth.
struct BudgetSampling {
    AaMode aa = AaMode::Fixed;
    int spp = 1;
    float aaThreshold = 0.1f;
    int aaDepth = 2;
};

/// The values each setting may take; candidates are their cross product,
/// except that min weights above 0 are only crossed with depths of at least
/// 2 (a shallower path has too little weight to cut).
struct BudgetSpace {
    std::vector<int> depths;
    std::vector<float> minWeights;
    std::vector<BudgetSampling> samplings;
    std::vector<MipMode> mips;
    std::vector<float> cullThresholds;
};
/// The space for a scene: each axis reduced to the base setting's value where
/// the scene does not use it.
BudgetSpace budgetSpaceFor(const RenderScene& scene, const RenderSettings& base);
std::vector<BudgetCandidate> budgetCandidates(const BudgetSpace& space);
/// `base` with the candidate's settings.
RenderSettings applyCandidate(RenderSettings base, const BudgetCandidate& c);
nlohmann::json candidateJson(const BudgetCandidate& c);
std::string candidateText(const BudgetCandidate& c);

/// The choice among candidates of predicted cost `costMs` and error `error`:
/// the least error among those within the budget; equal errors go to the
/// cheaper, then to the lower index. When none fits, the cheapest (lower
/// index on a tie) with `fits` false and a warning.
struct BudgetChoice {
    size_t index = 0;
    bool fits = true;
    std::string warning;
};
BudgetChoice chooseWithinBudget(const std::vector<double>& costMs, const std::vector<double>& error, double budgetMs);

/// FNV-1a 64 of everything in the render scene that can change an image.
uint64_t sceneContentHash(const RenderScene& scene);

/// One timed calibration render: its size, texture mode, rays and CPU milliseconds.
struct BudgetCostSample {
    MipMode mip = MipMode::Off;
    double pixels = 0;
    RayCounts rays;
    double ms = 0;
    bool adaptive = false;  // adaptive antialiasing: its corner grid costs per pixel beyond the rays
};
/// CPU ms = fixed + perPixel * pixels (+ perAdaptivePixel * pixels when adaptive)
///   + perPrimary * primary + perShadow * shadow + perSecondary * secondary
///   + perTexturedRay[mip] * (primary + secondary);
/// secondary counts reflection, refraction and transparent rays.
struct BudgetCostModel {
    bool ok = false;
    double fixed = 0, perPixel = 0, perPrimary = 0, perShadow = 0, perSecondary = 0;
    double perTexturedRay[4] = {0, 0, 0, 0};  // by MipMode: off, nearest, trilinear, aniso
    double perAdaptivePixel = 0;
    double at(MipMode mip, double pixels, const RayCounts& rays, bool adaptive = false) const;
};
/// The least-squares fit over `samples`; columns that are zero everywhere
/// (or, for the pixels, the same everywhere) are left out. `ok` is false when
/// the system is singular or a cost per pixel or per ray comes out negative.
BudgetCostModel fitCostModel(const std::vector<BudgetCostSample>& samples);

/// A candidate's rays at `pixels`, from its rays `a` at `pixelsA` and, when
/// `b` is given, `b` at a second size `pixelsB` (pixelsA < pixelsB < pixels).
/// With one size, every count in proportion to the pixels. With two (adaptive
/// antialiasing, whose refined samples follow edges, which grow slower than
/// the area), each count grows as pixels^e, e measured between the two sizes;
/// the primaries beyond one per pixel (the corner samples) grow so, the
/// one per pixel with the pixels. Rounded to whole rays.
RayCounts extrapolateRays(const RayCounts& a, double pixelsA, const RayCounts* b, double pixelsB, double pixels);

struct BudgetCalibration {
    std::string key;   // the cache key: scene hash, settings, machine
    std::string file;  // the cache file
    bool cached = false;
    double seconds = 0;  // what calibrating took (0 when read from the cache)
    int lowWidth = 0, lowHeight = 0;
    int halfWidth = 0, halfHeight = 0;  // 0 when the image is too small for a second size
    std::vector<BudgetCandidate> candidates;
    std::vector<double> lowMs;  // per candidate, CPU ms at the low resolution, as measured (one run)
    /// The same from the fitted cost model; empty when the fit failed.
    std::vector<double> modelMs;
    std::vector<double> error;    // RMSE against the reference at the low resolution
    std::vector<RayCounts> rays;  // per candidate, at the low resolution
    /// Per candidate at the half size: CPU ms (-1 when not rendered there) and rays.
    std::vector<double> halfMs;
    std::vector<RayCounts> halfRays;
    BudgetCostModel model;
    double fixedMs = 0, pixelRatio = 1;  // the model's fixed CPU ms; full pixels / low pixels
    std::vector<double> fullCpuMs;       // predicted full-size CPU ms per candidate
    /// Predicted full-size render CPU milliseconds per candidate (fullCpuMs).
    std::vector<double> predictedMs() const;
};

/// The load now, measured just before the choice (never cached): the
/// cheapest candidate rendered at the full size, alternately as it is and
/// with every tile traced twice, `runs` times each. The difference of the two
/// median wall times per predicted CPU millisecond is the wall per CPU ms
/// (about 1/threads on an idle machine, more when other processes take the
/// cores; never below 3/4 of 1/threads: the model overpredicts CPU by up to
/// a quarter, so a probe that seems faster than that is noise); what remains of the single frame is a frame's
/// fixed wall cost (waking the workers, waiting for the last tile).
struct BudgetProbe {
    size_t candidate = 0;
    int runs = 0, threads = 1;
    double wallMs = 0;        // median wall time of the frame
    double doubleWallMs = 0;  // median wall time of the frame with every tile twice (0: not measured)
    double cpuMs = 0;         // median measured CPU time of the frame
    double modelCpuMs = 0;    // the calibration's prediction for it
    double dispatchMs = 0;    // median wall time of an empty parallelFor on the pool
    double wallPerCpu() const;
    /// Without doubleWallMs: the dispatch.
    double fixedWallMs() const;
};
/// Predicted wall milliseconds: the fixed wall cost plus each CPU prediction times the wall per CPU
/// millisecond (the CPU predictions themselves when there was no probe).
std::vector<double> predictWallMs(const std::vector<double>& cpuMs, const BudgetProbe& probe);

/// A budget render: the choice, what it predicted and what it measured.
struct BudgetResult {
    double budgetMs = 0;
    BudgetCalibration calibration;
    BudgetProbe probe;
    BudgetChoice choice;
    BudgetCandidate chosen;
    double predictedMs = 0, predictedError = 0, measuredMs = 0;
    double predictedCpuMs = 0, measuredCpuMs = 0;  // CPU of the render's process (the CLI fills it in)
    double loadAverage = -1;                       // /proc/loadavg's 1-minute figure at the choice; -1 when unknown
    RenderSettings settings;                       // what was rendered
};
/// Least squares of `ms` on each candidate's rays: a fixed part, cost per
/// primary, per shadow, per secondary ray, and per primary + secondary ray
/// for each mip mode other than off (textured hits cost more). Columns that
/// are zero everywhere are left out. Returns the fitted times, or an empty
/// vector when the system is singular or a fitted cost is negative.
std::vector<double> fitRayCosts(const std::vector<BudgetCandidate>& candidates, const std::vector<RayCounts>& rays,
                                const std::vector<double>& ms);

/// `$SPECULA_CACHE_DIR`, else `$XDG_CACHE_HOME/specula`, else `~/.cache/specula`; then `/budget`.
std::string budgetCacheDir();
/// The key: the scene content hash, every setting the budget does not vary
/// (width, height, threads of `pool`, accel, ...), the candidate space and the machine.
std::string budgetCacheKey(const RenderScene& scene, const RenderSettings& s, int threads, const BudgetSpace& space);

/// Reads the calibration from `cacheDir` when a file with the same key is
/// there, else measures it on `pool` and writes it. Throws specula::Error
/// when the folder cannot be written.
BudgetCalibration calibrateBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                                  ThreadPool& pool, const std::string& cacheDir);
/// Calibrates (or reads the cache), probes the load and picks: `result` gets everything but measuredMs.
/// `previewScale` > 1: the render is preceded by a preview at 1/previewScale of each side within
/// the same budget (the workbench), whose predicted time is added to each candidate's.
BudgetResult chooseForBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                             ThreadPool& pool, double budgetMs, const std::string& cacheDir, int previewScale = 0);

/// The timings JSON fields: budget_ms, predicted_ms, measured_ms, predicted_error,
/// predicted_cpu_ms, chosen{...}, budget_fits, budget_warning, budget_calibration{...},
/// budget_probe{...}, load_average.
void addBudgetJson(nlohmann::json& j, const BudgetResult& r);
/// The stdout line.
std::string budgetLine(const BudgetResult& r);

}  // namespace specula
