#pragma once
/// `specula render --budget-ms B` and the workbench's time budget: the settings
/// predicted to give the least error within B milliseconds on this scene and
/// machine (docs/performance.md, "How the budget chooses").
///
/// The candidate space is data (BudgetSpace): the values of each varied
/// setting, crossed; a setting the scene cannot use is not varied (depth
/// without mirrors or glass, mip without textures, the culling threshold
/// with one light). The calibration renders every candidate at a low
/// resolution (a quarter of each side), times it (fastest of two runs) and
/// measures its RMSE against a high-quality render at that resolution; one
/// render of the cheapest candidate at the full size fits the affine model
/// full_ms = F + (low_ms - F) * pixel ratio. It is cached per scene content,
/// settings and machine (budgetCacheDir()).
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

struct BudgetCalibration {
    std::string key;   // the cache key: scene hash, settings, machine
    std::string file;  // the cache file
    bool cached = false;
    double seconds = 0;  // what calibrating took (0 when read from the cache)
    int lowWidth = 0, lowHeight = 0;
    std::vector<BudgetCandidate> candidates;
    std::vector<double> lowMs;  // per candidate, at the low resolution, as measured (one run)
    /// The same from the fitted cost per ray (fitRayCosts); empty when the fit failed.
    std::vector<double> modelMs;
    std::vector<double> error;    // RMSE against the reference at the low resolution
    std::vector<RayCounts> rays;  // per candidate, at the low resolution
    double fixedMs = 0, pixelRatio = 1;
    /// Predicted full-size render milliseconds per candidate.
    std::vector<double> predictedMs() const;
};

/// A budget render: the choice, what it predicted and what it measured.
struct BudgetResult {
    double budgetMs = 0;
    BudgetCalibration calibration;
    BudgetChoice choice;
    BudgetCandidate chosen;
    double predictedMs = 0, predictedError = 0, measuredMs = 0;
    RenderSettings settings;  // what was rendered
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
/// Calibrates (or reads the cache) and picks: `result` gets everything but measuredMs.
BudgetResult chooseForBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                             ThreadPool& pool, double budgetMs, const std::string& cacheDir);

/// The timings JSON fields: budget_ms, predicted_ms, measured_ms, predicted_error,
/// chosen{depth, spp, mip, cull_threshold}, fits, warning, calibration{...}.
void addBudgetJson(nlohmann::json& j, const BudgetResult& r);
/// The stdout line.
std::string budgetLine(const BudgetResult& r);

}  // namespace specula
