// Every Embree call of Specula lives in this file, behind the Accelerator
// seam, so the OSG paths and Embree share the rest.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "core/accel/accelerator.h"
#include "core/accel/embree_devices.h"
#include "core/base/error.h"
#include "core/base/mutant.h"
#include "core/scene/home_camera.h"
#include "core/scene/instancing.h"

namespace specula {

namespace {

void embreeError(void*, RTCError code, const char* str) {
    // Errors surface through rtcGetDeviceError after each build step; this
    // callback only keeps Embree from printing on its own.
    (void)code;
    (void)str;
}

/// Occlusion filter on the geometry of `castShadow 0` triangles: every
/// candidate hit is rejected, so shadow rays pass through.
void passThroughFilter(const RTCFilterFunctionNArguments* args) {
    for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

/// Every query's context: Embree's, then the query the hit filter needs
/// (null: accept every candidate).
struct FilterContext {
    RTCIntersectContext ctx;
    const HitQuery* query = nullptr;
    /// The query's rays in the scene frame, by ray id: inside an instance
    /// the filters see the ray in the instance's object space.
    const Ray* worldRays = nullptr;
    /// The accelerator asked: its top level's instances (the bottom levels,
    /// and so the geometries' user data, may be shared by several).
    const class EmbreeAccelerator* accel = nullptr;
};

/// What a filtered geometry's user data tells the filters: the geometry's
/// slot, or for a prototype's bottom-level geometry its prototype (the
/// accelerator that makes the candidate's Hit comes with the query context).
class EmbreeAccelerator;
struct FilterUser {
    int slot = 0;            // flat geometries: index of m_primOf
    int prototype = -1;      // bottom-level geometry of this prototype
    bool materials = false;  // some instance of the prototype casts no shadow or is filtered
};
void hitFilter(const RTCFilterFunctionNArguments* args);
void instanceIntersectFilter(const RTCFilterFunctionNArguments* args);
void instanceOccludedFilter(const RTCFilterFunctionNArguments* args);

/// GL's aliased points are screen-aligned squares: the disc Embree
/// intersects circumscribes the square, and this filter keeps only hits
/// inside it (measured along the camera's right and up axes).
struct SquarePoints {
    std::vector<float> centreHalf;  // x, y, z, half side per point
    Vec3 right, up;
};

void squarePointFilter(const RTCFilterFunctionNArguments* args) {
    const auto* sq = static_cast<const SquarePoints*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        const float t = RTCRayN_tfar(args->ray, args->N, i);
        const Vec3 o{RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                     RTCRayN_org_z(args->ray, args->N, i)};
        const Vec3 d{RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                     RTCRayN_dir_z(args->ray, args->N, i)};
        const float* c = &sq->centreHalf[4 * size_t(prim)];
        const Vec3 q = o + d * t - Vec3{c[0], c[1], c[2]};
        if (!(std::fabs(dot(q, sq->right)) <= c[3] && std::fabs(dot(q, sq->up)) <= c[3])) args->valid[i] = 0;
    }
}

/// Embree's memory monitor: `bytes` > 0 allocated, < 0 freed; never refuses.
bool countEmbreeBytes(void* user, ssize_t bytes, bool) {
    static_cast<std::atomic<int64_t>*>(user)->fetch_add(int64_t(bytes), std::memory_order_relaxed);
    return true;
}

/// Embree's own test of a ray it can traverse (RayK::valid, asserted in
/// Debian's build): origin and direction within 1.844e18 (FLT_LARGE), a
/// segment that is not NaN. Other rays (a scene of 1e30 coordinates, a NaN
/// from degenerate input) are answered as misses instead of reaching it.
bool embreeCanTrace(const Ray& r) {
    constexpr float kLarge = 1.844e18f;
    return std::fabs(r.origin.x) <= kLarge && std::fabs(r.origin.y) <= kLarge && std::fabs(r.origin.z) <= kLarge &&
           std::fabs(r.dir.x) <= kLarge && std::fabs(r.dir.y) <= kLarge && std::fabs(r.dir.z) <= kLarge &&
           !std::isnan(r.tnear) && !std::isnan(r.tfar);
}

/// Creating an Embree device costs a tenth of a millisecond or more (its
/// task scheduler and allocators are set up), far more than building the
/// BVH of a small scene: the device of the last accelerator released is
/// kept, idle, for the next one. A device serves one EmbreeShared at a time,
/// so its memory monitor still counts that accelerator's bytes alone: it
/// goes back only when Embree's count on it is zero again (every scene
/// released) and no error was raised on it, and starts its next use at zero.
class IdleDevice {
public:
    ~IdleDevice() {
        if (m_device) rtcReleaseDevice(m_device);
    }
    /// The idle device, or a new one; its monitor counts into `bytes`.
    RTCDevice take(std::atomic<int64_t>* bytes) {
        RTCDevice d = nullptr;
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            std::swap(d, m_device);
        }
        if (d) {
            rtcGetDeviceError(d);  // this thread's code, NONE when the last use read its own
        } else {
            d = rtcNewDevice("verbose=0");
            if (!d) return nullptr;
            m_created.fetch_add(1, std::memory_order_relaxed);
            rtcSetDeviceErrorFunction(d, embreeError, nullptr);
        }
        // Counts what Embree allocates for this device (BVH, build buffers).
        rtcSetDeviceMemoryMonitorFunction(d, countEmbreeBytes, bytes);
        return d;
    }
    /// `d` done with: kept when `reusable` and none is kept yet, else released.
    void give(RTCDevice d, bool reusable) {
        if (!d) return;
        rtcSetDeviceMemoryMonitorFunction(d, nullptr, nullptr);
        if (reusable) {
            std::lock_guard<std::mutex> lock(m_mutex);
            if (!m_device) {
                m_device = d;
                return;
            }
        }
        rtcReleaseDevice(d);
    }

