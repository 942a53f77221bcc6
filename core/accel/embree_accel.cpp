// Every Embree call of Specula lives in this file, behind the Accelerator
// seam, so the OSG paths and Embree share the rest.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "core/accel/accelerator.h"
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
};

/// What a filtered geometry's user data tells the filters: the
/// accelerator (which makes the candidate's Hit) and the geometry's slot,
/// or for a prototype's bottom-level geometry its prototype.
class EmbreeAccelerator;
struct FilterUser {
    const EmbreeAccelerator* accel = nullptr;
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

class EmbreeAccelerator final : public Accelerator {
public:
    explicit EmbreeAccelerator(const RenderScene& scene, int buildThreads = 0) : m_buildThreads(buildThreads) {
        m_device = rtcNewDevice("verbose=0");
        if (!m_device) throw Error("Embree: could not create a device");
        rtcSetDeviceErrorFunction(m_device, embreeError, nullptr);
        // Counts what Embree allocates for this device (BVH, build buffers).
        rtcSetDeviceMemoryMonitorFunction(m_device, countEmbreeBytes, &m_embreeBytes);
        m_scene = rtcNewScene(m_device);
        rtcSetSceneFlags(m_scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(m_scene, RTC_BUILD_QUALITY_HIGH);

        // Vertex buffer shared by both geometries, padded so Embree may read
        // 16 bytes past the last vertex.
        m_vertices.resize(scene.positions.size() * 3 + 4);
        for (size_t i = 0; i < scene.positions.size(); ++i) {
            m_vertices[3 * i + 0] = scene.positions[i].x;
            m_vertices[3 * i + 1] = scene.positions[i].y;
            m_vertices[3 * i + 2] = scene.positions[i].z;
        }
        m_flatTriangles = uint32_t(scene.triangleCount());
        if (scene.instancing) {
            m_flatIndex.reserve(size_t(m_flatTriangles) * 3);
            for (uint32_t t = 0; t < m_flatTriangles; ++t)
                for (uint32_t k : scene.triangles[t]) m_flatIndex.push_back(k);
        }
        // Geometry 0: shadow casters; geometry 1: castShadow 0 (pass-through);
        // 2 and 3 the same for filtered materials (alpha test, face culling),
        // the only ones with a hit filter.
        for (uint32_t t = 0; t < scene.triangleCount(); ++t) {
            const Material& m = scene.materials[scene.triangleMaterial[t]];
            m_primOf[(m.castShadow ? 0 : 1) + (m.filtered() ? 2 : 0)].push_back(t);
        }
        for (int g = 0; g < kTriSlots; ++g) {
            if (m_primOf[g].empty()) continue;
            std::vector<uint32_t>& idx = m_indices[g];
            idx.reserve(m_primOf[g].size() * 3);
            for (uint32_t t : m_primOf[g])
                for (uint32_t k : scene.triangles[t]) idx.push_back(k);
            RTCGeometry geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m_vertices.data(), 0,
                                       3 * sizeof(float), scene.positions.size());
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, idx.data(), 0,
                                       3 * sizeof(uint32_t), m_primOf[g].size());
            if (g == 1 || g == 3) rtcSetGeometryOccludedFilterFunction(geom, passThroughFilter);
            if (g >= 2) {
                m_flatUser[g] = {this, g, -1};
                rtcSetGeometryUserData(geom, &m_flatUser[g]);
                rtcSetGeometryIntersectFilterFunction(geom, hitFilter);
                if (g == 2) rtcSetGeometryOccludedFilterFunction(geom, hitFilter);
            }
            rtcCommitGeometry(geom);
            unsigned id = rtcAttachGeometry(m_scene, geom);
            m_geomSlot[id < kSlots ? id : 0] = g;
            rtcReleaseGeometry(geom);
        }
        if (!scene.widePrims.empty()) addWide(scene);
        m_refine = scene.instancing;
        m_origin = scene.origin;  // before addInstances, which moves the instances into the scene frame
        if (!scene.instances.empty()) addInstances(scene);
        rtcCommitScene(m_scene);
        RTCError err = rtcGetDeviceError(m_device);
        if (err == RTC_ERROR_NONE) err = m_blasError;  // raised on a builder thread (errors are per thread)
        if (err != RTC_ERROR_NONE) {
            release();
            throw Error("Embree: building the BVH failed (error " + std::to_string(int(err)) +
                        (err == RTC_ERROR_OUT_OF_MEMORY ? ", out of memory" : "") + ")");
        }
        setPacketBounds(scene);
    }
    ~EmbreeAccelerator() override { release(); }

