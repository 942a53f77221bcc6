#pragma once
/// The pixel inspector: why a pixel has its colour.
///
/// `inspectPixel` re-traces one pixel with Tracer::tracePixel — the render's
/// own code path and settings — while a RayTreeRecorder keeps every step the
/// tracer reports through its TraceRecorder hooks: each ray (primary,
/// reflection, refraction) with its origin, direction, t range, weight and
/// returned colour; each hit with the OSG drawable and node path it came
/// from, barycentrics, normals, uv, material flags, mip level; each light's
/// terms and shadow-ray verdict. The verdict is the tracer's; which object
/// blocked the light (and which `castShadow 0` objects the shadow ray passed
/// through) is found afterwards by walking the recorded shadow ray hit by hit.
///
/// A RayTree is plain data that owns copies of everything it shows (names,
/// materials), so it stays valid after the scene it was traced on is gone —
/// the GUI keeps one pinned across re-renders.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/render/settings.h"
#include "core/render/tracer.h"
#include "core/scene/scene.h"

namespace specula {

/// A render triangle resolved to the OSG object it came from.
struct ObjectRef {
    uint32_t triangle = 0;           // index into RenderScene::triangles
    uint32_t drawable = 0;           // index into RenderScene::drawables
    uint32_t primitiveSet = 0;       // osg::PrimitiveSet index within the geometry
    uint32_t primitiveIndex = 0;     // triangle ordinal within the drawable
    std::string path;                // DrawableRecord::pathString, "root/room/floor[Geometry]"
    std::vector<std::string> names;  // the node names along the path, root first ("[Class]" where unnamed)
};

ObjectRef objectRef(const RenderScene& scene, uint32_t triangle, uint32_t instance = ~0u);

/// One surface hit as the tracer interpreted it (Tracer::surfaceHit).
struct HitRecord {
    ObjectRef object;
    float t = 0;         // ray parameter (units of |direction|)
    float u = 0, v = 0;  // barycentrics of vertices 1 and 2; vertex 0 has 1 - u - v
    Vec3 point, geometricNormal, shadingNormal;
    bool frontFace = true;
    Vec2 uv;
    Vec4 vertexColor;
    uint32_t materialIndex = 0;
    Material material;                          // a copy of RenderScene::materials[materialIndex]
    std::string textureName;                    // empty when untextured
    std::string textureFormat;                  // Texture::format ("RGB8", "L8", ...)
    BaseFormat textureBase = BaseFormat::RGBA;  // GL base format, which the TexEnv table depends on
};

/// One crossing of a shadow ray with a surface, found by the diagnostic walk.
struct ShadowCrossing {
    ObjectRef object;
    float t = 0;  // parameter along the recorded shadow ray
    Vec3 point;
    bool tints = false;  // a dielectric crossed with --shadow-through-glass tinted (or, as a
                         // blocker, glass whose transmission brought the light to zero)
    /// A blended surface crossed with --shadow-through-alpha transmit: its
    /// fragment alpha (the light goes on scaled by 1 - alpha); -1 otherwise.
    float alpha = -1;
};

/// What lies along one shadow ray. The lit/blocked verdict is the tracer's
/// (LightTerm::shadow); this only names objects.
struct ShadowDiagnosis {
    std::vector<ShadowCrossing> passedThrough;  // castShadow 0 (or tinting glass) objects, in ray order
    std::optional<ShadowCrossing> blocker;      // the first shadow caster, if any
    /// True when the walk's finding (blocker or none) agrees with the tracer's
    /// verdict. False would mean the occlusion query and the closest-hit
    /// query disagree (a grazing edge) — worth showing, never hidden.
    bool agreesWithTracer = true;
};

struct LightRecord {
    LightTerm term;    // exactly as the tracer reported it
    std::string name;  // Light::name
    int lightNum = 0;
    bool directional = false, spot = false, headlight = false;
    ShadowDiagnosis diagnosis;  // meaningful when term.shadow != NotTraced
};

struct RayNode {
    int id = 0, parent = -1;
    RayKind kind = RayKind::Primary;
    Ray ray;
    Vec3 weight{1, 1, 1};             // factor of this ray's colour in its parent's colour
    int depthLeft = 0;                // bounces still allowed after this ray's hit
    std::optional<HitRecord> hit;     // empty on a miss
    std::vector<LightRecord> lights;  // one per scene light, in RenderScene::lights order
    std::optional<LocalTerms> local;  // the local shading at the hit
    Vec3 color;                       // what the ray returned (background on a miss)
    std::vector<int> children;        // ids of the secondary rays spawned at the hit
    /// Why the ray was not cast ("min-weight": its path weight fell below
    /// RenderSettings::minWeight); empty for a ray that was traced. A cut ray
    /// has no hit and returns black.
    std::string cut;
};

struct RayTree {
    int x = 0, y = 0;
    Vec3 color;        // Tracer::tracePixel's result, unclamped
    RayCounts counts;  // rays the tracer counted for this pixel
    Vec3 background;
    std::string sceneName;
    /// World position of the scene frame (RenderScene::origin): every point
    /// in the tree is in the scene frame, world = point + origin.
    Vec3d origin;
    RenderSettings settings;
    std::vector<RayNode> nodes;  // every ray; parents precede children
    /// The primary rays, one per sample (RenderSettings::spp), each with
    /// weight 1/spp; the pixel's colour is the sum of weight x colour.
    std::vector<int> roots;

