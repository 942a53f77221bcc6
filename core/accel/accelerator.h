#pragma once
/// The seam between the tracer and whatever finds ray-triangle hits.
/// Embree sits behind it (core/accel/embree_accel.cpp holds every rtc* call); the
/// OSG kd-tree and no-acceleration paths sit behind it too.
#include <cstdint>
#include <memory>
#include <string>

#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

struct SceneGraphBinding;  // core/scene/scene_graph_map.h: the OSG side, for the OSG paths

struct Ray {
    Vec3 origin;
    Vec3 dir;  // need not be unit length; t is in units of |dir|
    float tnear = 0;
    float tfar = 3.4e38f;
};

/// The closest hit: triangle `prim` of the RenderScene at parameter t, with
/// barycentrics (u, v) of vertices 1 and 2 (vertex 0 has weight 1 - u - v).
struct Hit {
    static constexpr uint32_t kNone = ~0u;
    uint32_t prim = kNone;
    float t = 0, u = 0, v = 0;
    bool valid() const { return prim != kNone; }
    /// RenderScene::instances index of an instanced hit (prim then indexes
    /// RenderScene::protoTriangles), else kNone.
    uint32_t instance = kNone;
};

class HitFilter;

/// What building an accelerator object built (Accelerator::buildCounts):
/// structures over triangles and other primitives (a one-level BVH, a
/// prototype's or the flat geometry's bottom level), and top levels over
/// instances alone.
struct AccelBuildCounts {
    uint32_t bottomLevel = 0, topLevel = 0;
};

/// What a filtered query (Accelerator::intersectFiltered) passes to the
/// hit filter about its ray: the ray cone (for the alpha test's texture
/// level of detail) and whether the ray is the camera's (face culling).
struct HitQuery {
    const HitFilter* filter = nullptr;
    float coneWidth = 0, coneSpread = 0;
    bool camera = false;
};

/// Decides whether a candidate hit on a triangle whose material is
/// filtered() counts (GL's alpha test; face culling for camera rays). A
/// rejected candidate is no hit: the ray goes on to the next surface.
/// The tracer implements it (core/render/fragment_state.h). Thread-safe.
class HitFilter {
public:
    virtual ~HitFilter() = default;
    virtual bool accept(const Ray& ray, const Hit& candidate, const HitQuery& query) const = 0;
};

class Accelerator {
public:
    virtual ~Accelerator() = default;
    virtual const char* name() const = 0;
    /// Closest hit along the ray within [tnear, tfar]. Thread-safe.
    virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
    /// True when any triangle whose material casts shadows lies within
    /// [tnear, tfar]; triangles with `castShadow 0` are passed through. Thread-safe.
    virtual bool occluded(const Ray& ray) const = 0;
    /// Closest hits of a packet of n <= kPacket rays that share an origin and
    /// point alike (primary rays of neighbouring pixels); an accelerator may
    /// trace them together. `found[i]` says whether ray i hit. The answer for
    /// a ray may differ from intersect()'s in the last bit, but depends only
    /// on the packet: the same rays give the same hits. Thread-safe.
    static constexpr int kPacket = 8;
    virtual void intersectPacket(const Ray* rays, Hit* hits, bool* found, int n) const {
        for (int i = 0; i < n; ++i) found[i] = intersect(rays[i], hits[i]);
    }
    /// intersect, occluded and intersectPacket with `query.filter` asked
    /// about every candidate on a filtered triangle (none is asked about the
    /// others); a null filter accepts all. The tracer calls these only for
    /// scenes with filtered materials, so other scenes pay nothing.
    virtual bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const = 0;
    virtual bool occludedFiltered(const Ray& ray, const HitQuery& query) const = 0;
    virtual void intersectPacketFiltered(const Ray* rays, Hit* hits, bool* found, int n, const HitQuery& query) const {
        for (int i = 0; i < n; ++i) found[i] = intersectFiltered(rays[i], hits[i], query);
    }
    /// Bytes this accelerator holds beyond the RenderScene it was built over:
    /// its index structure and its own copies of what it traces (the timings'
    /// `memory.bvh_bytes`; what each kind counts: docs/performance.md, "Memory").
    virtual uint64_t memoryBytes() const = 0;
    /// memoryBytes() plus what the accelerator keeps alive that `scene`, the
    /// one it traces now, does not hold (measureMemory's `bvh_bytes`).
    virtual uint64_t memoryBytesBeside(const RenderScene& scene) const {
        (void)scene;
        return memoryBytes();
    }
    /// occluded() of each ray i < n <= kPacket with active[i] (occludedFiltered
    /// with `*query` when query is not null) into blocked[i]; false where
    /// inactive. An accelerator may trace them together, answering each ray
    /// as occluded() does. The tracer hands it a primary packet's shadow rays
    /// to one light. Thread-safe.
    virtual void occludedPacket(const Ray* rays, const bool* active, bool* blocked, int n,
                                const HitQuery* query) const {
        for (int i = 0; i < n; ++i)
            blocked[i] = active[i] && (query ? occludedFiltered(rays[i], *query) : occluded(rays[i]));
    }
    /// What this object's construction built (the engine's own count, for
    /// the workbench's EditCost). The default: one structure over every
    /// triangle (the OSG paths).
    virtual AccelBuildCounts buildCounts() const { return {1, 0}; }
};

/// Builds the accelerator of the given kind over `scene`. The OSG paths
/// (kdtree, none) trace the graph `scene` was extracted from and need its
/// binding `graph`; Embree reads only `scene`. Every kind keeps what it
/// traces (Embree and the OSG paths copy the triangles they need; the OSG
/// paths also hold the graph), so `scene` and `graph` may be moved (as a
/// PreparedScene is) or destroyed once this returns.
/// Throws specula::Error when the kind is not available or an OSG kind has
/// no graph.
/// `buildThreads`: how many of Embree's bottom-level structures (one per
/// prototype) may build at once (0: one per core, 1: one after the other);
/// the BVHs are the same either way.
std::unique_ptr<Accelerator> createAccelerator(AccelKind kind, const RenderScene& scene,
                                               const SceneGraphBinding* graph = nullptr, int buildThreads = 0);

/// True when `a` and `b` have the same triangles at the same positions with
/// the same shadow-casting flags: everything an accelerator is built from.
/// An Embree BVH built over `a` then traces `b` exactly as one built over `b`
/// (it keeps its own copy of the triangles); the workbench and the Python
/// module reuse it across edits of lights and materials this way.
bool sameGeometry(const RenderScene& a, const RenderScene& b);

/// The Embree BVH (core/accel/embree_accel.cpp).
std::unique_ptr<Accelerator> createEmbreeAccelerator(const RenderScene& scene, int buildThreads = 0);

/// sameGeometry but for the instances' transforms: what the bottom levels
/// of an instanced Embree BVH are built from is the same in `a` and `b`.
bool sameBottomLevels(const RenderScene& a, const RenderScene& b);

/// A new Embree accelerator for `moved`, whose instances may have other
/// transforms than those `built` was built over, sharing every bottom level
/// (prototypes and the flat geometry), the device and the buffers with
/// `built`: only a top level is built (buildCounts() {0, 1}). `built` stays
/// valid and unchanged for whoever still traces it. Null when it cannot: not
/// Embree, a scene without instances (one level), or bottom levels that are
/// not exactly `moved`'s (checked against the accelerator's own copies).
std::unique_ptr<Accelerator> withMovedInstances(const Accelerator& built, const RenderScene& moved);

}  // namespace specula
