#pragma once
/// How far two of the tracer's lighting defaults land from the GL view on a
/// scene's own triangles, so the tracer can say so (docs/rendering-model.md,
/// "Per-vertex lighting" and "The viewer"):
/// - per-pixel lighting (`--lighting pixel`): where the lighting varies inside
///   a triangle (coarse geometry, a light close to a large face, a highlight
///   between vertices), GL draws the vertices' colours blended, the tracer the
///   equation itself;
/// - the local viewer (`--viewer local`): the tracer sees highlights from the
///   ray's origin, GL from an infinite viewer unless the LightModel says local;
///   on a large shiny face seen head-on (the headlight's common case) GL's
///   highlight covers the face, the tracer's falls off towards its edges.
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// A drawable's two expected differences, from one pass over its triangles (at
/// most 4096 of them, evenly spaced), each weighted by area, as the largest
/// channel of a difference of GL's lighting equation unshadowed (front side,
/// ColorMaterial, Blinn) clamped to [0, 1]. 0 for unlit drawables. An instanced
/// drawable is sampled over its prototype's triangles placed by its instance.
struct GlLightingDifference {
    /// |lit(centroid) - mean of lit(vertex)|, both with GL's viewer.
    double perVertex = 0.0;
    /// The mean over the three vertices and the centroid of |lit with the
    /// viewer at the camera's eye - lit with GL's viewer|; 0 where the
    /// material's LightModel asks for a local viewer (GL's is the tracer's then).
    double viewer = 0.0;
    /// The triangles the figures were worked out on.
    uint32_t samples = 0;
};
/// `withViewer` false leaves `viewer` 0 and saves its half of the work;
/// `minStep` takes every minStep-th triangle at least (glLightingWarnings'
/// stride over a large scene).
GlLightingDifference glLightingDifference(const RenderScene& scene, const DrawableRecord& d, bool withViewer = true,
                                          uint32_t minStep = 1);
inline double perVertexLightingDifference(const RenderScene& scene, const DrawableRecord& d) {
    return glLightingDifference(scene, d, false).perVertex;
}
inline double localViewerDifference(const RenderScene& scene, const DrawableRecord& d) {
    return glLightingDifference(scene, d).viewer;
}

/// A difference above which the per-pixel-lighting warning is given: 0.04, 10
/// of 255 steps on average over the drawable (the bundled scenes' drawables
/// measure up to 7/255, OSG's fountain 8/255, a coarse OBJ cube 28/255).
constexpr double kPerVertexWarnAbove = 0.04;
/// The same for the local-viewer warning (10/255).
constexpr double kLocalViewerWarnAbove = 0.04;

/// The triangles glLightingWarnings samples over a whole scene, about: above
/// it every drawable's triangles are taken at one stride (total / this), its
/// first always, so a scene of many drawables costs no more than one of a few.
constexpr uint64_t kSceneSamples = 65536;
/// That stride: the scene's triangles (an instance's counted as its
/// prototype's) over kSceneSamples, rounded up.
uint32_t sceneSampleStride(const RenderScene& scene);

/// The warnings for these settings, from one pass over the scene: under
/// `--lighting pixel`, one line naming the drawables whose per-vertex figure
/// exceeds kPerVertexWarnAbove ("differs from GL (per-pixel-lighting)"); under
/// `--viewer local`, one naming those whose viewer figure exceeds
/// kLocalViewerWarnAbove ("differs from GL (local-viewer)"). Each says how
/// many, the largest with its path, and the flag that draws them as the GL
/// view does. The figures use the scene's camera (its home view, or the one
/// the settings gave when it was prepared).
std::vector<std::string> glLightingWarnings(const RenderScene& scene, LightingAt at, ViewerModel viewer);
/// The same two lines apart (each empty when not given): the workbench's notes.
struct GlLightingNotes {
    std::string perPixelLighting, localViewer;
};
GlLightingNotes glLightingNotes(const RenderScene& scene, LightingAt at, ViewerModel viewer);
/// Each warning alone.
std::vector<std::string> lightingAtWarnings(const RenderScene& scene, LightingAt at);
std::vector<std::string> viewerWarnings(const RenderScene& scene, ViewerModel viewer);

}  // namespace specula
