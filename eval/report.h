#pragma once
/// Timing records and scene summaries as JSON (contract fields: README, Outputs)
/// and as the readable tables the CLI prints.
#include <nlohmann/json.hpp>
#include <string>

#include "core/render/memory.h"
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

struct GraphCounts;  // core/scene/graph_counts.h
/// Adds the sharing counts to `info`'s `counts` (`specula info --json`):
/// triangles_drawn, triangles_unique, drawables_drawn, drawables_unique,
/// instances, shared_subgraphs, instances_nested.
void addSharingJson(nlohmann::json& info, const GraphCounts& c);

/// The timings' `memory` object: geometry_bytes, bvh_bytes, texture_bytes,
/// framebuffer_bytes, accounted_bytes (their sum), peak_rss_bytes
/// (docs/performance.md, "Memory").
nlohmann::json memoryJson(const MemoryUsage& m);
/// The timings' `instancing` object: what instancing made of the shared
/// geometry (docs/rendering-model.md, "Instances").
nlohmann::json instancingJson(const RenderScene& scene);
/// "memory     geometry 1.20 MB  bvh ...  peak RSS 80.1 MB", for the CLI's table.
std::string memoryLine(const MemoryUsage& m);

}  // namespace specula