    uint64_t created() const { return m_created.load(std::memory_order_relaxed); }

private:
    std::mutex m_mutex;
    RTCDevice m_device = nullptr;
    std::atomic<uint64_t> m_created{0};
};

IdleDevice& idleDevice() {
    static IdleDevice idle;  // constructed after Embree's own statics, so released before them
    return idle;
}

// Triangle geometries 0-3 (see buildFlat); 4 lines, 5 points.
constexpr int kTriSlots = 4, kLineSlot = 4, kPointSlot = 5, kSlots = 6;

/// What accelerators over the same bottom levels share, reference counted:
/// the device, the copies of vertices and indices Embree reads, the
/// bottom-level scenes (one per prototype, one for the flat geometry) and
/// the geometries' filter data. An accelerator made for moved instances
/// (withMovedInstances) holds the same part and builds only its own top
/// level, so the accelerator it was made from stays valid for whoever still
/// traces it.
struct EmbreeShared {
    ~EmbreeShared() {
        for (RTCScene b : blas)
            if (b) rtcReleaseScene(b);
        if (flat) rtcReleaseScene(flat);
        idleDevice().give(device, built && embreeBytes.load(std::memory_order_relaxed) == 0);
    }
    std::atomic<int64_t> embreeBytes{0};  // Embree's allocations on the device, net
    /// Device bytes of the top levels alive on the device, each measured
    /// around its build (EmbreeAccelerator::m_topBytes), so an accelerator
    /// reports the shared part and its own top level but not another's.
    /// Top levels are built and released under topMutex, so each
    /// measurement sees only its own allocations.
    int64_t topLevelBytes = 0;
    std::mutex topMutex;
    RTCDevice device = nullptr;
    /// Built without an error (none raised on the device since): only then
    /// is the device reused (IdleDevice).
    bool built = false;
    std::vector<float> vertices;
    std::vector<uint32_t> indices[kTriSlots];
    std::vector<uint32_t> primOf[kSlots];       // Embree primID -> RenderScene record, per geometry
    int geomSlot[kSlots] = {0, 1, 2, 3, 4, 5};  // Embree geomID (of the flat geometries) -> index of primOf
    std::vector<float> curveVerts, pointVerts;  // x, y, z, radius
    std::vector<uint32_t> curveIndex;
    SquarePoints square;
    FilterUser flatUser[kTriSlots];
    /// Two levels (the scene has instances): the flat geometries are a
    /// bottom-level scene of their own, instanced once with the identity, so
    /// the top level holds instances only.
    bool twoLevel = false;
    RTCScene flat = nullptr;  // null: no flat geometry, or (one level) attached to the top level
    // The refinement of hits (refine).
    bool refine = false;
    Vec3d origin;
    uint32_t flatTriangles = 0;       // RenderScene::triangleCount()
    std::vector<uint32_t> flatIndex;  // RenderScene::triangles, flattened, for refine
    /// What refine reads as RenderScene::triangles: flatIndex, or the one
    /// geometry's index buffer when a single geometry holds every flat
    /// triangle in order (the usual case: then there is no second copy).
    const uint32_t* flatIdx = nullptr;
    /// The scene's prototype positions and triangles, shared, not copied
    /// (RenderScene::protoPositions, protoTriangles): Embree reads the
    /// triangles as its index buffer, refine both.
    std::shared_ptr<const std::vector<Vec3d>> protoPositions;
    std::shared_ptr<const std::vector<std::array<uint32_t, 3>>> protoTriangles;
    std::vector<uint32_t> protoFirst, protoCount;
    std::vector<float> protoVerts;
    std::vector<FilterUser> protoUser;
    std::vector<RTCScene> blas;  // per prototype
    // What the flat part was built from besides positions and triangles.
    std::vector<WidePrimitive> wide;
    CameraDef camera;

    uint64_t bytes() const {
        uint64_t own = vertices.capacity() * sizeof(float);
        for (int g = 0; g < kTriSlots; ++g) own += indices[g].capacity() * sizeof(uint32_t);
        for (int g = 0; g < kSlots; ++g) own += primOf[g].capacity() * sizeof(uint32_t);
        own += (curveVerts.capacity() + pointVerts.capacity() + square.centreHalf.capacity()) * sizeof(float) +
               curveIndex.capacity() * sizeof(uint32_t);
        own += flatIndex.capacity() * sizeof(uint32_t) + protoVerts.capacity() * sizeof(float) +
               (protoFirst.capacity() + protoCount.capacity()) * sizeof(uint32_t) +
               protoUser.capacity() * sizeof(FilterUser) + wide.capacity() * sizeof(WidePrimitive);
        return own;  // Embree's own: EmbreeAccelerator::memoryBytes
    }
    /// The prototype arrays it reads, unless `scene` holds these very ones.
    uint64_t protoBytesBeside(const RenderScene& scene) const {
        uint64_t b = 0;
        if (protoPositions && !scene.protoPositions.sharesWith(protoPositions))
            b += protoPositions->capacity() * sizeof(Vec3d);
        if (protoTriangles && !scene.protoTriangles.sharesWith(protoTriangles))
            b += protoTriangles->capacity() * sizeof(protoTriangles->front());
        return b;
    }
};

/// Whether every instance of `scene` has its matrix (RenderScene::instanceToWorld).
bool hasMatrices(const RenderScene& scene) {
    return scene.instances.empty() ||
           (scene.instanceToWorld && scene.instanceToWorld->size() == scene.instances.size());
}

/// Whether a prototype's geometry needs the filters' per-instance material
/// tests: some instance of it casts no shadow or has a filtered material.
std::vector<bool> prototypesNeedingFilters(const RenderScene& scene) {
    std::vector<bool> needs(scene.prototypes.size(), false);
    for (const InstanceRecord& r : scene.instances) {
        const Material& m = scene.materials[r.material];
        if (r.prototype < needs.size() && (!m.castShadow || m.filtered())) needs[r.prototype] = true;
    }
    return needs;
}

/// Flat triangle t's geometry slot (see buildFlat).
int flatSlot(const RenderScene& scene, uint32_t t) {
    const Material& m = scene.materials[scene.triangleMaterial[t]];
    return (m.castShadow ? 0 : 1) + (m.filtered() ? 2 : 0);
}

class EmbreeAccelerator final : public Accelerator {
public:
    /// Builds everything: the bottom levels and the top level.
    explicit EmbreeAccelerator(const RenderScene& scene, int buildThreads = 0)
        : m_s(std::make_shared<EmbreeShared>()), m_buildThreads(buildThreads) {
        if (!hasMatrices(scene)) throw Error("Embree: the scene's instances have no matrices");
        EmbreeShared& s = *m_s;
        s.device = idleDevice().take(&s.embreeBytes);
        if (!s.device) throw Error("Embree: could not create a device");
        m_scene = newScene();
        s.twoLevel = !scene.instances.empty();
        s.refine = scene.instancing;
        s.origin = scene.origin;  // before the instances, which move into the scene frame
        if (s.twoLevel) s.flat = newScene();
        buildFlat(scene, s.twoLevel ? s.flat : m_scene);
        bool anyFlat = false;
        for (int g = 0; g < kSlots; ++g) anyFlat |= !s.primOf[g].empty();
        if (s.twoLevel) {
            if (anyFlat) {
                rtcCommitScene(s.flat);
                ++m_built.bottomLevel;
            } else {
                rtcReleaseScene(s.flat);
                s.flat = nullptr;
            }
            addInstances(scene);
            buildTopLevel(scene);
        } else {
            rtcCommitScene(m_scene);
            ++m_built.bottomLevel;  // one BVH over every triangle
        }
        checkBuilt();
        setPacketBounds(scene);
        s.built = true;
    }