    const char* name() const override { return "embree"; }

    bool intersect(const Ray& ray, Hit& hit) const override { return intersectFiltered(ray, hit, HitQuery()); }
    bool occluded(const Ray& ray) const override { return occludedFiltered(ray, HitQuery()); }
    void intersectPacket(const Ray* rays, Hit* hits, bool* found, int n) const override {
        intersectPacketFiltered(rays, hits, found, n, HitQuery());
    }

    bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const override {
        if (!embreeCanTrace(ray)) {
            hit.prim = Hit::kNone;
            return false;
        }
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.query = &query;
        fc.worldRays = &ray;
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
        if (m_refine) refine(ray.origin, ray.dir, hit);
        return true;
    }

    /// Scene-frame vertices of a flat or instanced triangle hit.
    void hitVertices(const Hit& h, Vec3 p[3]) const {
        if (h.instance == Hit::kNone) {
            for (int k = 0; k < 3; ++k) {
                const float* v = &m_vertices[3 * size_t(m_flatIndex[3 * size_t(h.prim) + k])];
                p[k] = {v[0], v[1], v[2]};
            }
            return;
        }
        const Instance& in = m_instances[h.instance];
        for (int k = 0; k < 3; ++k)
            p[k] = instancePoint(in.toWorld, m_protoPositions[m_protoIndex[3 * size_t(h.prim) + k]], m_origin);
    }

    /// t, u, v by the one formula of refineHit (RenderScene::instancing).
    void refine(Vec3 org, Vec3 dir, Hit& h) const {
        if (h.prim >= m_flatTriangles && h.instance == Hit::kNone) return;  // a point or segment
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
        if (fu.prototype >= 0) {  // t is the same along the object-space ray
            const Ray& w =
                reinterpret_cast<const FilterContext*>(args->context)->worldRays[RTCRayN_id(args->ray, N, i)];
            r.origin = w.origin;
            r.dir = w.dir;
        }
        Hit h;
        const unsigned primID = RTCHitN_primID(args->hit, N, i);
        if (fu.prototype >= 0) {
            h.prim = m_protoFirst[size_t(fu.prototype)] + primID;
            h.instance = m_instanceOfGeom[args->context->instID[0]];
        } else {
            h.prim = m_primOf[fu.slot][primID];
        }
        h.t = RTCRayN_tfar(args->ray, N, i);  // the candidate's distance, during the filter
        h.u = RTCHitN_u(args->hit, N, i);
        h.v = RTCHitN_v(args->hit, N, i);
        r.tfar = h.t;
        if (m_refine || fu.prototype >= 0) refine(r.origin, r.dir, h);
        return h;
    }
    /// Whether instance `i`'s material casts shadows / is filtered.
    bool instanceCasts(uint32_t i) const { return m_instances[i].castShadow; }
    bool instanceFiltered(uint32_t i) const { return m_instances[i].filtered; }
    uint32_t instanceOfGeom(unsigned geomID) const { return m_instanceOfGeom[geomID]; }

