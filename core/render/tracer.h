#pragma once
/// The Whitted tracer (docs/rendering-model.md, sections 3-5): GL 2.1 local lighting
/// at every hit, one shadow ray per light, mirror bounces up to the depth.
/// Stateless and thread-safe: every worker calls the same const Tracer.
#include <cstdint>

#include "core/accel/accelerator.h"
#include "core/render/camera.h"
#include "core/render/fragment_state.h"
#include "core/render/interaction.h"
#include "core/render/settings.h"
#include "core/render/tex_units.h"
#include "core/scene/scene.h"

namespace specula {

enum class RayKind { Primary, Shadow, Reflection, Refraction, Transparent };

struct RayCounts {
    uint64_t primary = 0, shadow = 0, reflection = 0, refraction = 0;
    /// Shadow rays not cast, per culling rule (not part of total()).
    uint64_t culledSpotCone = 0, culledBackFacing = 0, culledThreshold = 0;
    /// Secondary rays not cast because their path weight fell below
    /// RenderSettings::minWeight (not part of total()), and the sum over them
    /// of the bound on the colour each would have added (its path weight times
    /// Tracer::subtreeBound), in units of 2^-32 so the sum is exact and does
    /// not depend on the order workers add it in.
    uint64_t cutMinWeight = 0, cutBoundFixed = 0;
    double cutBound() const { return double(cutBoundFixed) / 4294967296.0; }
    /// Rays that go on behind a blended surface (docs/rendering-model.md, "Transparency").
    uint64_t transparent = 0;
    uint64_t total() const { return primary + shadow + reflection + refraction + transparent; }
    RayCounts& operator+=(const RayCounts& o) {
        primary += o.primary;
        shadow += o.shadow;
        reflection += o.reflection;
        refraction += o.refraction;
        culledSpotCone += o.culledSpotCone;
        culledBackFacing += o.culledBackFacing;
        culledThreshold += o.culledThreshold;
        cutMinWeight += o.cutMinWeight;
        cutBoundFixed += o.cutBoundFixed;
        transparent += o.transparent;
        return *this;
    }
};

/// One light's part of the local lighting at a hit (for the inspector).
struct LightTerm {
    int light = -1;        // index into RenderScene::lights
    bool enabled = false;  // GL_LIGHTi on for this material
    float attenuation = 1, spot = 1, nDotL = 0, specularFactor = 0;
    enum class Shadow { NotTraced, Lit, Blocked } shadow = Shadow::NotTraced;
    Ray shadowRay;
    Vec3 transmission{1, 1, 1};                                           // < 1 where a tinted shadow ray crossed glass
    Vec4 ambient{0, 0, 0, 0}, diffuse{0, 0, 0, 0}, specular{0, 0, 0, 0};  // weighted terms added
};

/// The breakdown of one local shading evaluation (for the inspector).
struct LocalTerms {
    Vec4 emission{0, 0, 0, 0}, globalAmbient{0, 0, 0, 0};
    Vec4 lit{0, 0, 0, 0};  // the clamped lighting result before texturing
    bool textured = false;
    Vec4 texel{0, 0, 0, 0};
    float lod = 0, footprint = 0;
    Vec3 result;  // the local colour returned
};

/// Receives every step of a trace when the inspector re-traces one pixel;
/// null during renders. The tracer calls it from its only code path, so what
/// is recorded is what was computed.
class TraceRecorder {
public:
    virtual ~TraceRecorder() = default;
    /// A ray is cast; returns its id. `parent` is the id of the ray whose hit
    /// spawned it (-1 for the primary ray); `weight` its factor in the parent's colour.
    virtual int beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft) = 0;
    virtual void hit(int rayId, const Hit& hit, const SurfaceHit& sh) = 0;
    virtual void light(int rayId, const LightTerm& term) = 0;
    virtual void local(int rayId, const LocalTerms& terms) = 0;
    /// The colour the ray returns (background on a miss).
    virtual void endRay(int rayId, Vec3 color) = 0;
    /// A secondary ray the tracer did not cast, and why ("min-weight": its
    /// path weight fell below RenderSettings::minWeight); `weight` is its
    /// factor in the parent's colour, as beginRay would have had it.
    virtual void cut(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft, const char* reason) {
        (void)parent, (void)kind, (void)ray, (void)weight, (void)depthLeft, (void)reason;
    }
};

/// The width and spread of a ray cone (Akenine-Möller et al., "Texture Level
/// of Detail Strategies for Real-Time Ray Tracing", 2019): the footprint of
/// a pixel carried along the ray and through mirror bounces.
struct RayCone {
    float width = 0;   // world-space width at the ray origin
    float spread = 0;  // angle, radians; width grows by spread per unit length
    /// The eye frame of the mirror image the ray's path sees the scene in
    /// (view-dependent texgen; null: the camera's, Tracer::eyeFrame).
    const EyeFrame* eye = nullptr;
    float widthAt(float t) const { return width + spread * t; }
};

