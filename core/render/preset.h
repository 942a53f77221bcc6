#pragma once
/// Presets: saved RenderSettings as JSON (nlohmann-json). A preset may hold
/// any subset of the settings; what it leaves out keeps its current value,
/// and command-line flags applied afterwards override it.
///
/// Keys: width, height, depth, threads, spp, tile_size (integers); accel
/// (embree|kdtree|none), mip (off|nearest|trilinear|aniso|gl), specular
/// (phong|blinn), lighting (pixel|vertex), viewer (local|gl), fresnel (exact|schlick), shadow_through_glass
/// (opaque|tinted) (strings); headlight, cull_exact, cull_spot_cone, cull_back_facing (booleans); cull_threshold
/// (number in [0,1]); camera {eye, center, up: [x, y, z], fovy: number}; description (string, ignored by the renderer).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/render/settings.h"

namespace specula {

/// Applies the preset's keys to `s`. Unknown keys, wrong types and values
/// out of range throw specula::Error naming the key and `source`.
void applyPresetJson(const nlohmann::json& j, const std::string& source, RenderSettings& s);
/// Every setting as a preset.
nlohmann::json presetJson(const RenderSettings& s, const std::string& description = "");

/// Where presets named without a path are searched, in order: the folder
/// in $SPECULA_PRESET_DIR (or ~/.config/specula/presets), then the bundled
/// presets/ folder of the source tree.
std::vector<std::string> presetSearchPath();
/// A NAME (searched) or a FILE path (contains '/' or ends in .json) to a file path.
std::string resolvePreset(const std::string& nameOrFile);
/// Reads and applies a preset file. Throws specula::Error naming the file.
void loadPreset(const std::string& nameOrFile, RenderSettings& s);
/// The names of all presets found on the search path.
std::vector<std::string> listPresets();
/// The folder `specula preset save NAME` writes to.
std::string userPresetDir();

}  // namespace specula