    /// A top level of its own over `moved`'s instances, on the bottom levels
    /// of `shared` (withMovedInstances has checked they are `moved`'s).
    EmbreeAccelerator(std::shared_ptr<EmbreeShared> shared, const RenderScene& moved) : m_s(std::move(shared)) {
        m_scene = newScene();
        buildTopLevel(moved);
        checkBuilt();
        setPacketBounds(moved);
    }
    ~EmbreeAccelerator() override { releaseTopLevel(); }

    const char* name() const override { return "embree"; }
    AccelBuildCounts buildCounts() const override { return m_built; }
    const std::shared_ptr<EmbreeShared>& shared() const { return m_s; }

    bool intersect(const Ray& ray, Hit& hit) const override { return intersectFiltered(ray, hit, HitQuery()); }
    bool occluded(const Ray& ray) const override { return occludedFiltered(ray, HitQuery()); }
    void intersectPacket(const Ray* rays, Hit* hits, bool* found, int n) const override {
        intersectPacketFiltered(rays, hits, found, n, HitQuery());
    }

    /// embreeCanTrace, and in every instance's frame: the ray Embree makes
    /// there (L^-1 (o - T), L^-1 d) within its 1.844e18 too, bounded through
    /// the instances' largest reach (instanceReach). Extraction flattens a
    /// copy whose reach would bound world rays nearer than about 5e8 from
    /// the scene origin; a ray beyond is a miss, as one beyond 1.8e18 is.
    bool canTrace(const Ray& r) const {
        if (!embreeCanTrace(r)) return false;
        if (m_reach == 0) return true;
        constexpr double kLocal = 0.5 * 1.844e18;  // margin for Embree's float inverse
        const double o = std::fmax(std::fabs(r.origin.x), std::fmax(std::fabs(r.origin.y), std::fabs(r.origin.z)));
        const double d = std::fmax(std::fabs(r.dir.x), std::fmax(std::fabs(r.dir.y), std::fabs(r.dir.z)));
        return m_reach * o + m_reachOffset <= kLocal && m_reach * d <= kLocal;
    }

    bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const override {
        if (!canTrace(ray)) {
            hit.prim = Hit::kNone;
            return false;
        }
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.query = &query;
        fc.worldRays = &ray;
        fc.accel = this;
        RTCRayHit rh;
        rh.ray.org_x = ray.origin.x;
        rh.ray.org_y = ray.origin.y;
        rh.ray.org_z = ray.origin.z;
        rh.ray.dir_x = ray.dir.x;
        rh.ray.dir_y = ray.dir.y;
        rh.ray.dir_z = ray.dir.z;
        rh.ray.tnear = ray.tnear;
        rh.ray.tfar = ray.tfar;
        rh.ray.time = 0;
        rh.ray.mask = ~0u;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(m_scene, &fc.ctx, &rh);
        if (!toHit(rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v, hit)) return false;
        if (m_s->refine) refine(ray.origin, ray.dir, hit);
        return true;
    }

    /// Scene-frame vertices of a flat or instanced triangle hit.
    void hitVertices(const Hit& h, Vec3 p[3]) const {
        const EmbreeShared& s = *m_s;
        if (h.instance == Hit::kNone) {
            for (int k = 0; k < 3; ++k) {
                const float* v = &s.vertices[3 * size_t(s.flatIdx[3 * size_t(h.prim) + k])];
                p[k] = {v[0], v[1], v[2]};
            }
            return;
        }
        const double* toWorld = (*m_toWorld)[h.instance].data();
        for (int k = 0; k < 3; ++k)
            p[k] = instancePoint(toWorld, (*s.protoPositions)[(*s.protoTriangles)[h.prim][k]], s.origin);
    }

    /// t, u, v by the one formula of refineHit (RenderScene::instancing).
    void refine(Vec3 org, Vec3 dir, Hit& h) const {
        if (h.prim >= m_s->flatTriangles && h.instance == Hit::kNone) return;  // a point or segment
        Vec3 p[3];
        hitVertices(h, p);
        refineHit(p[0], p[1], p[2], org, dir, h.t, h.u, h.v);
        if (SPECULA_MUTANT("embree-uv-swapped")) std::swap(h.u, h.v);  // as toHit's, which this replaces
    }

    /// A filter's candidate as a RenderScene hit.
    Hit candidate(const FilterUser& fu, const RTCFilterFunctionNArguments* args, unsigned i, Ray& r) const {
        const unsigned N = args->N;
        r.origin = {RTCRayN_org_x(args->ray, N, i), RTCRayN_org_y(args->ray, N, i), RTCRayN_org_z(args->ray, N, i)};
        r.dir = {RTCRayN_dir_x(args->ray, N, i), RTCRayN_dir_y(args->ray, N, i), RTCRayN_dir_z(args->ray, N, i)};
        r.tnear = RTCRayN_tnear(args->ray, N, i);
        if (fu.prototype >= 0 || m_s->twoLevel) {  // t is the same along the object-space ray
            const Ray& w =
                reinterpret_cast<const FilterContext*>(args->context)->worldRays[RTCRayN_id(args->ray, N, i)];
            r.origin = w.origin;
            r.dir = w.dir;
        }
        Hit h;
        const unsigned primID = RTCHitN_primID(args->hit, N, i);
        if (fu.prototype >= 0) {
            h.prim = m_s->protoFirst[size_t(fu.prototype)] + primID;
            h.instance = instanceOfGeom(args->context->instID[0]);
        } else {
            h.prim = m_s->primOf[fu.slot][primID];
        }
        h.t = RTCRayN_tfar(args->ray, N, i);  // the candidate's distance, during the filter
        h.u = RTCHitN_u(args->hit, N, i);
        h.v = RTCHitN_v(args->hit, N, i);
        r.tfar = h.t;
        if (m_s->refine || fu.prototype >= 0) refine(r.origin, r.dir, h);
        return h;
    }
    /// Whether instance `i`'s material casts shadows / is filtered.
    bool instanceCasts(uint32_t i) const { return m_instances[i].castShadow; }
    bool instanceFiltered(uint32_t i) const { return m_instances[i].filtered; }
    /// Instance i is top-level geometry m_firstInstance + i (attached by id).
    uint32_t instanceOfGeom(unsigned geomID) const { return geomID - m_firstInstance; }

