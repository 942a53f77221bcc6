#include "core/render/settings.h"

#include <cmath>

#include "core/base/error.h"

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
    if (!(minWeight >= 0.f && minWeight <= 1.f))
        throw Error("min weight: " + std::to_string(minWeight) + " is out of range [0, 1]");
    if (!(aaThreshold >= 0.f && aaThreshold <= 1.f))
        throw Error("aa threshold: " + std::to_string(aaThreshold) + " is out of range [0, 1]");
    range("aa depth", aaDepth, 0, kMaxAaDepth);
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
    if (!(time >= 0 && time <= kMaxSimulationTime))
        throw Error("time: " + std::to_string(time) + " is out of range [0, " +
                    std::to_string(long(kMaxSimulationTime)) + "] seconds");
}

}  // namespace specula
