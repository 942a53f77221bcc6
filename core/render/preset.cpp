#include "core/render/preset.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/base/error.h"

#ifndef SPECULA_BUNDLED_PRESETS
#define SPECULA_BUNDLED_PRESETS "presets"
#endif

namespace specula {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* typeName(const json& v) {
    return v.type_name();
}

struct Reader {
    const std::string& source;
    std::string at(const std::string& key) const { return source + ": key '" + key + "'"; }

    long integer(const json& v, const std::string& key, long lo, long hi) const {
        if (!v.is_number_integer())
            throw Error(at(key) + ": expected an integer, got " + std::string(typeName(v)) + " " + v.dump());
        long x = v.get<long>();
        if (x < lo || x > hi)
            throw Error(at(key) + ": " + std::to_string(x) + " is out of range [" + std::to_string(lo) + ", " +
                        std::to_string(hi) + "]");
        return x;
    }
    std::string string(const json& v, const std::string& key) const {
        if (!v.is_string()) throw Error(at(key) + ": expected a string, got " + std::string(typeName(v)));
        return v.get<std::string>();
    }
    bool boolean(const json& v, const std::string& key) const {
        if (!v.is_boolean()) throw Error(at(key) + ": expected true or false, got " + std::string(typeName(v)));
        return v.get<bool>();
    }
    float number(const json& v, const std::string& key) const {
        if (!v.is_number()) throw Error(at(key) + ": expected a number, got " + std::string(typeName(v)));
        return v.get<float>();
    }
    Vec3 vec3(const json& v, const std::string& key) const {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
            throw Error(at(key) + ": expected [x, y, z] numbers, got " + v.dump());
        return {v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
    }
    Vec3d point(const json& v, const std::string& key) const {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
            throw Error(at(key) + ": expected [x, y, z] numbers, got " + v.dump());
        return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    }
};

}  // namespace

void applyPresetJson(const json& j, const std::string& source, RenderSettings& s) {
    if (!j.is_object()) throw Error(source + ": a preset must be a JSON object, got " + std::string(j.type_name()));
    Reader r{source};
    RenderSettings out = s;
    for (const auto& [key, v] : j.items()) {
        if (key == "width")
            out.width = int(r.integer(v, key, 1, kMaxImageSide));
        else if (key == "height")
            out.height = int(r.integer(v, key, 1, kMaxImageSide));
        else if (key == "depth")
            out.depth = int(r.integer(v, key, 0, kMaxDepth));
        else if (key == "threads")
            out.threads = int(r.integer(v, key, 0, kMaxThreads));
        else if (key == "spp")
            out.spp = int(r.integer(v, key, 1, kMaxSpp));
        else if (key == "tile_size")
            out.tileSize = int(r.integer(v, key, 1, 1024));
        else if (key == "accel")
            out.accel = parseAccel(r.string(v, key), r.at(key));
        else if (key == "mip")
            out.mip = parseMip(r.string(v, key), r.at(key));
        else if (key == "specular")
            out.specular = parseSpecular(r.string(v, key), r.at(key));
        else if (key == "fresnel")
            out.fresnel = parseFresnel(r.string(v, key), r.at(key));
        else if (key == "lighting")
            out.lighting = parseLighting(r.string(v, key), r.at(key));
        else if (key == "viewer")
            out.viewer = parseViewer(r.string(v, key), r.at(key));
        else if (key == "texgen")
            out.texgen = parseTexgen(r.string(v, key), r.at(key));
        else if (key == "shadow_through_glass")
            out.glassShadows = parseGlassShadows(r.string(v, key), r.at(key));
        else if (key == "shadow_through_alpha")
            out.alphaShadows = parseAlphaShadows(r.string(v, key), r.at(key));
        else if (key == "instancing")
            out.instancing = parseInstancing(r.string(v, key), r.at(key));
        else if (key == "headlight")
            out.headlight = r.boolean(v, key);
        else if (key == "cull_exact")
            out.cullExact = r.boolean(v, key);
        else if (key == "cull_spot_cone")
            out.cullSpotCone = r.boolean(v, key);
        else if (key == "cull_back_facing")
            out.cullBackFacing = r.boolean(v, key);
        else if (key == "cull_threshold")
            out.cullThreshold = r.number(v, key);
        else if (key == "min_weight")
            out.minWeight = r.number(v, key);
        else if (key == "aa")
            out.aa = parseAa(r.string(v, key), r.at(key));
        else if (key == "aa_threshold")
            out.aaThreshold = r.number(v, key);
        else if (key == "aa_depth")
            out.aaDepth = int(r.integer(v, key, 0, kMaxAaDepth));
        else if (key == "time") {
            if (!v.is_number()) throw Error(r.at(key) + ": expected a number of seconds");
            out.time = v.get<double>();
        } else if (key == "description")
            r.string(v, key);
        else if (key == "camera") {
            if (!v.is_object()) throw Error(r.at(key) + ": expected an object {eye, center, up, fovy}");
            for (const auto& [ck, cv] : v.items()) {
                std::string k = "camera." + ck;
                if (ck == "eye")
                    out.camera.eye = r.point(cv, k);
                else if (ck == "center")
                    out.camera.center = r.point(cv, k);
                else if (ck == "up")
                    out.camera.up = r.vec3(cv, k);
                else if (ck == "fovy")
                    out.camera.fovyDeg = r.number(cv, k);
                else
                    throw Error(r.at(k) + ": unknown key (expected eye, center, up, fovy)");
            }
        } else {
            throw Error(r.at(key) + ": unknown key");
        }
    }
    try {
        out.validate();
    } catch (const Error& e) {
        throw Error(source + ": " + e.what());
    }
    s = out;
}

json presetJson(const RenderSettings& s, const std::string& description) {
    json j;
    if (!description.empty()) j["description"] = description;
    j["width"] = s.width;
    j["height"] = s.height;
    j["depth"] = s.depth;
    j["threads"] = s.threads;
    j["spp"] = s.spp;
    j["tile_size"] = s.tileSize;
    j["accel"] = toString(s.accel);
    j["mip"] = toString(s.mip);
    j["specular"] = toString(s.specular);
    j["fresnel"] = toString(s.fresnel);
    j["lighting"] = toString(s.lighting);
    j["viewer"] = toString(s.viewer);
    j["texgen"] = toString(s.texgen);
    j["shadow_through_glass"] = toString(s.glassShadows);
    j["shadow_through_alpha"] = toString(s.alphaShadows);
    j["headlight"] = s.headlight;
    j["cull_exact"] = s.cullExact;
    j["cull_spot_cone"] = s.cullSpotCone;
    j["cull_back_facing"] = s.cullBackFacing;
    j["cull_threshold"] = s.cullThreshold;
    j["min_weight"] = s.minWeight;
    j["aa"] = toString(s.aa);
    j["aa_threshold"] = s.aaThreshold;
    j["aa_depth"] = s.aaDepth;
    if (s.time != 0) j["time"] = s.time;
    if (s.instancing != InstancingMode::Auto) j["instancing"] = toString(s.instancing);
    json cam = json::object();
    auto v3 = [](Vec3 v) { return json::array({v.x, v.y, v.z}); };
    auto p3 = [](Vec3d v) { return json::array({v.x, v.y, v.z}); };
    if (s.camera.eye) cam["eye"] = p3(*s.camera.eye);
    if (s.camera.center) cam["center"] = p3(*s.camera.center);
    if (s.camera.up) cam["up"] = v3(*s.camera.up);
    if (s.camera.fovyDeg) cam["fovy"] = *s.camera.fovyDeg;
    if (!cam.empty()) j["camera"] = cam;
    return j;
}

std::string userPresetDir() {
    if (const char* d = std::getenv("SPECULA_PRESET_DIR")) return d;
    const char* home = std::getenv("HOME");
    return std::string(home ? home : ".") + "/.config/specula/presets";
}

std::vector<std::string> presetSearchPath() {
    return {userPresetDir(), SPECULA_BUNDLED_PRESETS};
}

std::string resolvePreset(const std::string& nameOrFile) {
    bool isFile = nameOrFile.find('/') != std::string::npos ||
                  (nameOrFile.size() > 5 && nameOrFile.compare(nameOrFile.size() - 5, 5, ".json") == 0);
    if (isFile) return nameOrFile;
    for (const auto& dir : presetSearchPath()) {
        fs::path p = fs::path(dir) / (nameOrFile + ".json");
        std::error_code ec;
        if (fs::is_regular_file(p, ec)) return p.string();
    }
    std::string names;
    for (const auto& n : listPresets()) names += (names.empty() ? "" : ", ") + n;
    throw Error("preset '" + nameOrFile + "' not found (known: " + names + ")");
}

void loadPreset(const std::string& nameOrFile, RenderSettings& s) {
    std::string path = resolvePreset(nameOrFile);
    std::ifstream f(path);
    if (!f) throw Error(path + ": cannot open preset");
    std::stringstream ss;
    ss << f.rdbuf();
    json j = json::parse(ss.str(), nullptr, false);
    if (j.is_discarded()) {
        // Re-parse with exceptions on to get the position of the syntax error.
        try {
            (void)json::parse(ss.str());
        } catch (const json::parse_error& e) {
            throw Error(path + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
        }
        throw Error(path + ": invalid JSON");
    }
    applyPresetJson(j, path, s);
}

std::vector<std::string> listPresets() {
    std::set<std::string> names;
    for (const auto& dir : presetSearchPath()) {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".json") names.insert(e.path().stem().string());
    }
    return {names.begin(), names.end()};
}

}  // namespace specula