    /// One of Embree's answers as a RenderScene hit (single ray or packet lane).
    bool toHit(unsigned geomID, unsigned instID, unsigned primID, float t, float u, float v, Hit& hit) const {
        if (geomID == RTC_INVALID_GEOMETRY_ID) {
            hit.prim = Hit::kNone;
            hit.instance = Hit::kNone;
            return false;
        }
        hit.instance = Hit::kNone;
        if (instID != RTC_INVALID_GEOMETRY_ID) {
            hit.instance = m_instanceOfGeom[instID];
            hit.prim = m_protoFirst[m_instances[hit.instance].prototype] + primID;
            hit.t = t;
            hit.u = u;
            hit.v = v;
            return true;
        }
        const int slot = m_geomSlot[geomID < kSlots ? geomID : 0];
        hit.prim = m_primOf[slot][primID];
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
            valid[i] = i < n && embreeCanTrace(r) ? -1 : 0;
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
        rtcIntersect8(valid, m_scene, &fc.ctx, &rh);
        for (int i = 0; i < n; ++i) {
            found[i] = toHit(rh.hit.geomID[i], rh.hit.instID[0][i], rh.hit.primID[i], rh.ray.tfar[i], rh.hit.u[i],
                             rh.hit.v[i], hits[i]);
            if (found[i] && m_refine) refine(rays[i].origin, rays[i].dir, hits[i]);
        }
    }

