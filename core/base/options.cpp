#include "core/base/options.h"

#include "core/base/error.h"

namespace specula {

const char* toString(SpecularModel m) {
    return m == SpecularModel::Phong ? "phong" : "blinn";
}
const char* toString(AccelKind a) {
    switch (a) {
        case AccelKind::Embree:
            return "embree";
        case AccelKind::KdTree:
            return "kdtree";
        case AccelKind::None:
            return "none";
    }
    return "?";
}
const char* toString(MipMode m) {
    switch (m) {
        case MipMode::Off:
            return "off";
        case MipMode::Nearest:
            return "nearest";
        case MipMode::Trilinear:
            return "trilinear";
        case MipMode::Aniso:
            return "aniso";
        case MipMode::Gl:
            return "gl";
    }
    return "?";
}

const char* toString(FresnelModel m) {
    return m == FresnelModel::Exact ? "exact" : "schlick";
}
const char* toString(GlassShadows m) {
    return m == GlassShadows::Opaque ? "opaque" : "tinted";
}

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
const char* toString(AlphaShadows m) {
    return m == AlphaShadows::Opaque ? "opaque" : "transmit";
}
AlphaShadows parseAlphaShadows(const std::string& s, const std::string& what) {
    if (s == "opaque") return AlphaShadows::Opaque;
    if (s == "transmit") return AlphaShadows::Transmit;
    throw Error(what + ": '" + s + "' is not one of opaque, transmit");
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
    if (s == "gl") return MipMode::Gl;
    throw Error(what + ": '" + s + "' is not one of off, nearest, trilinear, aniso, gl");
}

const char* toString(AaMode m) {
    return m == AaMode::Fixed ? "fixed" : "adaptive";
}
AaMode parseAa(const std::string& s, const std::string& what) {
    if (s == "fixed") return AaMode::Fixed;
    if (s == "adaptive") return AaMode::Adaptive;
    throw Error(what + ": '" + s + "' is not one of fixed, adaptive");
}

const char* toString(LightingAt m) {
    return m == LightingAt::Pixel ? "pixel" : "vertex";
}
LightingAt parseLighting(const std::string& s, const std::string& what) {
    if (s == "pixel") return LightingAt::Pixel;
    if (s == "vertex") return LightingAt::Vertex;
    throw Error(what + ": '" + s + "' is not one of pixel, vertex");
}

const char* toString(ViewerModel m) {
    return m == ViewerModel::Local ? "local" : "gl";
}
ViewerModel parseViewer(const std::string& s, const std::string& what) {
    if (s == "local") return ViewerModel::Local;
    if (s == "gl") return ViewerModel::Gl;
    throw Error(what + ": '" + s + "' is not one of local, gl");
}

const char* toString(TexgenAt m) {
    return m == TexgenAt::Hit ? "hit" : "vertex";
}
TexgenAt parseTexgen(const std::string& s, const std::string& what) {
    if (s == "hit") return TexgenAt::Hit;
    if (s == "vertex") return TexgenAt::Vertex;
    throw Error(what + ": '" + s + "' is not one of hit, vertex");
}

const char* toString(InstancingMode m) {
    return m == InstancingMode::Auto ? "auto" : "off";
}
InstancingMode parseInstancing(const std::string& s, const std::string& what) {
    if (s == "auto") return InstancingMode::Auto;
    if (s == "off") return InstancingMode::Off;
    throw Error(what + ": '" + s + "' is not one of auto, off");
}

}  // namespace specula