    /// One of Embree's answers as a RenderScene hit (single ray or packet lane).
    bool toHit(unsigned geomID, unsigned instID, unsigned primID, float t, float u, float v, Hit& hit) const {
        if (geomID == RTC_INVALID_GEOMETRY_ID) {
            hit.prim = Hit::kNone;
            hit.instance = Hit::kNone;
            return false;
        }
        hit.instance = Hit::kNone;
        if (instID != RTC_INVALID_GEOMETRY_ID && instID != m_flatInstance) {
            hit.instance = instanceOfGeom(instID);
            hit.prim = m_s->protoFirst[m_instances[hit.instance].prototype] + primID;
            hit.t = t;
            hit.u = u;
            hit.v = v;
            return true;
        }
        const int slot = m_s->geomSlot[geomID < kSlots ? geomID : 0];
        hit.prim = m_s->primOf[slot][primID];
        hit.t = t;
        if (slot >= kLineSlot) {  // a segment's u runs from vertex a to b; a point has one vertex
            hit.u = slot == kLineSlot ? u : 0.f;
            hit.v = 0.f;
            return true;
        }
        hit.u = SPECULA_MUTANT("embree-uv-swapped") ? v : u;
        hit.v = SPECULA_MUTANT("embree-uv-swapped") ? u : v;
        return true;
    }