/// The dielectric media a ray is inside, innermost last. Entering a
/// dielectric pushes it, leaving removes it wherever it is in the stack, so
/// nested media (glass in water) refract with the index ratio of the two
/// media actually meeting at the surface; air (index 1) is the outermost.
struct MediumStack {
    static constexpr int kMax = 8;
    uint32_t material[kMax] = {};
    float ior[kMax] = {};
    int count = 0;
    float current() const { return count > 0 ? ior[count - 1] : 1.f; }
    bool contains(uint32_t m) const;
    MediumStack entered(uint32_t m, float n) const;
    MediumStack left(uint32_t m) const;
};

/// Fresnel reflectance of unpolarised light from index n1 into n2 at
/// incidence cosine cosI (> 0); 1 under total internal reflection.
float fresnelExact(float cosI, float n1, float n2);
/// fresnelExact's two polarisations: the reflectance of light polarised
/// perpendicular (s) and parallel (p) to the plane of incidence, each 1
/// under total internal reflection; fresnelExact is their mean.
struct FresnelPolarised {
    float s = 1, p = 1;
};
FresnelPolarised fresnelExactPolarised(float cosI, float n1, float n2);
float fresnelSchlick(float cosI, float n1, float n2);

/// Refracted unit direction of unit `d` through unit normal `n` (facing the
/// incoming side), eta = n1 / n2. False under total internal reflection.
bool refractDirection(Vec3 d, Vec3 n, float eta, Vec3& out);

/// The geometry colour replaces the material component its ColorMode names
/// (GL's glColorMaterial). Shared with the albedo AOV (core/inspect/aov.cpp).
MaterialSide applyColorMode(MaterialSide s, ColorMode mode, Vec4 c);
/// Which components applyColorMode replaces (a packet's lanes read the rest in place).
struct ColorModeTakes {
    bool emission = false, ambient = false, diffuse = false, specular = false;
};
inline ColorModeTakes colorModeTakes(ColorMode mode) {
    ColorModeTakes t;
    t.emission = mode == ColorMode::Emission;
    t.ambient = mode == ColorMode::Ambient || mode == ColorMode::AmbientAndDiffuse;
    t.diffuse = mode == ColorMode::Diffuse || mode == ColorMode::AmbientAndDiffuse;
    t.specular = mode == ColorMode::Specular;
    return t;
}

class Tracer {
public:
    Tracer(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings);

    /// Colour of pixel (x, y), y = 0 the top row. Unclamped sum of the
    /// clamped local terms and the weighted bounces.
    Vec3 tracePixel(int x, int y, RayCounts& counts, TraceRecorder* rec = nullptr) const;
    /// Pixels x0..x1-1 of row y into out[0..x1-x0): what tracePixel gives
    /// each, with the primary rays of neighbouring pixels handed to the
    /// accelerator together (Accelerator::intersectPacket). The renderer's path.
    void traceSpan(int x0, int x1, int y, Vec3* out, RayCounts& counts) const;

    /// The primary ray through the centre of pixel (x, y).
    Ray primaryRay(int x, int y) const;
    /// Sub-pixel position of sample k of n: (0.5, 0.5) for n = 1, else the
    /// Hammersley point ((k + 0.5) / n, radical inverse of k in base 2).
    static Vec2 samplePosition(int k, int n);

    /// Colour seen along `ray` (unit direction); `depth` bounces remain.
    /// `pathWeight` is the product of the weights from the primary ray to this
    /// one (for RenderSettings::minWeight).
    Vec3 trace(const Ray& ray, const RayCone& cone, int depth, RayCounts& counts, TraceRecorder* rec = nullptr,
               int recId = -1, const MediumStack& media = MediumStack(), Vec3 pathWeight = Vec3(1.f)) const;

    /// Fraction of a light's direct contribution that reaches the surface
    /// along `shadow`: 0 when blocked, 1 when free, the product of the
    /// transmissive colours crossed with `--shadow-through-glass tinted`.
    /// `blocked`: an occlusion query has already answered the segment blocked
    /// (a packet's), so only the walk is left.
    Vec3 shadowTransmission(const Ray& shadow, RayCounts& counts, bool blocked = false) const;

    /// Interprets an accelerator hit: point, normals, uv, colour, material.
    SurfaceHit surfaceHit(const Ray& ray, const Hit& hit) const;