    bool occludedFiltered(const Ray& ray, const HitQuery& query) const override {
        if (!embreeCanTrace(ray)) return false;
        FilterContext fc;
        rtcInitIntersectContext(&fc.ctx);
        fc.query = &query;
        fc.worldRays = &ray;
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

    /// What Embree holds now (its count, after the build's temporary buffers
    /// are freed) plus the vertex, index and primitive tables given to it.
    uint64_t memoryBytes() const override {
        const int64_t embree = m_embreeBytes.load(std::memory_order_relaxed);
        uint64_t own = m_vertices.capacity() * sizeof(float);
        for (int g = 0; g < kTriSlots; ++g) own += m_indices[g].capacity() * sizeof(uint32_t);
        for (int g = 0; g < kSlots; ++g) own += m_primOf[g].capacity() * sizeof(uint32_t);
        own += (m_curveVerts.capacity() + m_pointVerts.capacity() + m_square.centreHalf.capacity()) * sizeof(float) +
               m_curveIndex.capacity() * sizeof(uint32_t);
        own += m_flatIndex.capacity() * sizeof(uint32_t) + m_protoPositions.capacity() * sizeof(Vec3d) +
               m_protoIndex.capacity() * sizeof(uint32_t) + m_protoVerts.capacity() * sizeof(float) +
               m_instances.capacity() * sizeof(Instance) + m_instanceOfGeom.capacity() * sizeof(uint32_t) +
               m_protoFirst.capacity() * sizeof(uint32_t) + m_protoUser.capacity() * sizeof(FilterUser);
        return own + uint64_t(embree > 0 ? embree : 0);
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
            valid[i] = i < n && active[i] && embreeCanTrace(rays[i]) ? -1 : 0;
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
        rtcOccluded8(valid, m_scene, &fc.ctx, &r);
        for (int i = 0; i < n; ++i) blocked[i] = valid[i] && r.tfar[i] < 0;
    }

private:
    // Triangle geometries 0-3 (see the constructor); 4 lines, 5 points.
    static constexpr int kTriSlots = 4, kLineSlot = 4, kPointSlot = 5, kSlots = 6;

    /// Geometry 4: line segments as flat linear curves, ribbons that face
    /// the ray (a GL line is a screen-space band, and for camera rays a
    /// ray-facing ribbon of the same world width is that band; a round
    /// curve would add caps and a tube's shading GL does not have). Geometry
    /// 5: points as ray-facing discs (GL's smooth points), cut to squares by
    /// squarePointFilter for aliased points. Neither casts shadows: the
    /// occlusion filter passes every shadow ray.
    void addWide(const RenderScene& scene) {
        const uint32_t first = uint32_t(scene.triangleCount());
        for (uint32_t k = 0; k < scene.widePrims.size(); ++k) {
            const WidePrimitive& w = scene.widePrims[k];
            const auto& tri = scene.triangles[first + k];
            if (w.point) {
                const Vec3& p = scene.positions[tri[0]];
                const float disc = w.square ? w.radius[0] * 1.41421356f : w.radius[0];
                m_pointVerts.insert(m_pointVerts.end(), {p.x, p.y, p.z, disc});
                m_square.centreHalf.insert(m_square.centreHalf.end(),
                                           {p.x, p.y, p.z, w.square ? w.radius[0] : 3.4e38f});
                m_primOf[kPointSlot].push_back(first + k);
            } else {
                const Vec3& a = scene.positions[tri[0]];
                const Vec3& b = scene.positions[tri[1]];
                m_curveIndex.push_back(uint32_t(m_curveVerts.size() / 4));
                m_curveVerts.insert(m_curveVerts.end(), {a.x, a.y, a.z, w.radius[0], b.x, b.y, b.z, w.radius[1]});
                m_primOf[kLineSlot].push_back(first + k);
            }
        }
        Vec3 forward;
        cameraBasis(scene.camera, forward, m_square.right, m_square.up);
        m_curveVerts.resize(m_curveVerts.size() + 4);  // Embree may read 16 bytes past the last vertex
        m_pointVerts.resize(m_pointVerts.size() + 4);
        for (int slot = kLineSlot; slot < kSlots; ++slot) {
            if (m_primOf[slot].empty()) continue;
            RTCGeometry geom;
            if (slot == kLineSlot) {
                geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, m_curveVerts.data(), 0,
                                           4 * sizeof(float), m_curveVerts.size() / 4 - 1);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, m_curveIndex.data(), 0,
                                           sizeof(uint32_t), m_curveIndex.size());
            } else {
                geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_DISC_POINT);
                rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, m_pointVerts.data(), 0,
                                           4 * sizeof(float), m_primOf[kPointSlot].size());
                rtcSetGeometryUserData(geom, &m_square);
                rtcSetGeometryIntersectFilterFunction(geom, squarePointFilter);
            }
            if (!geom) break;  // the device error is reported after the commit
            rtcSetGeometryOccludedFilterFunction(geom, passThroughFilter);
            rtcCommitGeometry(geom);
            unsigned id = rtcAttachGeometry(m_scene, geom);
            if (id < kSlots) m_geomSlot[id] = slot;
            rtcReleaseGeometry(geom);
        }
    }

    /// The bottom-level scene of prototype `p`: its triangles in object
    /// coordinates over the shared prototype vertices, with the instance
    /// filters. Touches only what belongs to `p` (m_protoUser[p]), so
    /// prototypes build concurrently. Null when Embree refused an object.
    RTCScene buildPrototypeBlas(const RenderScene& scene, size_t p, bool needsFilter) {
        const Prototype& pr = scene.prototypes[p];
        RTCScene blas = rtcNewScene(m_device);
        if (!blas) return nullptr;
        rtcSetSceneFlags(blas, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(blas, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (!geom) {
            rtcReleaseScene(blas);
            return nullptr;
        }
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m_protoVerts.data(), 0,
                                   3 * sizeof(float), scene.protoPositions.size());
        rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   m_protoIndex.data() + 3 * size_t(pr.firstTriangle), 0, 3 * sizeof(uint32_t),
                                   pr.triangleCount);
        m_protoUser[p] = {this, 0, int(p), needsFilter};
        rtcSetGeometryUserData(geom, &m_protoUser[p]);
        rtcSetGeometryIntersectFilterFunction(geom, instanceIntersectFilter);
        rtcSetGeometryOccludedFilterFunction(geom, instanceOccludedFilter);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(blas, geom);
        rtcReleaseGeometry(geom);
        rtcCommitScene(blas);
        return blas;
    }

    /// Every prototype's BLAS (buildPrototypeBlas). They are independent, so
    /// with more than one build thread they are built as TBB tasks, which
    /// Embree requires of concurrent commits and whose workers its own
    /// builders share: a single large BLAS still gets every worker inside
    /// its build, many moderate ones one worker each (docs/performance.md,
    /// "Parallel prepare and build"). One thread: one after the other, each
    /// build parallel inside as before. An error on a worker is kept in
    /// m_blasError: Embree keeps error codes per thread.
    void buildPrototypeBlases(const RenderScene& scene, const std::vector<bool>& needsFilter,
                              std::vector<RTCScene>& blas) {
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
                errors[p] = rtcGetDeviceError(m_device);
                if (!blas[p] && errors[p] == RTC_ERROR_NONE) errors[p] = RTC_ERROR_UNKNOWN;
            });
        });
        for (RTCError e : errors)
            if (e != RTC_ERROR_NONE) {
                m_blasError = e;  // the first in prototype order, as the serial loop reports
                break;
            }
    }

    /// One bottom-level scene per prototype (its triangles in object
    /// coordinates) and an instance geometry per instance in the top level,
    /// with its local-to-scene transform. A prototype some instance of which
    /// casts no shadow or has a filtered material gets the filters; they
    /// read the instance's material (docs/rendering-model.md, "Instances").
    void addInstances(const RenderScene& scene) {
        m_protoPositions = scene.protoPositions;
        m_protoIndex.reserve(scene.protoTriangles.size() * 3);
        for (const auto& t : scene.protoTriangles)
            for (uint32_t k : t) m_protoIndex.push_back(k);
        m_protoVerts.resize(scene.protoPositions.size() * 3 + 4);
        for (size_t i = 0; i < scene.protoPositions.size(); ++i) {
            const Vec3 p = scene.protoPositions[i].toFloat();
            m_protoVerts[3 * i + 0] = p.x;
            m_protoVerts[3 * i + 1] = p.y;
            m_protoVerts[3 * i + 2] = p.z;
        }
        std::vector<bool> needsFilter(scene.prototypes.size(), false);
        for (const InstanceRecord& r : scene.instances) {
            const Material& m = scene.materials[r.material];
            Instance in;
            std::copy(r.toWorld, r.toWorld + 16, in.toWorld);
            in.prototype = r.prototype;
            in.castShadow = m.castShadow;
            in.filtered = m.filtered();
            if (!in.castShadow || in.filtered) needsFilter[r.prototype] = true;
            m_instances.push_back(in);
        }
        m_protoUser.resize(scene.prototypes.size());
        for (const Prototype& pr : scene.prototypes) m_protoFirst.push_back(pr.firstTriangle);
        std::vector<RTCScene> blas(scene.prototypes.size(), nullptr);
        buildPrototypeBlases(scene, needsFilter, blas);
        for (RTCScene b : blas)
            if (!b) {  // the device error is reported after the commit
                for (RTCScene r : blas)
                    if (r) rtcReleaseScene(r);
                return;
            }
        for (uint32_t i = 0; i < m_instances.size(); ++i) {
            const Instance& in = m_instances[i];
            RTCGeometry geom = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_INSTANCE);
            if (!geom) break;
            rtcSetGeometryInstancedScene(geom, blas[in.prototype]);
            // OSG's row-major row-vector matrix is the column-major
            // column-vector one; its translation moves to the scene frame.
            float xfm[16];
            for (int k = 0; k < 16; ++k) xfm[k] = float(in.toWorld[k]);
            xfm[12] = float(in.toWorld[12] - m_origin.x);
            xfm[13] = float(in.toWorld[13] - m_origin.y);
            xfm[14] = float(in.toWorld[14] - m_origin.z);
            rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, xfm);
            rtcCommitGeometry(geom);
            const unsigned id = rtcAttachGeometry(m_scene, geom);
            if (id >= m_instanceOfGeom.size()) m_instanceOfGeom.resize(id + 1, Hit::kNone);
            m_instanceOfGeom[id] = i;
            rtcReleaseGeometry(geom);
        }
        for (RTCScene b : blas)
            if (b) rtcReleaseScene(b);  // the instances hold them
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

    void release() {
        if (m_scene) rtcReleaseScene(m_scene);
        if (m_device) rtcReleaseDevice(m_device);
        m_scene = nullptr;
        m_device = nullptr;
    }

    std::atomic<int64_t> m_embreeBytes{0};  // Embree's allocations on m_device, net
    int m_buildThreads = 0;                 // concurrent BLAS builds (0: TBB's default, every core)
    RTCError m_blasError = RTC_ERROR_NONE;
    RTCDevice m_device = nullptr;
    RTCScene m_scene = nullptr;
    std::vector<float> m_vertices;
    std::vector<uint32_t> m_indices[kTriSlots];
    std::vector<uint32_t> m_primOf[kSlots];         // Embree primID -> RenderScene record, per geometry
    int m_geomSlot[kSlots] = {0, 1, 2, 3, 4, 5};    // Embree geomID -> index of m_primOf
    std::vector<float> m_curveVerts, m_pointVerts;  // x, y, z, radius
    std::vector<uint32_t> m_curveIndex;
    SquarePoints m_square;
    Vec3 m_lo{1.f}, m_hi{-1.f};  // the padded scene box (empty until set)
    // Instancing (addInstances) and the refinement of hits (refine).
    struct Instance {
        double toWorld[16];
        uint32_t prototype = 0;
        bool castShadow = true, filtered = false;
    };
    bool m_refine = false;
    Vec3d m_origin;
    uint32_t m_flatTriangles = 0;       // RenderScene::triangleCount()
    std::vector<uint32_t> m_flatIndex;  // RenderScene::triangles, flattened, for refine
    std::vector<Vec3d> m_protoPositions;
    std::vector<uint32_t> m_protoIndex, m_protoFirst;
    std::vector<float> m_protoVerts;
    std::vector<Instance> m_instances;
    std::vector<uint32_t> m_instanceOfGeom;  // top-level geomID -> instance
    FilterUser m_flatUser[kTriSlots];
    std::vector<FilterUser> m_protoUser;
};