    /// Embree's 8-wide packet kernel, the inactive lanes masked off: for
    /// coherent rays it traverses the BVH once for all of them.
    void intersectPacketFiltered(const Ray* rays, Hit* hits, bool* found, int n, const HitQuery& query) const override {
        static_assert(kPacket == 8, "rtcIntersect8");
        // A packet none of whose rays comes near the scene's box misses
        // everything: answered without the packet's set-up and Embree's call
        // (most primary packets of a scene framed with sky around it).
        bool any = false;
        for (int i = 0; i < n && !any; ++i) any = mayEnterBounds(rays[i]);
        if (!any) {
            for (int i = 0; i < n; ++i) {
                hits[i].prim = Hit::kNone;
                found[i] = false;
            }
            return;
        }
        alignas(32) int valid[8];
        alignas(32) RTCRayHit8 rh;
        for (int i = 0; i < 8; ++i) {
            const Ray& r = rays[i < n ? i : 0];
            valid[i] = i < n && canTrace(r) ? -1 : 0;
            rh.ray.org_x[i] = r.origin.x;
            rh.ray.org_y[i] = r.origin.y;
            rh.ray.org_z[i] = r.origin.z;
            rh.ray.dir_x[i] = r.dir.x;
            rh.ray.dir_y[i] = r.dir.y;
            rh.ray.dir_z[i] = r.dir.z;
            rh.ray.tnear[i] = r.tnear;
            rh.ray.tfar[i] = r.tfar;
            rh.ray.time[i] = 0;
            rh.ray.mask[i] = ~0u;
            rh.ray.id[i] = unsigned(i);
            rh.ray.flags[i] = 0;
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        fc.query = &query;
        fc.worldRays = rays;
        fc.accel = this;
        rtcIntersect8(valid, m_scene, &fc.ctx, &rh);
        for (int i = 0; i < n; ++i) {
            found[i] = toHit(rh.hit.geomID[i], rh.hit.instID[0][i], rh.hit.primID[i], rh.ray.tfar[i], rh.hit.u[i],
                             rh.hit.v[i], hits[i]);
            if (found[i] && m_s->refine) refine(rays[i].origin, rays[i].dir, hits[i]);
        }
    }

    bool occludedFiltered(const Ray& ray, const HitQuery& query) const override {
        if (!canTrace(ray)) return false;
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.query = &query;
        fc.worldRays = &ray;
        fc.accel = this;
        RTCRay r;
        r.org_x = ray.origin.x;
        r.org_y = ray.origin.y;
        r.org_z = ray.origin.z;
        r.dir_x = ray.dir.x;
        r.dir_y = ray.dir.y;
        r.dir_z = ray.dir.z;
        r.tnear = ray.tnear;
        r.tfar = ray.tfar;
        r.time = 0;
        r.mask = ~0u;
        r.id = 0;
        r.flags = 0;
        rtcOccluded1(m_scene, &fc.ctx, &r);
        return r.tfar < 0;  // Embree sets tfar to -inf on a hit
    }

    /// What Embree holds now on the device (its count, after the build's
    /// temporary buffers are freed) but the top levels of other accelerators
    /// sharing these bottom levels (withMovedInstances), plus the vertex,
    /// index and primitive tables given to it and the per-instance flags.
    /// The shared part is in the report of every accelerator sharing it: two
    /// such reports are not to be added up. The instance matrices are the
    /// scene's (RenderScene::instanceToWorld), not counted here.
    uint64_t memoryBytes() const override {
        int64_t device;
        {
            std::lock_guard<std::mutex> lock(m_s->topMutex);
            device = m_s->embreeBytes.load(std::memory_order_relaxed) - m_s->topLevelBytes + m_topBytes;
        }
        return m_s->bytes() + uint64_t(device > 0 ? device : 0) + m_instances.capacity() * sizeof(Instance);
    }
    /// The matrices and the prototype arrays too when `scene` does not hold
    /// the arrays this accelerator reads (it was built over another scene
    /// with the same geometry, which sameGeometry allows): then they are its own.
    uint64_t memoryBytesBeside(const RenderScene& scene) const override {
        const bool own = m_toWorld && m_toWorld != scene.instanceToWorld;
        return memoryBytes() + (own ? m_toWorld->capacity() * sizeof(AffineMatrix) : 0) + m_s->protoBytesBeside(scene);
    }

    /// Embree's 8-wide occlusion kernel over the active lanes; rays it
    /// cannot trace are unblocked, as in occludedFiltered.
    void occludedPacket(const Ray* rays, const bool* active, bool* blocked, int n,
                        const HitQuery* query) const override {
        static_assert(kPacket == 8, "rtcOccluded8");
        alignas(32) int valid[8];
        alignas(32) RTCRay8 r;
        int first = -1;
        for (int i = 0; i < 8; ++i) {
            valid[i] = i < n && active[i] && canTrace(rays[i]) ? -1 : 0;
            if (valid[i] && first < 0) first = i;
        }
        if (first < 0) {
            for (int i = 0; i < n; ++i) blocked[i] = false;
            return;
        }
        for (int i = 0; i < 8; ++i) {
            const Ray& s = rays[valid[i] ? i : first];  // inactive lanes copy an active one
            r.org_x[i] = s.origin.x;
            r.org_y[i] = s.origin.y;
            r.org_z[i] = s.origin.z;
            r.dir_x[i] = s.dir.x;
            r.dir_y[i] = s.dir.y;
            r.dir_z[i] = s.dir.z;
            r.tnear[i] = s.tnear;
            r.tfar[i] = s.tfar;
            r.time[i] = 0;
            r.mask[i] = ~0u;
            r.id[i] = unsigned(i);
            r.flags[i] = 0;
        }
        const HitQuery none;
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.query = query ? query : &none;
        fc.worldRays = rays;  // only active lanes are read, by ray id
        fc.accel = this;
        rtcOccluded8(valid, m_scene, &fc.ctx, &r);
        for (int i = 0; i < n; ++i) blocked[i] = valid[i] && r.tfar[i] < 0;
    }

private:
    void releaseTopLevel() {
        if (!m_scene) return;
        std::lock_guard<std::mutex> lock(m_s->topMutex);
        rtcReleaseScene(m_scene);
        m_scene = nullptr;
        m_s->topLevelBytes -= m_topBytes;
        m_topBytes = 0;
    }

    /// addTopLevelInstances and the commit, its device bytes measured
    /// (m_topBytes; see EmbreeShared::topLevelBytes).
    void buildTopLevel(const RenderScene& scene) {
        std::lock_guard<std::mutex> lock(m_s->topMutex);
        const int64_t before = m_s->embreeBytes.load(std::memory_order_relaxed);
        addTopLevelInstances(scene);
        rtcCommitScene(m_scene);
        m_topBytes = m_s->embreeBytes.load(std::memory_order_relaxed) - before;
        m_s->topLevelBytes += m_topBytes;
        ++m_built.topLevel;
    }

    RTCScene newScene() {
        RTCScene sc = rtcNewScene(m_s->device);
        if (!sc)
            throw Error("Embree: could not create a scene (error " +
                        std::to_string(int(rtcGetDeviceError(m_s->device))) + ")");
        rtcSetSceneFlags(sc, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(sc, RTC_BUILD_QUALITY_HIGH);
        return sc;
    }

    /// The device's error after the commits, as an exception (the top level
    /// is released here; the shared part goes with its last holder).
    void checkBuilt() {
        RTCError err = rtcGetDeviceError(m_s->device);
        if (err == RTC_ERROR_NONE) err = m_blasError;  // raised on a builder thread (errors are per thread)
        if (err == RTC_ERROR_NONE) return;
        m_s->built = false;
        releaseTopLevel();
        throw Error("Embree: building the BVH failed (error " + std::to_string(int(err)) +
                    (err == RTC_ERROR_OUT_OF_MEMORY ? ", out of memory" : "") + ")");
    }

    /// The flat triangles, lines and points into `target`: the top level of
    /// a scene without instances, else the flat bottom level.
    void buildFlat(const RenderScene& scene, RTCScene target) {
        EmbreeShared& s = *m_s;
        // Vertex buffer shared by both geometries, padded so Embree may read
        // 16 bytes past the last vertex.
        s.vertices.resize(scene.positions.size() * 3 + 4);
        for (size_t i = 0; i < scene.positions.size(); ++i) {
            s.vertices[3 * i + 0] = scene.positions[i].x;
            s.vertices[3 * i + 1] = scene.positions[i].y;
            s.vertices[3 * i + 2] = scene.positions[i].z;
        }
        s.flatTriangles = uint32_t(scene.triangleCount());
        // Geometry 0: shadow casters; geometry 1: castShadow 0 (pass-through);
        // 2 and 3 the same for filtered materials (alpha test, face culling),
        // the only ones with a hit filter.
        for (uint32_t t = 0; t < scene.triangleCount(); ++t) s.primOf[flatSlot(scene, t)].push_back(t);
        int whole = -1;  // the geometry holding every flat triangle (in order), if one does
        for (int g = 0; g < kTriSlots; ++g)
            if (s.flatTriangles > 0 && s.primOf[g].size() == s.flatTriangles) whole = g;
        if (scene.instancing && whole < 0) {
            s.flatIndex.reserve(size_t(s.flatTriangles) * 3);
            for (uint32_t t = 0; t < s.flatTriangles; ++t)
                for (uint32_t k : scene.triangles[t]) s.flatIndex.push_back(k);
        }
        s.flatIdx = s.flatIndex.data();
        for (int g = 0; g < kTriSlots; ++g) {
            if (s.primOf[g].empty()) continue;
            std::vector<uint32_t>& idx = s.indices[g];
            idx.reserve(s.primOf[g].size() * 3);
            for (uint32_t t : s.primOf[g])
                for (uint32_t k : scene.triangles[t]) idx.push_back(k);
            RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s.vertices.data(), 0,
                                       3 * sizeof(float), scene.positions.size());
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, idx.data(), 0,
                                       3 * sizeof(uint32_t), s.primOf[g].size());
            if (g == whole) s.flatIdx = idx.data();  // primOf[g] is t -> t: its indices are the triangles'
            if (g == 1 || g == 3) rtcSetGeometryOccludedFilterFunction(geom, passThroughFilter);
            if (g >= 2) {
                s.flatUser[g] = {g, -1};
                rtcSetGeometryUserData(geom, &s.flatUser[g]);
                rtcSetGeometryIntersectFilterFunction(geom, hitFilter);
                if (g == 2) rtcSetGeometryOccludedFilterFunction(geom, hitFilter);
            }
            rtcCommitGeometry(geom);
            unsigned id = rtcAttachGeometry(target, geom);
            s.geomSlot[id < kSlots ? id : 0] = g;
            rtcReleaseGeometry(geom);
        }
        if (!scene.widePrims.empty()) addWide(scene, target);
    }

