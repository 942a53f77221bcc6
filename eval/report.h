#pragma once
/// Timing records and scene summaries as JSON (contract fields: README, Outputs)
/// and as the readable tables the CLI prints.
#include <nlohmann/json.hpp>
#include <string>

#include "core/render/renderer.h"
#include "core/scene/loader.h"

namespace specula {

/// Fields: scene, width, height, settings{depth, accel, threads, ...},
/// stages_s{load, prepare, build, render, total}, rays{primary, shadow,
/// reflection, refraction, total}, mrays_per_s.
nlohmann::json timingJson(const std::string& sceneName, const RenderSettings& s, const StageTimes& t,
                          const RayCounts& rays, int threads);
std::string timingTable(const StageTimes& t, const RayCounts& rays);
nlohmann::json settingsJson(const RenderSettings& s, int threads);

/// Counts, bound, features and texture list of `specula info`.
nlohmann::json sceneInfoJson(const RenderScene& scene);
/// `specula info --json`: the above with what the load reported
/// (external_references, script_callbacks, not_traced).
nlohmann::json sceneInfoJson(const RenderScene& scene, const LoadReport& report);
std::string sceneInfoText(const RenderScene& scene);

}  // namespace specula
