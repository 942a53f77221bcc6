#pragma once
/// Arbitrary output variables: per-pixel buffers the result view
/// can show instead of colour, and `specula render --aov NAME` writes.
///
/// They are computed by re-tracing every pixel with Tracer::tracePixel — the
/// render's code path, on the ThreadPool, in the same centre-first tiles —
/// with a small TraceRecorder that keeps only what the buffers need. The
/// colour is not kept.
///
/// Each AOV has two encodings (AovEncoding):
///   Data    — the raw value, for float files (.exr, .hdr): what the numbers mean.
///   Display — a picture in [0, 1], for 8-bit files (.png, .jpg, .tif) and the GUI.
///
/// name       Data                                                 Display
/// depth      distance eye -> primary hit, scene units;            grey: nearest hit 1, farthest hit 0.1,
///            +inf on a miss                                       linear in distance between; miss 0
/// normal     unit shading normal at the primary hit, world        0.5 * n + 0.5 per channel;
///            space, XYZ in RGB, components in [-1, 1]; miss 0     miss (0, 0, 0)
/// albedo     diffuse reflectance at the primary hit: the diffuse  the same, clamped to [0, 1]
///            colour (after ColorMode; the unlit colour with
///            lighting off) combined with the texel by the TexEnv
///            for the texture's base format; miss 0
/// object-id  drawable index + 1 (RenderScene::drawables);         objectIdColor(drawable path): a stable
///            miss 0                                               random colour, channels in [0.25, 1];
///                                                                 miss black
/// rays       rays traced for the pixel, all kinds (>= 1)          heatColor(rays / the image's maximum)
/// recursion  bounces reached: 0 = primary only (or a miss),       grey: k / depth limit (0 if the limit is 0)
///            k = the deepest secondary generation
/// mip        texture level of detail of the first textured hit   untextured black; else mipColor(lod)
///            in trace order (primary first, then bounces);
///            -1 if none
/// time       nanoseconds the pixel's re-trace took (all its        heatColor(time / the image's maximum)
///            rays, on a steady clock, around tracePixel)
///
/// `time` is a measurement, not a function of the scene: it differs from run
/// to run and with the load of the machine, so it is the one buffer that is
/// not byte-identical between runs (every other buffer, and the colour, is).
/// Data puts the value in all three channels where it is a scalar.
///
/// With --spp N > 1, depth, normal, albedo and object-id describe the primary
/// hit of the pixel's first sample; rays and recursion cover all samples; mip
/// is the first textured hit over the samples in trace order.
#include <cstdint>
#include <string>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/renderer.h"
#include "core/render/settings.h"
#include "core/scene/scene.h"

namespace specula {

enum class AovKind { Depth, Normal, Albedo, ObjectId, Rays, Recursion, Mip, Time };
enum class AovEncoding { Data, Display };

const char* toString(AovKind k);  // "depth", "normal", "albedo", "object-id", "rays", "recursion", "mip"
/// Throws specula::Error("<what>: '<text>' is not one of ...").
AovKind parseAov(const std::string& s, const std::string& what);
const std::vector<AovKind>& allAovs();
/// Data for float formats (.exr, .hdr), Display for everything else.
AovEncoding aovEncodingForPath(const std::string& path);

/// All AOVs of one image, raw values (see the table above).
struct AovBuffers {
    int width = 0, height = 0;
    int depthLimit = 0;        // RenderSettings::depth of the pass
    std::vector<float> depth;  // +inf on a miss
    std::vector<Vec3> normal;
    std::vector<Vec3> albedo;
    std::vector<int32_t> objectId;  // drawable index, -1 on a miss
    std::vector<uint32_t> rays;
    std::vector<int32_t> recursion;
    std::vector<float> mip;          // -1: no textured hit
    std::vector<Vec3> objectColors;  // objectIdColor of every drawable, by index
    RayCounts counts;                // all rays of the pass
    std::vector<float> timeNs;       // per pixel, nanoseconds (not deterministic)
    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

/// Re-traces every pixel of a settings.width x settings.height image on
/// `pool`. Returns false when cancelled through `control` (unfinished tiles
/// keep their miss values); `control.onTile` is called as tiles finish.
bool computeAovs(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings, ThreadPool& pool,
                 AovBuffers& out, const RenderControl& control = {});

/// The image of one AOV in the given encoding.
Image aovImage(const AovBuffers& b, AovKind kind, AovEncoding encoding);

/// A stable colour for a drawable: a hash (FNV-1a) of its node path string
/// and of its ordinal among drawables with the same path, so it survives
/// re-extraction and edits elsewhere in the scene. Channels in [0.25, 1].
Vec3 objectIdColor(const std::string& pathString, uint32_t ordinal = 0);
/// Heat ramp for v in [0, 1]: black, deep blue, magenta, orange, pale yellow
/// (stops at 0, 0.25, 0.5, 0.75, 1, linear between).
Vec3 heatColor(float v);
/// Colour of a mip level: blue (0), cyan (1), green (2), yellow (3),
/// orange (4), red (5), magenta (6), white (7 and beyond), linear between.
Vec3 mipColor(float lod);

}  // namespace specula