    /// Geometry 4: line segments as flat linear curves, ribbons that face
    /// the ray (a GL line is a screen-space band, and for camera rays a
    /// ray-facing ribbon of the same world width is that band; a round
    /// curve would add caps and a tube's shading GL does not have). Geometry
    /// 5: points as ray-facing discs (GL's smooth points), cut to squares by
    /// squarePointFilter for aliased points. Neither casts shadows: the
    /// occlusion filter passes every shadow ray.
    void addWide(const RenderScene& scene, RTCScene target) {
        EmbreeShared& s = *m_s;
        s.wide = scene.widePrims;
        s.camera = scene.camera;
        const uint32_t first = uint32_t(scene.triangleCount());
        for (uint32_t k = 0; k < scene.widePrims.size(); ++k) {
            const WidePrimitive& w = scene.widePrims[k];
            const auto& tri = scene.triangles[first + k];
            if (w.point) {
                const Vec3& p = scene.positions[tri[0]];
                const float disc = w.square ? w.radius[0] * 1.41421356f : w.radius[0];
                s.pointVerts.insert(s.pointVerts.end(), {p.x, p.y, p.z, disc});
                s.square.centreHalf.insert(s.square.centreHalf.end(),
                                           {p.x, p.y, p.z, w.square ? w.radius[0] : 3.4e38f});
                s.primOf[kPointSlot].push_back(first + k);
            } else {
                const Vec3& a = scene.positions[tri[0]];
                const Vec3& b = scene.positions[tri[1]];
                s.curveIndex.push_back(uint32_t(s.curveVerts.size() / 4));
                s.curveVerts.insert(s.curveVerts.end(), {a.x, a.y, a.z, w.radius[0], b.x, b.y, b.z, w.radius[1]});
                s.primOf[kLineSlot].push_back(first + k);
            }
        }
        Vec3 forward;
        cameraBasis(scene.camera, forward, s.square.right, s.square.up);
        s.curveVerts.resize(s.curveVerts.size() + 4);  // Embree may read 16 bytes past the last vertex
        s.pointVerts.resize(s.pointVerts.size() + 4);
        for (int slot = kLineSlot; slot < kSlots; ++slot) {
            if (s.primOf[slot].empty()) continue;
            RTCGeometry geom;
            if (slot == kLineSlot) {
                geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, s.curveVerts.data(), 0,
                                           4 * sizeof(float), s.curveVerts.size() / 4 - 1);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, s.curveIndex.data(), 0,
                                           sizeof(uint32_t), s.curveIndex.size());
            } else {
                geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_DISC_POINT);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, s.pointVerts.data(), 0,
                                           4 * sizeof(float), s.primOf[kPointSlot].size());
                rtcSetGeometryUserData(geom, &s.square);
                rtcSetGeometryIntersectFilterFunction(geom, squarePointFilter);
            }
            if (!geom) break;  // the device error is reported after the commit
            rtcSetGeometryOccludedFilterFunction(geom, passThroughFilter);
            rtcCommitGeometry(geom);
            unsigned id = rtcAttachGeometry(target, geom);
            if (id < kSlots) s.geomSlot[id] = slot;
            rtcReleaseGeometry(geom);
        }
    }

    /// One bottom-level scene per prototype (its triangles in object
    /// coordinates). A prototype some instance of which casts no shadow or
    /// has a filtered material gets the filters; they read the instance's
    /// material (docs/rendering-model.md, "Instances").
    void addInstances(const RenderScene& scene) {
        EmbreeShared& s = *m_s;
        s.protoPositions = scene.protoPositions.share();
        s.protoTriangles = scene.protoTriangles.share();
        s.protoVerts.resize(scene.protoPositions.size() * 3 + 4);
        for (size_t i = 0; i < scene.protoPositions.size(); ++i) {
            const Vec3 p = scene.protoPositions[i].toFloat();
            s.protoVerts[3 * i + 0] = p.x;
            s.protoVerts[3 * i + 1] = p.y;
            s.protoVerts[3 * i + 2] = p.z;
        }
        const std::vector<bool> needsFilter = prototypesNeedingFilters(scene);
        s.protoUser.resize(scene.prototypes.size());
        s.blas.assign(scene.prototypes.size(), nullptr);
        for (const Prototype& pr : scene.prototypes) {
            s.protoFirst.push_back(pr.firstTriangle);
            s.protoCount.push_back(pr.triangleCount);
        }
        buildPrototypeBlases(scene, needsFilter);
        for (RTCScene b : s.blas) m_built.bottomLevel += b ? 1 : 0;
    }

    /// Prototype p's bottom-level scene, committed; null when Embree could
    /// not make it (the device error is reported after the commit).
    RTCScene buildPrototypeBlas(const RenderScene& scene, size_t p, bool needsFilter) {
        EmbreeShared& s = *m_s;
        const Prototype& pr = scene.prototypes[p];
        RTCScene blas = rtcNewScene(s.device);
        if (!blas) return nullptr;
        rtcSetSceneFlags(blas, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(blas, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!geom) {
            rtcReleaseScene(blas);
            return nullptr;
        }
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, s.protoVerts.data(), 0,
                                   3 * sizeof(float), scene.protoPositions.size());
        // std::array<uint32_t, 3> is Embree's uint3: the scene's triangles are the index buffer.
        static_assert(sizeof(std::array<uint32_t, 3>) == 3 * sizeof(uint32_t), "uint3");
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   s.protoTriangles->data() + pr.firstTriangle, 0, 3 * sizeof(uint32_t),
                                   pr.triangleCount);
        s.protoUser[p] = {0, int(p), needsFilter};
        rtcSetGeometryUserData(geom, &s.protoUser[p]);
        rtcSetGeometryIntersectFilterFunction(geom, instanceIntersectFilter);
        rtcSetGeometryOccludedFilterFunction(geom, instanceOccludedFilter);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(blas, geom);
        rtcReleaseGeometry(geom);
        rtcCommitScene(blas);
        return blas;
    }

    /// Every prototype's BLAS (buildPrototypeBlas) into m_s->blas. They are
    /// independent, so with more than one build thread they are built as
    /// concurrent TBB tasks (Embree allows concurrent commits from TBB
    /// workers; docs/performance.md, "Parallel prepare and build"). One
    /// thread: one after the other, each build parallel inside as before.
    /// An error on a worker is kept in m_blasError: Embree keeps error codes
    /// per thread.
    void buildPrototypeBlases(const RenderScene& scene, const std::vector<bool>& needsFilter) {
        std::vector<RTCScene>& blas = m_s->blas;
        const size_t n = scene.prototypes.size();
        if (m_buildThreads == 1 || n < 2) {
            for (size_t p = 0; p < n; ++p) {
                blas[p] = buildPrototypeBlas(scene, p, needsFilter[p]);
                if (!blas[p]) return;
            }
            return;
        }
        std::vector<RTCError> errors(n, RTC_ERROR_NONE);
        // More than the cores would only oversubscribe them (and TBB warns).
        const int cores = tbb::this_task_arena::max_concurrency();
        tbb::task_arena arena(m_buildThreads > 0 ? std::min(m_buildThreads, cores) : tbb::task_arena::automatic);
        arena.execute([&] {
            tbb::parallel_for(size_t(0), n, [&](size_t p) {
                blas[p] = buildPrototypeBlas(scene, p, needsFilter[p]);
                errors[p] = rtcGetDeviceError(m_s->device);
                if (!blas[p] && errors[p] == RTC_ERROR_NONE) errors[p] = RTC_ERROR_UNKNOWN;
            });
        });
        for (RTCError e : errors)
            if (e != RTC_ERROR_NONE) {
                m_blasError = e;  // the first in prototype order, as the serial loop reports
                break;
            }
    }

    /// The top level: the flat bottom level through the identity (when there
    /// is one), then an instance geometry per instance with its
    /// local-to-scene transform. All this accelerator builds after a move.
    void addTopLevelInstances(const RenderScene& scene) {
        const EmbreeShared& s = *m_s;
        // Sized once: with 10,000 copies the spare capacity of a grown
        // vector was a sixth of the per-instance bytes.
        m_instances.reserve(scene.instances.size());
        m_toWorld = scene.instanceToWorld;  // shared, not copied (RenderScene::instanceToWorld)
        // Geometry ids as rtcAttachGeometry gives them in a new scene (the
        // flat bottom level 0, then the instances in order), attached by id
        // so that instance i is geometry m_firstInstance + i without a table.
        m_firstInstance = s.flat ? 1 : 0;
        if (s.flat) {
            RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_INSTANCE);
            if (!geom) return;  // the device error is reported after the commit
            rtcSetGeometryInstancedScene(geom, s.flat);
            const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
            rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, identity);
            m_reach = 1;
            rtcCommitGeometry(geom);
            rtcAttachGeometryByID(m_scene, geom, 0);
            m_flatInstance = 0;
            rtcReleaseGeometry(geom);
        }
        for (const InstanceRecord& r : scene.instances) {
            const Material& m = scene.materials[r.material];
            m_instances.push_back({r.prototype, m.castShadow, m.filtered()});
        }
        for (uint32_t i = 0; i < m_instances.size(); ++i) {
            const Instance& in = m_instances[i];
            if (in.prototype >= s.blas.size() || !s.blas[in.prototype]) return;
            RTCGeometry geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_INSTANCE);
            if (!geom) break;
            rtcSetGeometryInstancedScene(geom, s.blas[in.prototype]);
            // OSG's row-major row-vector matrix is the column-major
            // column-vector one; its translation moves to the scene frame.
            const AffineMatrix& toWorld = (*m_toWorld)[i];
            const InstanceReach reach = instanceReach(toWorld, s.origin);
            m_reach = std::fmax(m_reach, reach.linear);
            m_reachOffset = std::fmax(m_reachOffset, reach.offset);
            float xfm[12];
            for (int k = 0; k < 12; ++k) xfm[k] = float(toWorld[k]);
            xfm[9] = float(toWorld[9] - s.origin.x);
            xfm[10] = float(toWorld[10] - s.origin.y);
            xfm[11] = float(toWorld[11] - s.origin.z);
            rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
            rtcCommitGeometry(geom);
            rtcAttachGeometryByID(m_scene, geom, m_firstInstance + i);
            rtcReleaseGeometry(geom);
        }
    }

    /// The box of the committed scene (Embree's own bounds), grown by 1e-3
    /// of its largest extent plus 1e-5 of its largest coordinate: far beyond
    /// the rounding of the slab test below, so the test can only err towards
    /// "may enter".
    void setPacketBounds(const RenderScene& scene) {
        if (scene.triangles.empty() && scene.instances.empty()) return;  // m_lo > m_hi: nothing to enter
        RTCBounds b;
        rtcGetSceneBounds(m_scene, &b);
        const Vec3 lo{b.lower_x, b.lower_y, b.lower_z}, hi{b.upper_x, b.upper_y, b.upper_z};
        const float extent = std::fmax(hi.x - lo.x, std::fmax(hi.y - lo.y, hi.z - lo.z));
        const float size = std::fmax(
            std::fmax(std::fabs(lo.x), std::fabs(hi.x)),
            std::fmax(std::fmax(std::fabs(lo.y), std::fabs(hi.y)), std::fmax(std::fabs(lo.z), std::fabs(hi.z))));
        const float pad = 1e-3f * extent + 1e-5f * size + 1e-30f;
        if (!std::isfinite(pad)) {  // non-finite coordinates: never skip a packet
            m_lo = Vec3(-std::numeric_limits<float>::infinity());
            m_hi = Vec3(std::numeric_limits<float>::infinity());
            return;
        }
        m_lo = lo - Vec3(pad);
        m_hi = hi + Vec3(pad);
    }

    /// Slab test of the ray's [tnear, tfar] against the padded box. A NaN
    /// in any step (a zero direction component on a slab plane) keeps the
    /// interval as it was, so NaN never rejects.
    bool mayEnterBounds(const Ray& r) const {
        float t0 = r.tnear, t1 = r.tfar;
        const float o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
        const float lo[3] = {m_lo.x, m_lo.y, m_lo.z}, hi[3] = {m_hi.x, m_hi.y, m_hi.z};
        for (int a = 0; a < 3; ++a) {
            const float inv = 1.f / d[a];
            float tn = (lo[a] - o[a]) * inv, tf = (hi[a] - o[a]) * inv;
            if (tn > tf) std::swap(tn, tf);
            if (tn > t0) t0 = tn;
            if (tf < t1) t1 = tf;
        }
        return !(t0 > t1);
    }

    std::shared_ptr<EmbreeShared> m_s;
    RTCScene m_scene = nullptr;  // the top level (one level: the flat geometries themselves)
    int m_buildThreads = 0;      // concurrent BLAS builds (0: TBB's default, every core)
    RTCError m_blasError = RTC_ERROR_NONE;
    Vec3 m_lo{1.f}, m_hi{-1.f};  // the padded scene box (empty until set)
    struct Instance {
        uint32_t prototype = 0;
        bool castShadow = true, filtered = false;
    };
    std::vector<Instance> m_instances;
    /// The instances' matrices, the scene's own array (hits are refined
    /// through them); holding it keeps it valid after the scene is gone.
    std::shared_ptr<const std::vector<AffineMatrix>> m_toWorld;
    double m_reach = 0, m_reachOffset = 0;              // the instances' largest reach (canTrace); 0: one level
    unsigned m_firstInstance = 0;                       // top-level geomID of instance 0
    unsigned m_flatInstance = RTC_INVALID_GEOMETRY_ID;  // top-level geomID of the flat bottom level
    int64_t m_topBytes = 0;                             // device bytes of this top level (buildTopLevel)
    AccelBuildCounts m_built;                           // what this object built
};

