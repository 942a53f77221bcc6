#pragma once
/// The small value types every layer shares: the render options' enums with
/// their names (toString / parse*), the user's camera override and the
/// settings' limits. They live at the bottom so the scene, texture and
/// accelerator layers can name a mip mode or an accelerator kind without
/// depending on the render settings.
#include <optional>
#include <string>

#include "core/base/vec.h"

namespace specula {

enum class SpecularModel { Phong, Blinn };
enum class AccelKind { Embree, KdTree, None };
/// Texture minification for the whole render (core/render/texture_sampling.h);
/// `Gl`: each texture's own min filter, as the GL view draws it.
enum class MipMode { Off, Nearest, Trilinear, Aniso, Gl };
enum class FresnelModel { Exact, Schlick };
/// How shadow rays treat dielectrics: `Opaque` blocks, `Tinted` passes
/// straight through, multiplied by transmissiveColor at every crossing.
enum class GlassShadows { Opaque, Tinted };
/// Shadow rays at blended (GL_BLEND) surfaces: block, or pass scaled by 1 - alpha.
enum class AlphaShadows { Opaque, Transmit };

/// A camera given by the user (flags, presets, the GUI), in world
/// coordinates: positions in double so that a scene far from the origin can
/// be looked at as precisely as one at it.
struct CameraOverride {
    std::optional<Vec3d> eye, center;
    std::optional<Vec3> up;
    std::optional<float> fovyDeg;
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
const char* toString(AlphaShadows m);
AlphaShadows parseAlphaShadows(const std::string& s, const std::string& what);

/// Limits shared by validation and the flag parsers.
constexpr int kMaxImageSide = 16384;
constexpr int kMaxDepth = 64;
constexpr int kMaxThreads = 256;
constexpr int kMaxSpp = 4096;
/// The largest simulation time (--time) in seconds: a day of 60 Hz frames.
constexpr double kMaxSimulationTime = 86400.0;

/// How a pixel's samples are placed: `Fixed` is --spp on the Hammersley
/// pattern; `Adaptive` samples pixel corners and subdivides where they differ
/// (docs/rendering-model.md, "Adaptive antialiasing").
enum class AaMode { Fixed, Adaptive };
const char* toString(AaMode m);
AaMode parseAa(const std::string& s, const std::string& what);
/// Deepest subdivision of adaptive antialiasing: a (2^6 + 1)^2 corner lattice per pixel.
constexpr int kMaxAaDepth = 6;

/// Where GL's lighting equation is evaluated: at every hit (`Pixel`, the
/// thesis's per-pixel lighting) or, as GL's fixed function does, at the
/// triangle's vertices with the colours interpolated (`Vertex`, Gouraud;
/// docs/rendering-model.md, "Per-vertex lighting").
enum class LightingAt { Pixel, Vertex };
const char* toString(LightingAt m);
LightingAt parseLighting(const std::string& s, const std::string& what);

/// The viewer the specular term looks from: the true direction back along
/// the ray (`Local`, the thesis's), or GL's rule (`Gl`): the LightModel's
/// local-viewer flag, else GL's default infinite viewer, eye-space (0, 0, 1),
/// for the camera's rays (docs/rendering-model.md, "The viewer").
enum class ViewerModel { Local, Gl };
const char* toString(ViewerModel m);
ViewerModel parseViewer(const std::string& s, const std::string& what);

/// Where the view-dependent texgen modes (SPHERE_MAP, REFLECTION_MAP,
/// NORMAL_MAP) are evaluated for the camera's rays: at every hit (`Hit`, the
/// true reflection per pixel) or, as GL's fixed function does, at the
/// triangle's vertices with the coordinates interpolated (`Vertex`;
/// docs/rendering-model.md, "Per hit, not per vertex").
enum class TexgenAt { Hit, Vertex };
const char* toString(TexgenAt m);
TexgenAt parseTexgen(const std::string& s, const std::string& what);

/// Shared geometry traced through instances (`Auto`, with Embree) or
/// flattened into world-space triangles (docs/rendering-model.md, "Instances").
enum class InstancingMode { Auto, Off };
const char* toString(InstancingMode m);
InstancingMode parseInstancing(const std::string& s, const std::string& what);

}  // namespace specula