    /// The primary ray of the first sample (the only one when spp = 1).
    const RayNode& root() const { return nodes[size_t(roots.front())]; }
    /// The deepest generation reached: 0 when only the primary ray was cast.
    int generations() const;
};

/// The TraceRecorder that builds a RayTree. One recorder per traced pixel.
class RayTreeRecorder final : public TraceRecorder {
public:
    RayTreeRecorder(const RenderScene& scene, RayTree& out) : m_scene(scene), m_tree(out) { out.origin = scene.origin; }
    int beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft) override;
    void hit(int rayId, const Hit& hit, const SurfaceHit& sh) override;
    void light(int rayId, const LightTerm& term) override;
    void local(int rayId, const LocalTerms& terms) override;
    void endRay(int rayId, Vec3 color) override;
    void cut(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft, const char* reason) override;

private:
    const RenderScene& m_scene;
    RayTree& m_tree;
};

/// Walks `shadow` with Accelerator::intersect from its origin and names what
/// it crosses, as the tracer's shadow query decides: through its alpha-test
/// filter, past points and lines, skipping (and listing) `castShadow 0`
/// surfaces, dielectrics under `--shadow-through-glass tinted` and blended
/// surfaces under `--shadow-through-alpha transmit`, up to the first caster
/// (or the crossing that brings the light to zero).
ShadowDiagnosis diagnoseShadowRay(const Tracer& tracer, const Accelerator& accel, const Ray& shadow);

/// Re-traces pixel (x, y), y = 0 the top row, exactly as a render with
/// `settings` would (same Tracer, same FTZ/DAZ mode as the render workers).
/// Throws specula::Error when the pixel lies outside the image.
RayTree inspectPixel(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings, int x, int y);

/// One line segment of a RayTree for drawing over the scene (the GL viewport).
struct RaySegment {
    enum class Type { Primary, Reflection, Refraction, ShadowLit, ShadowBlocked, Normal };
    Type type = Type::Primary;
    Vec3 from, to;
    int ray = -1;       // RayNode id: the ray itself, or the ray whose hit owns the shadow ray / normal
    int light = -1;     // for shadow segments, the index into RayNode::lights
    bool miss = false;  // a ray that hit nothing, cut at `missLength`
    bool cut = false;   // a ray the tracer did not cast (RayNode::cut), drawn `missLength` / 4 long
};

/// The segments of every ray, shadow ray and hit normal of `tree`. Rays
/// that miss and rays towards directional lights are drawn `missLength`
/// long; blocked shadow rays end at their blocker; normals (the shading
/// normals at hits) are `normalLength` long.
std::vector<RaySegment> raySegments(const RayTree& tree, float missLength, float normalLength);

const char* toString(RayKind k);            // "primary", "shadow", "reflection", "refraction", "transparent"
const char* toString(LightTerm::Shadow s);  // "not-traced", "lit", "blocked"
const char* toString(TexEnvMode m);         // "modulate", "decal", "blend", "replace", "add"

/// The JSON of `specula inspect --json`. Contract (fields are kept): top-level
/// `pixel` [x, y], `color` [r, g, b] (tracer's values), `color8` (the bytes
/// of an 8-bit image, toByte), `ray` (the primary ray node; with spp > 1
/// the first sample's, and `samples` lists every sample's). Every ray node
/// has `kind`, `origin`, `direction`, `tnear`, `tfar` (null = unbounded),
/// `weight`, `depth_left`, `hit` (null on a miss), `local` (null on a miss),
/// `lights` (one per light; its `shadow.ray` is itself a ray node of kind
/// "shadow" whose `hit` is the blocker) and `children` (ray nodes), `color`;
/// a ray the tracer did not cast also has `cut` (its reason, "min-weight").
nlohmann::ordered_json rayTreeJson(const RayTree& tree);

/// The readable tree of `specula inspect`.
std::string rayTreeText(const RayTree& tree);

}  // namespace specula