const EmbreeAccelerator& contextAccel(const RTCFilterFunctionNArguments* args) {
    return *reinterpret_cast<const FilterContext*>(args->context)->accel;
}

/// Intersection (and, for casters, occlusion) filter on the flat geometries
/// of filtered materials: asks the query's HitFilter about each candidate.
void hitFilter(const RTCFilterFunctionNArguments* args) {
    const HitQuery* q = reinterpret_cast<const FilterContext*>(args->context)->query;
    if (!q || !q->filter) return;
    const FilterUser& fu = *static_cast<const FilterUser*>(args->geometryUserPtr);
    const EmbreeAccelerator& accel = contextAccel(args);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        Ray r;
        const Hit h = accel.candidate(fu, args, i, r);
        if (!q->filter->accept(r, h, *q)) args->valid[i] = 0;
    }
}

/// Embree intersects an instance in its object space, through a float
/// transform: a triangle a little off the one flattening makes (the one the
/// tracer shades). Candidates whose t on the scene-frame triangle
/// (refineHit) lies before the ray's start are rejected, so a ray leaving
/// an instance's surface does not hit it again however far the instance
/// is scaled; the rest as hitFilter.
void instanceIntersectFilter(const RTCFilterFunctionNArguments* args) {
    const FilterUser& fu = *static_cast<const FilterUser*>(args->geometryUserPtr);
    const HitQuery* q = reinterpret_cast<const FilterContext*>(args->context)->query;
    const EmbreeAccelerator& accel = contextAccel(args);
    const bool filtered =
        fu.materials && q && q->filter && accel.instanceFiltered(accel.instanceOfGeom(args->context->instID[0]));
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        Ray r;
        const Hit h = accel.candidate(fu, args, i, r);
        if (!(h.t >= r.tnear) || (filtered && !q->filter->accept(r, h, *q))) args->valid[i] = 0;
    }
}