    /// GL 2.1 lighting plus texturing at a hit seen from direction -viewDir,
    /// shadow rays included; clamped to [0,1] like GL. `cameraRay`: the hit
    /// is seen along a camera ray (--viewer gl looks from GL's viewer there).
    Vec3 shadeLocal(const SurfaceHit& sh, Vec3 viewDir, float coneWidth, RayCounts& counts,
                    TraceRecorder* rec = nullptr, int recId = -1, bool cameraRay = false) const;

    const PinholeCamera& camera() const { return m_camera; }
    const RenderScene& scene() const { return m_scene; }
    const RenderSettings& settings() const { return m_settings; }

    /// A primary sample along `ray`, traced with the settings' depth: its
    /// colour, and in `object` the drawable of its primary hit (-1 on a miss).
    /// Adaptive antialiasing's corner samples (core/render/adaptive_aa.h).
    Vec3 traceSample(const Ray& ray, const RayCone& cone, RayCounts& counts, int32_t& object,
                     TraceRecorder* rec = nullptr, int recId = -1) const;
    /// An upper bound on the colour (any channel) a ray with `depthLeft`
    /// bounces left can return: Lmax * (1 + rho + ... + rho^depthLeft), Lmax =
    /// max(1, background), rho the largest per-bounce weight of any material
    /// (docs/rendering-model.md, "Adaptive depth").
    float subtreeBound(int depthLeft) const;
    MipMode mipMode() const { return m_settings.mip; }
    const EyeFrame& eyeFrame() const { return m_eyeFrame; }
    /// The eye view-dependent texgen is evaluated from at the vertices of a
    /// hit seen along a camera ray or not (UnitRay::vertexEye): the camera's
    /// under --texgen vertex for camera rays, else null (per hit).
    const Vec3* texgenEye(bool cameraRay) const { return m_texgenVertex && cameraRay ? &m_camera.eye() : nullptr; }
    /// The filter shadow rays are asked through (GL's alpha test), null when
    /// no material has one; and whether blended surfaces pass 1 - alpha of a
    /// shadow ray (--shadow-through-alpha transmit in a scene with blending).
    const HitFilter* shadowFilter() const { return m_filtered ? &m_filter : nullptr; }
    bool transmitsThroughBlend() const { return m_transmitBlend; }

private:
    /// The primary ray of sample k of n in pixel (x, y), written field by
    /// field into `ray` (a packet's slot: a Ray built aside and copied in
    /// stalls on store forwarding, twice per ray).
    void sampleRay(int x, int y, int k, int n, Ray& ray) const;
    /// The packet of row y's primary rays that starts at sample j0 (a
    /// multiple of Accelerator::kPacket; sample j is pixel j / spp, sample
    /// j % spp), intersected together; `count` rays (fewer at the row's end).
    void primaryPacket(int y, int j0, Ray* rays, Hit* hits, bool* found, int& count) const;
    /// What trace() does after the intersection: `found` and `hit` are the
    /// accelerator's answer for `ray`.
    Vec3 shade(const Ray& ray, bool found, const Hit& hit, const RayCone& cone, int depth, RayCounts& counts,
               TraceRecorder* rec, int recId, const MediumStack& media, Vec3 pathWeight = Vec3(1.f),
               const RayPass& pass = RayPass()) const;
    /// True (and the cut counted and recorded) when a child ray of path
    /// weight `childPath` falls below RenderSettings::minWeight.
    bool cutByWeight(const Ray& child, RayKind kind, Vec3 weight, Vec3 childPath, int depthLeft, RayCounts& counts,
                     TraceRecorder* rec, int recId) const;
    /// The closest hit along `ray`, through the hit filter in scenes with filtered materials.
    bool findHit(const Ray& ray, Hit& hit, const RayCone& cone, bool camera) const;
    /// Fog, then blending with what lies behind (docs/rendering-model.md,
    /// "Transparency", "Fog") of `color`, the surface's own colour.
    Vec3 fragmentOps(const Ray& ray, const SurfaceHit& sh, Vec3 color, const RayCone& cone, float coneWidth, int depth,
                     RayCounts& counts, TraceRecorder* rec, int recId, const MediumStack& media, const RayPass& pass,
                     Vec3 pathWeight) const;
    /// One light's ambient, diffuse and specular terms at the hit, added to
    /// `sum` and `spec`, with its shadow ray and culling rules.
    /// A hit's light geometry and shadow answers worked out ahead, for a
    /// packet's hits together (core/render/tracer.cpp).
    struct PreLit;
    template <bool kRecord>
    void shadeLight(const SurfaceHit& sh, const MaterialSide& side, Vec3 n, Vec3 v, OffsetOrigins& origins, size_t li,
                    Vec4& sum, Vec4& spec, RayCounts& counts, TraceRecorder* rec, int recId,
                    const PreLit* pre = nullptr) const;
    /// GL's per-vertex lighting (--lighting vertex): the equation at the
    /// triangle's vertices (the provoking one alone under GL_FLAT), each
    /// vertex's colours clamped, mixed with the hit's barycentrics; each
    /// light's shadow answer is the hit's, applied at every vertex.
    template <bool kRecord>
    void vertexLit(const SurfaceHit& sh, Vec3 viewDir, bool cameraRay, RayCounts& counts, TraceRecorder* rec, int recId,
                   Vec4& primary, Vec4& secondary, LocalTerms& terms) const;
    template <bool kRecord>
    Vec3 shadeLocalImpl(const SurfaceHit& sh, Vec3 viewDir, float coneWidth, RayCounts& counts, TraceRecorder* rec,
                        int recId, const PreLit* pre, bool cameraRay) const;
    Vec3 traceDielectric(const Ray& ray, const SurfaceHit& sh, const RayCone& cone, float coneWidth, int depth,
                         RayCounts& counts, TraceRecorder* rec, int recId, const MediumStack& media,
                         Vec3 pathWeight) const;
    /// surfaceHitInto of a hit on an instance, past the fields both paths
    /// copy from the hit: its vertices through the instance's transform
    /// (core/render/instance_hit.cpp).
    void instanceSurfaceHitInto(const Ray& ray, const Hit& hit, SurfaceHit& sh) const;
    /// surfaceHit written into `sh` in place (a primary packet's records).
    void surfaceHitInto(const Ray& ray, const Hit& hit, SurfaceHit& sh) const;

