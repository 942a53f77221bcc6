#pragma once
/// POV-Ray 3.7 export of a RenderScene (`specula export-pov`): the same world-space triangles,
/// camera, lights and materials the tracer uses, written as a .pov scene so POV-Ray (the
/// renderer behind Lexolights) can render the scene for comparison.
///
/// What maps to what, and what is approximate:
/// - Coordinates: Specula is right-handed with Z up; POV-Ray is left-handed with Y up. Every
///   point and normal (x, y, z) is written as <x, z, y>. Swapping two axes flips handedness,
///   so the image is not mirrored and POV's default `right x` is the image's right.
/// - Camera: `perspective`, `location`/`look_at`/`sky` from RenderScene::camera, `right
///   x*W/H`, `up y`, and `angle` = the horizontal field of view 2 atan(tan(fovy/2) W/H).
/// - Meshes: one `mesh2` per drawable (vertex_vectors, normal_vectors, uv_vectors when
///   textured, face_indices), world space. A drawable whose vertices share one colour uses it;
///   varying vertex colours on an untextured, opaque, non-mirror material become a
///   `texture_list` (one texture per distinct colour through the colour mode, three per face,
///   which POV interpolates as GL interpolates colours); on a textured, glass or mirror
///   material they become the material's mean colour (POV would trace one reflection ray per
///   vertex texture).
/// - Materials: pigment = the GL diffuse colour; `finish { diffuse 1 ambient A emission E }`
///   with A = ambient_m * (global ambient + sum of light ambients) / diffuse_m per channel
///   (POV multiplies ambient by the pigment and `ambient_light 1`), so the ambient term equals
///   GL's except that GL attenuates and spot-limits a light's ambient and POV does not.
///   Specular: `phong s phong_size n` (Phong model) or `specular s roughness 1/n` (Blinn),
///   s = mean of the specular colour; POV's highlight has the light's colour (GL's is
///   spec_l * spec_m) and is never modulated by a texture. Unlit materials become
///   `emission 1, diffuse 0`. Mirrors: `reflection { rgb reflectiveColor }`.
/// - Dielectrics: pigment `rgbf <transmissiveColor, 1>`, `interior { ior n }`, Fresnel
///   reflection (`reflection { 0, 1 fresnel on } conserve_energy`), no diffuse. POV lets light
///   through filtering objects into shadows, which is Specula's `--shadow-through-glass tinted`.
/// - Textures: level 0 of each textured material is written beside the .pov as
///   STEM-matN.png with the texture environment baked against the material's diffuse colour
///   (MODULATE exact for the diffuse term; DECAL, BLEND and ADD approximate since POV cannot
///   leave part of a texel unlit; REPLACE becomes an unlit `emission 1` pigment), and used as
///   `uv_mapping pigment { image_map { png ... gamma 1.0 interpolate 2 } }`. REPEAT wraps
///   tile. POV has no clamp, mirror or border: a texture with one of those is baked per drawable
///   (STEM-matN-dK.png) over the whole texture periods its uvs span, through the wrap, and the
///   uvs are written relative to that range; where that copy would exceed 4096 texels a side,
///   the image is shown `once`.
/// - Lights: positional -> `light_source`; directional -> `parallel` light 100 scene radii
///   away; spot -> `spotlight` with falloff = GL cutoff, radius = cutoff - 0.5 deg (GL's
///   hard edge becomes a 0.5 deg smooth band), tightness = GL exponent (POV scales by
///   cos(angle)^tightness, GL by cos(angle)^exponent: the same inside the cone). Colour =
///   the GL diffuse colour (GL's separate specular colour is lost). Per-material light masks
///   (GL_LIGHTi off for some state) are not exported.
/// - Back faces: POV lights a surface from the side the ray arrives on; GL's one-sided
///   lighting shades a face's back with the normal as given (away from the lights in front):
///   ambient and emission only. The export writes that as `interior_texture` (diffuse 0, no
///   highlight), which POV shows on the side a face's winding does not face; two-sided
///   lighting gets the back material there.
/// - Attenuation: GL's 1/(kc + kl d + kq d^2) becomes POV's colour * 2/(1 + (d/fade_distance)
///   ^fade_power): the light colour is scaled and fade_distance/fade_power are fitted (power
///   on a 0.05 grid in [0.5, 3], matched exactly at d = R/4 and d = R, R = scene radius). The
///   fit is exact for kq = 0 (power 1) or kl = 0 (power 2) and otherwise within the relative
///   error written beside the light in the .pov (measured on 64 distances in [R/20, 2R]).
/// - Global: `assumed_gamma 1.0` (render with `File_Gamma=1.0` for linear output, as Specula
///   writes), `max_trace_level depth + 1`, `ambient_light 1`, the scene background.
#include <functional>
#include <string>
#include <vector>

#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula {

/// GL attenuation 1/(kc + kl d + kq d^2) as POV's scale * 2/(1 + (d/fadeDistance)^fadePower).
struct PovFade {
    bool fade = false;     // false: no distance term (kl = kq = 0), colour scaled by 1/kc
    float colorScale = 1;  // multiplies the light colour
    float fadeDistance = 0, fadePower = 0;
    float maxRelativeError = 0;  // over the sampled distances
};
/// Fits the fade for distances relevant at scene radius `radius`.
PovFade fitPovFade(float kc, float kl, float kq, float radius);

/// The .pov text for `scene` rendered with `settings`. Texture images are written beside
/// `povPath` (STEM-matN.png, atomically) and referenced by name. Throws specula::Error.
/// `onTriangles` (optional) is called after each drawable with the triangles written and the total.
using PovProgress = std::function<void(size_t done, size_t total)>;
std::string povScene(const RenderScene& scene, const RenderSettings& settings, const std::string& povPath,
                     std::vector<std::string>& warnings, const PovProgress& onTriangles = {});

/// povScene, written to `povPath` atomically.
void exportPov(const RenderScene& scene, const RenderSettings& settings, const std::string& povPath,
               std::vector<std::string>& warnings, const PovProgress& onTriangles = {});

}  // namespace specula