/// Occlusion filter of a prototype's geometry: an instance that casts no
/// shadow passes shadow rays; otherwise as instanceIntersectFilter.
void instanceOccludedFilter(const RTCFilterFunctionNArguments* args) {
    const EmbreeAccelerator& accel = contextAccel(args);
    const uint32_t inst = accel.instanceOfGeom(args->context->instID[0]);
    if (!accel.instanceCasts(inst)) {
        for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
        return;
    }
    instanceIntersectFilter(args);
}

/// Whether `moved` has exactly the bottom levels `s` was built from: flat
/// positions, triangles and their geometry slots, points and lines (and the
/// camera their filter reads), prototypes and which of them need the
/// per-instance filters. Only the instances' transforms may differ.
bool sameBottomLevels(const EmbreeShared& s, const RenderScene& moved) {
    if (!s.twoLevel || moved.instances.empty() || moved.instancing != s.refine || moved.origin != s.origin ||
        !hasMatrices(moved))
        return false;
    if (moved.positions.size() * 3 + 4 != s.vertices.size() || moved.triangleCount() != s.flatTriangles) return false;
    for (size_t i = 0; i < moved.positions.size(); ++i) {
        const Vec3& p = moved.positions[i];
        if (p.x != s.vertices[3 * i] || p.y != s.vertices[3 * i + 1] || p.z != s.vertices[3 * i + 2]) return false;
    }
    if (moved.instancing) {
        for (uint32_t t = 0; t < s.flatTriangles; ++t)
            for (int k = 0; k < 3; ++k)
                if (moved.triangles[t][k] != s.flatIdx[3 * size_t(t) + k]) return false;
    }
    size_t cursor[kTriSlots] = {0, 0, 0, 0};
    for (uint32_t t = 0; t < s.flatTriangles; ++t) {
        const int g = flatSlot(moved, t);
        if (cursor[g] >= s.primOf[g].size() || s.primOf[g][cursor[g]] != t) return false;
        ++cursor[g];
    }
    for (int g = 0; g < kTriSlots; ++g)
        if (cursor[g] != s.primOf[g].size()) return false;
    if (moved.widePrims.size() != s.wide.size()) return false;
    for (size_t k = 0; k < s.wide.size(); ++k) {
        const WidePrimitive &a = moved.widePrims[k], &b = s.wide[k];
        if (a.radius[0] != b.radius[0] || a.radius[1] != b.radius[1] || a.point != b.point || a.square != b.square)
            return false;
    }
    if (!s.wide.empty() &&
        !(moved.camera.eye == s.camera.eye && moved.camera.center == s.camera.center && moved.camera.up == s.camera.up))
        return false;
    if (moved.prototypes.size() != s.blas.size() || !s.protoPositions || !s.protoTriangles ||
        moved.protoPositions.size() != s.protoPositions->size() ||
        moved.protoTriangles.size() != s.protoTriangles->size())
        return false;
    // A moved scene usually holds the very arrays (copies share them); else compared.
    if (!moved.protoPositions.sharesWith(s.protoPositions) && !moved.protoPositions.empty() &&
        std::memcmp(moved.protoPositions.data(), s.protoPositions->data(),
                    moved.protoPositions.size() * sizeof(Vec3d)) != 0)
        return false;
    if (!moved.protoTriangles.sharesWith(s.protoTriangles) && !moved.protoTriangles.empty() &&
        std::memcmp(moved.protoTriangles.data(), s.protoTriangles->data(),
                    moved.protoTriangles.size() * sizeof(moved.protoTriangles[0])) != 0)
        return false;
    const std::vector<bool> needs = prototypesNeedingFilters(moved);
    for (size_t p = 0; p < s.blas.size(); ++p)
        if (!s.blas[p] || moved.prototypes[p].firstTriangle != s.protoFirst[p] ||
            moved.prototypes[p].triangleCount != s.protoCount[p] || needs[p] != s.protoUser[p].materials)
            return false;
    for (const InstanceRecord& r : moved.instances)
        if (r.prototype >= s.blas.size()) return false;
    return true;
}

}  // namespace

std::unique_ptr<Accelerator> createEmbreeAccelerator(const RenderScene& scene, int buildThreads) {
    return std::make_unique<EmbreeAccelerator>(scene, buildThreads);
}

std::unique_ptr<Accelerator> withMovedInstances(const Accelerator& built, const RenderScene& moved) {
    const auto* embree = dynamic_cast<const EmbreeAccelerator*>(&built);
    if (!embree || !sameBottomLevels(*embree->shared(), moved)) return nullptr;
    return std::make_unique<EmbreeAccelerator>(embree->shared(), moved);
}

uint64_t embreeDevicesCreated() {
    return idleDevice().created();
}

}  // namespace specula