    /// shade() after surfaceHit: `pre` (render only) holds the hit's shadow answers.
    /// The cone of a ray reflected about `normal` at a hit `width` wide:
    /// the spread kept and, with texgen, the eye frame of the mirror image
    /// (kept in `frame`, which must outlive the cone's use).
    RayCone reflectedCone(const RayCone& cone, float width, Vec3 normal, EyeFrame& frame) const;
    Vec3 shadeSurface(const Ray& ray, const SurfaceHit& sh, const RayCone& cone, int depth, RayCounts& counts,
                      TraceRecorder* rec, int recId, const MediumStack& media, Vec3 pathWeight, const RayPass& pass,
                      const PreLit* pre) const;
    /// shade() of samples iBegin..iEnd-1 of a primary packet into colors[],
    /// each light's shadow rays from their hits cast together.
    void shadePrimaryPacket(const Ray* rays, const Hit* hits, const bool* found, int iBegin, int iEnd,
                            const RayCone& cone, Vec3* colors, RayCounts& counts) const;

    const RenderScene& m_scene;
    const Accelerator& m_accel;
    const RenderSettings& m_settings;
    PinholeCamera m_camera;
    bool m_tintedGlassShadows = false;
    float m_rho = 0.f, m_radianceMax = 1.f;  // subtreeBound's factors, from the scene's materials
    EyeFrame m_eyeFrame;                     // the camera's eye space, for texgen
    // Fragment state the scene uses (Material: blend, alphaTest, cull, flat, fog).
    FragmentFilter m_filter{*this};
    bool m_filtered = false;       // some material has an alpha test or face culling
    bool m_transmitBlend = false;  // --shadow-through-alpha transmit in a scene with blending
    bool m_fragmentOps = false;    // some material blends or fogs
    bool m_flatShading = false;
    bool m_scaledNormals = false;   // SurfaceHit::normalScale is worked out
    bool m_hasWide = false;         // the scene has points or lines
    bool m_vertexLighting = false;  // --lighting vertex
    bool m_glViewer = false;        // --viewer gl
    bool m_texgenVertex = false;    // --texgen vertex in a scene with texgen
    /// The specular term's view vector at a point seen along a camera ray or
    /// not: GL's infinite viewer where --viewer gl and the LightModel is not
    /// local, else `local` (the unit direction back to the ray's origin).
    Vec3 specularViewer(const Material& mat, bool cameraRay, Vec3 local) const {
        return m_glViewer && cameraRay && !mat.localViewer ? m_eyeFrame.back : local;
    }

    /// shadePrimaryPacket's lit hits (pre[i].lit) lit for every light four
    /// lanes at a time, each light's shadow rays cast together: what
    /// shadeLight gives each, bit for bit, into pre[i].primary / secondary.
    void shadeLitLanes(const Ray* rays, const SurfaceHit* sh, PreLit* pre, int iBegin, int iEnd, const HitQuery& query,
                       RayCounts& counts) const;
};

}  // namespace specula
