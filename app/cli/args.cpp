#include "app/cli/args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "core/base/error.h"
#include "core/render/preset.h"
#include "core/scene/graph_counts.h"
#include "core/scene/loader.h"

namespace specula::cli {

Args parseArgs(int argc, char** argv, int first, const VerbSpec& verb) {
    Args a;
    for (int i = first; i < argc; ++i) {
        std::string s = argv[i];
        if (isHelpFlag(s)) {
            a.help = true;
            return a;
        }
        if (s.size() > 2 && s.compare(0, 2, "--") == 0) {
            std::string value;
            bool inlineValue = false;
            size_t eq = s.find('=');
            if (eq != std::string::npos) {
                value = s.substr(eq + 1);
                s = s.substr(0, eq);
                inlineValue = true;
            }
            const FlagSpec* f = verb.find(s);
            if (!f) throw Error(s + ": unknown flag (`specula " + verb.name + " --help` lists them)");
            if (f->kind == FlagKind::Switch) {
                if (inlineValue) throw Error(s + ": takes no value");
                a.switches.insert(s);
                continue;
            }
            if (!inlineValue) {
                if (i + 1 >= argc) throw Error(s + ": needs a value (" + s + " " + f->value + ")");
                value = argv[++i];
            }
            if (f->kind == FlagKind::Repeated)
                a.repeated[s].push_back(value);
            else
                a.values[s] = value;
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

const VerbSpec& verbFlags(const std::string& name) {
    const VerbSpec* v = findVerb(name);
    if (!v) throw std::logic_error("no flag table for verb '" + name + "'");
    return *v;
}

bool printHelp(const Args& a, const VerbSpec& verb) {
    if (a.help) std::cout << verbHelp(verb);
    return a.help;
}

int parseInt(const std::string& flag, const std::string& text, long lo, long hi) {
    errno = 0;
    char* end = nullptr;
    long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE) throw Error(flag + ": '" + text + "' is not an integer");
    if (v < lo || v > hi)
        throw Error(flag + ": " + text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
}

float parseFloat(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    float v = std::strtof(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw Error(flag + ": '" + text + "' is not a finite number");
    return v;
}

/// "X,Y,Z" in double: camera positions far from the origin keep their digits.
Vec3d parsePoint(const std::string& flag, const std::string& text) {
    std::stringstream ss(text);
    std::string part;
    double v[3];
    int n = 0;
    while (std::getline(ss, part, ',')) {
        if (n == 3) throw Error(flag + ": '" + text + "' needs exactly three numbers X,Y,Z");
        char* end = nullptr;
        v[n++] = std::strtod(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(v[n - 1]))
            throw Error(flag + ": '" + part + "' is not a finite number");
    }
    if (n != 3) throw Error(flag + ": '" + text + "' needs exactly three numbers X,Y,Z");
    return {v[0], v[1], v[2]};
}

Vec3 parseVec3(const std::string& flag, const std::string& text) {
    return parsePoint(flag, text).toFloat();
}

void applyRenderFlags(const Args& a, RenderSettings& s) {
    // The preset first, so every other flag overrides it.
    if (auto v = a.get("--preset")) loadPreset(*v, s);
    if (auto v = a.get("--width")) s.width = parseInt("--width", *v, 1, kMaxImageSide);
    if (auto v = a.get("--height")) s.height = parseInt("--height", *v, 1, kMaxImageSide);
    if (auto v = a.get("--depth")) s.depth = parseInt("--depth", *v, 0, kMaxDepth);
    if (auto v = a.get("--threads")) s.threads = parseInt("--threads", *v, 0, kMaxThreads);
    if (auto v = a.get("--tile")) s.tileSize = parseInt("--tile", *v, 1, 1024);
    if (auto v = a.get("--spp")) s.spp = parseInt("--spp", *v, 1, kMaxSpp);
    if (auto v = a.get("--eye")) s.camera.eye = parsePoint("--eye", *v);
    if (auto v = a.get("--center")) s.camera.center = parsePoint("--center", *v);
    if (auto v = a.get("--up")) s.camera.up = parseVec3("--up", *v);
    if (auto v = a.get("--fovy")) s.camera.fovyDeg = parseFloat("--fovy", *v);
    if (auto v = a.get("--specular")) s.specular = parseSpecular(*v, "--specular");
    if (auto v = a.get("--lighting")) s.lighting = parseLighting(*v, "--lighting");
    if (auto v = a.get("--viewer")) s.viewer = parseViewer(*v, "--viewer");
    if (auto v = a.get("--texgen")) s.texgen = parseTexgen(*v, "--texgen");
    if (auto v = a.get("--accel")) s.accel = parseAccel(*v, "--accel");
    if (auto v = a.get("--mip")) s.mip = parseMip(*v, "--mip");
    if (auto v = a.get("--fresnel")) s.fresnel = parseFresnel(*v, "--fresnel");
    if (auto v = a.get("--shadow-through-glass")) s.glassShadows = parseGlassShadows(*v, "--shadow-through-glass");
    if (auto v = a.get("--shadow-through-alpha")) s.alphaShadows = parseAlphaShadows(*v, "--shadow-through-alpha");
    if (auto v = a.get("--instancing")) s.instancing = parseInstancing(*v, "--instancing");
    if (a.has("--no-headlight")) s.headlight = false;
    if (a.has("--no-cull")) s.cullExact = false;
    if (a.has("--no-cull-spot")) s.cullSpotCone = false;
    if (a.has("--no-cull-back-facing")) s.cullBackFacing = false;
    if (auto v = a.get("--cull-threshold")) s.cullThreshold = parseFloat("--cull-threshold", *v);
    if (auto v = a.get("--min-weight")) s.minWeight = parseFloat("--min-weight", *v);
    if (auto v = a.get("--aa")) s.aa = parseAa(*v, "--aa");
    if (auto v = a.get("--aa-threshold")) s.aaThreshold = parseFloat("--aa-threshold", *v);
    if (auto v = a.get("--aa-depth")) s.aaDepth = parseInt("--aa-depth", *v, 0, kMaxAaDepth);
    // A load option, not a render setting: every verb that loads a scene
    // takes the render flags, so it is read here (only ever switched on).
    if (a.has("--allow-external-refs")) setAllowExternalRefsDefault(true);
    // Also a load option: the flattening budget every extraction checks.
    if (auto v = a.get("--memory-budget-mb")) {
        char* end = nullptr;
        const double mb = std::strtod(v->c_str(), &end);
        if (v->empty() || *end != '\0' || !(mb > 0 && mb < 1e12))
            throw Error("--memory-budget-mb: '" + *v + "' is not a positive number of megabytes");
        setMemoryBudgetDefault(uint64_t(std::llround(mb * 1e6)));
    }
    if (auto v = a.get("--time")) {
        char* end = nullptr;
        s.time = std::strtod(v->c_str(), &end);
        if (v->empty() || *end != '\0' || !std::isfinite(s.time) || s.time < 0 || s.time > kMaxSimulationTime)
            throw Error("--time: '" + *v + "' is not a number of seconds in [0, " +
                        std::to_string(long(kMaxSimulationTime)) + "]");
    }
    s.validate();
}

}  // namespace specula::cli
