#pragma once
/// RenderSettings: the one settings struct. Command-line flags, presets and
/// the GUI's widgets all read and write this; the renderer only reads it.
#include "core/base/options.h"

namespace specula {

struct RenderSettings {
    int width = 510;  // the thesis's resolution
    int height = 302;
    int depth = 2;    // bounces after the primary hit (the thesis's default)
    int threads = 0;  // 0: all hardware threads
    SpecularModel specular = SpecularModel::Phong;
    /// Lighting per hit (the thesis's) or per vertex, interpolated (GL's).
    LightingAt lighting = LightingAt::Pixel;
    /// The specular term's viewer: the ray's origin, or GL's (LightModel).
    ViewerModel viewer = ViewerModel::Local;
    /// View-dependent texgen for the camera's rays per hit, or per vertex (GL's).
    TexgenAt texgen = TexgenAt::Hit;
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
    /// Adaptive depth: a secondary ray whose path weight (max channel of the
    /// product of the weights along its path) is below this is not cast (0 = off).
    float minWeight = 0;
    /// Antialiasing: the fixed pattern of `spp`, or adaptive corner sampling
    /// subdividing squares whose corners differ by more than aaThreshold
    /// (colour, max channel) or in object, at most aaDepth times.
    AaMode aa = AaMode::Fixed;
    float aaThreshold = 0.1f;
    int aaDepth = 2;
    /// Simulation time in seconds the scene is posed at before extraction
    /// (OSG's update traversal; core/scene/animate.h). 0: the viewer's first frame.
    double time = 0;
    /// Shadow rays at blended surfaces: pass scaled by 1 - alpha (default), or block.
    AlphaShadows alphaShadows = AlphaShadows::Transmit;
    /// Shared geometry as instances (with Embree) or flattened.
    InstancingMode instancing = InstancingMode::Auto;

    /// Throws specula::Error naming the setting when a value is out of range.
    void validate() const;
};

}  // namespace specula
