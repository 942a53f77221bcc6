#include "core/settings.h"

#include "core/error.h"

#include <cmath>

namespace specula {

void RenderSettings::validate() const {
    auto range = [](const char* name, long v, long lo, long hi) {
        if (v < lo || v > hi)
            throw Error(std::string(name) + ": " + std::to_string(v) + " is out of range [" + std::to_string(lo) +
                        ", " + std::to_string(hi) + "]");
    };
    range("width", width, 1, kMaxImageSide);
    range("height", height, 1, kMaxImageSide);
    range("depth", depth, 0, kMaxDepth);
    range("threads", threads, 0, kMaxThreads);
    range("tile size", tileSize, 1, 1024);
    range("spp", spp, 1, kMaxSpp);
    if (!(cullThreshold >= 0.f && cullThreshold <= 1.f))
        throw Error("cull threshold: " + std::to_string(cullThreshold) + " is out of range [0, 1]");
    if (camera.fovyDeg && !(*camera.fovyDeg > 0.f && *camera.fovyDeg < 180.f))
        throw Error("fovy: " + std::to_string(*camera.fovyDeg) + " is out of range (0, 180) degrees");
    auto finite = [](const char* name, const auto& v) {
        if (v && !isFinite(*v)) throw Error(std::string(name) + ": not a finite vector");
    };
    finite("eye", camera.eye);
    finite("center", camera.center);
    finite("up", camera.up);
    if (camera.eye && camera.center && *camera.center == *camera.eye)
        throw Error("camera: eye and center are the same point");
    if (camera.up && length(*camera.up) == 0.f) throw Error("up: the zero vector has no direction");
}

const char* toString(SpecularModel m) { return m == SpecularModel::Phong ? "phong" : "blinn"; }
const char* toString(AccelKind a) {
    switch (a) {
    case AccelKind::Embree: return "embree";
    case AccelKind::KdTree: return "kdtree";
    case AccelKind::None: return "none";
    }
    return "?";
}
const char* toString(MipMode m) {
    switch (m) {
    case MipMode::Off: return "off";
    case MipMode::Nearest: return "nearest";
    case MipMode::Trilinear: return "trilinear";
    case MipMode::Aniso: return "aniso";
    }
    return "?";
}

const char* toString(FresnelModel m) { return m == FresnelModel::Exact ? "exact" : "schlick"; }
const char* toString(GlassShadows m) { return m == GlassShadows::Opaque ? "opaque" : "tinted"; }

FresnelModel parseFresnel(const std::string& s, const std::string& what) {
    if (s == "exact") return FresnelModel::Exact;
    if (s == "schlick") return FresnelModel::Schlick;
    throw Error(what + ": '" + s + "' is not one of exact, schlick");
}
GlassShadows parseGlassShadows(const std::string& s, const std::string& what) {
    if (s == "opaque") return GlassShadows::Opaque;
    if (s == "tinted") return GlassShadows::Tinted;
    throw Error(what + ": '" + s + "' is not one of opaque, tinted");
}

SpecularModel parseSpecular(const std::string& s, const std::string& what) {
    if (s == "phong") return SpecularModel::Phong;
    if (s == "blinn") return SpecularModel::Blinn;
    throw Error(what + ": '" + s + "' is not one of phong, blinn");
}
AccelKind parseAccel(const std::string& s, const std::string& what) {
    if (s == "embree") return AccelKind::Embree;
    if (s == "kdtree") return AccelKind::KdTree;
    if (s == "none") return AccelKind::None;
    throw Error(what + ": '" + s + "' is not one of embree, kdtree, none");
}
MipMode parseMip(const std::string& s, const std::string& what) {
    if (s == "off") return MipMode::Off;
    if (s == "nearest") return MipMode::Nearest;
    if (s == "trilinear") return MipMode::Trilinear;
    if (s == "aniso") return MipMode::Aniso;
    throw Error(what + ": '" + s + "' is not one of off, nearest, trilinear, aniso");
}

}  // namespace specula
