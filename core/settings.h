#pragma once
/// RenderSettings: the one settings struct. Command-line flags, presets and
/// the GUI's widgets all read and write this; the renderer only reads it.
#include "core/vec.h"

#include <optional>
#include <string>

namespace specula {

enum class SpecularModel { Phong, Blinn };
enum class AccelKind { Embree, KdTree, None };
enum class MipMode { Off, Nearest, Trilinear, Aniso };
enum class FresnelModel { Exact, Schlick };
/// How shadow rays treat dielectrics: `Opaque` blocks, `Tinted` passes
/// straight through, multiplied by transmissiveColor at every crossing.
enum class GlassShadows { Opaque, Tinted };

/// A camera given by the user (flags, presets, the GUI), in world
/// coordinates: positions in double so that a scene far from the origin can
/// be looked at as precisely as one at it.
struct CameraOverride {
    std::optional<Vec3d> eye, center;
    std::optional<Vec3> up;
    std::optional<float> fovyDeg;
};

struct RenderSettings {
    int width = 510;   // the thesis's resolution
    int height = 302;
    int depth = 2;     // bounces after the primary hit (the thesis's default)
    int threads = 0;   // 0: all hardware threads
    SpecularModel specular = SpecularModel::Phong;
    AccelKind accel = AccelKind::Embree;
    MipMode mip = MipMode::Off;
    FresnelModel fresnel = FresnelModel::Exact;
    GlassShadows glassShadows = GlassShadows::Opaque;
    bool headlight = true;
    CameraOverride camera;
    int tileSize = 16;
    /// Samples per pixel on a fixed Hammersley pattern (deterministic): 1 = pixel centre.
    int spp = 1;
    /// Exact culling: no shadow ray for a light outside its spot cone or
    /// behind the surface (the image is the same either way).
    bool cullExact = true;
    /// The exact rules one by one (each applies only while cullExact is on):
    /// a light outside its spot cone, a light behind the surface (N.L <= 0).
    bool cullSpotCone = true;
    bool cullBackFacing = true;
    /// Approximate culling: drop a light whose unshadowed diffuse+specular at
    /// the hit stays below this (0 = off).
    float cullThreshold = 0;

    /// Throws specula::Error naming the setting when a value is out of range.
    void validate() const;
};

const char* toString(SpecularModel m);
const char* toString(AccelKind a);
const char* toString(MipMode m);
const char* toString(FresnelModel m);
const char* toString(GlassShadows m);
/// Parse helpers: throw specula::Error("<what>: '<text>' is not one of ...").
SpecularModel parseSpecular(const std::string& s, const std::string& what);
AccelKind parseAccel(const std::string& s, const std::string& what);
MipMode parseMip(const std::string& s, const std::string& what);
FresnelModel parseFresnel(const std::string& s, const std::string& what);
GlassShadows parseGlassShadows(const std::string& s, const std::string& what);

/// Limits shared by validation and the flag parsers.
constexpr int kMaxImageSide = 16384;
constexpr int kMaxDepth = 64;
constexpr int kMaxThreads = 256;
constexpr int kMaxSpp = 4096;

}  // namespace specula