/// Intersection (and, for casters, occlusion) filter on the flat geometries
/// of filtered materials: asks the query's HitFilter about each candidate.
void hitFilter(const RTCFilterFunctionNArguments* args) {
    const HitQuery* q = reinterpret_cast<const FilterContext*>(args->context)->query;
    if (!q || !q->filter) return;
    const FilterUser& fu = *static_cast<const FilterUser*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        Ray r;
        const Hit h = fu.accel->candidate(fu, args, i, r);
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
    const bool filtered = fu.materials && q && q->filter &&
                          fu.accel->instanceFiltered(fu.accel->instanceOfGeom(args->context->instID[0]));
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        Ray r;
        const Hit h = fu.accel->candidate(fu, args, i, r);
        if (!(h.t >= r.tnear) || (filtered && !q->filter->accept(r, h, *q))) args->valid[i] = 0;
    }
}

/// Occlusion filter of a prototype's geometry: an instance that casts no
/// shadow passes shadow rays; otherwise as instanceIntersectFilter.
void instanceOccludedFilter(const RTCFilterFunctionNArguments* args) {
    const FilterUser& fu = *static_cast<const FilterUser*>(args->geometryUserPtr);
    const uint32_t inst = fu.accel->instanceOfGeom(args->context->instID[0]);
    if (!fu.accel->instanceCasts(inst)) {
        for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
        return;
    }
    instanceIntersectFilter(args);
}

}  // namespace

std::unique_ptr<Accelerator> createEmbreeAccelerator(const RenderScene& scene, int buildThreads) {
    return std::make_unique<EmbreeAccelerator>(scene, buildThreads);
}

}  // namespace specula
