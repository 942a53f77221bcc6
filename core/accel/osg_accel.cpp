// The OSG intersection paths of the thesis (see core/accel/osg_accel.h).
//
// How a hit gets back to a RenderScene triangle. OSG's LineSegmentIntersector
// (3.6) numbers "primitives" with osg::TemplatePrimitiveFunctor: every point,
// line, triangle and quad counts once, and a quad is intersected as the two
// triangles (v0,v1,v3) and (v1,v2,v3). Extraction numbers triangles with
// GlTriangleIndexFunctor (core/scene/gl_triangles.h), which skips points and
// lines and splits a quad the same way but counts its two triangles apart.
// So OSG's primitiveIndex equals the
// extraction ordinal only for geometry made of triangles alone (not for
// scenes/mirror-lights.osgt, torus.osgt or lz.osgt, which all use GL_QUADS;
// tests/accel_test.cpp shows the difference). So each geometry gets a table
// built at construction: OSG primitive ->
// its vertex indices (replayed with the same functor OSG uses, or read from
// the kd-tree's own records) -> the extraction triangles over those vertices.
// The barycentrics and t are then recomputed in double precision against the
// chosen world-space RenderScene triangle, so shading sees exactly what the
// Embree path would give for the same triangle.
#include "core/accel/osg_accel.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <osg/Billboard>
#include <osg/Camera>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/KdTree>
#include <osg/LOD>
#include <osg/NodeVisitor>
#include <osg/TemplatePrimitiveFunctor>
#include <osg/TriangleIndexFunctor>
#include <osgUtil/IntersectionVisitor>
#include <osgUtil/LineSegmentIntersector>
#include <unordered_map>
#include <vector>

#include "core/base/error.h"
#include "core/base/mutant.h"
#include "core/scene/gl_triangles.h"

namespace specula {

namespace {

// ---- kd-trees on a graph shared by several accelerators ------------------

/// One geometry's kd-tree as attached by this file: who uses it and what
/// shape to put back when the last user goes, so that the build stage of a
/// later accelerator (a bench repetition) really builds again.
struct KdAttachment {
    int users = 0;
    osg::ref_ptr<osg::Shape> previous;
    bool ours = false;  // false: the file came with a kd-tree; leave it there
};

// Never destroyed: an accelerator held by another static object may release
// its kd-trees after function-local statics are gone.
std::mutex& kdMutex() {
    static auto* m = new std::mutex;
    return *m;
}
std::map<osg::Geometry*, KdAttachment>& kdAttachments() {
    static auto* m = new std::map<osg::Geometry*, KdAttachment>;
    return *m;
}

/// OSG 3.6.5's kd-tree builder collects quad-strip quads through
/// TemplatePrimitiveIndexFunctor as (p0, p1, p2, p3), a bow tie, where the
/// plain path's TemplatePrimitiveFunctor passes (p0, p1, p3, p2); its kd-tree
/// then misses part of every GL_QUAD_STRIP quad. Such geometry gets no
/// kd-tree and goes through OSG's plain path, which is right.
bool hasQuadStrip(const osg::Geometry& g) {
    for (unsigned i = 0; i < g.getNumPrimitiveSets(); ++i)
        if (g.getPrimitiveSet(i)->getMode() == GL_QUAD_STRIP) return true;
    return false;
}

/// The kd-trees one accelerator holds; releases them however construction ends.
class KdLease {
public:
    KdLease() = default;
    KdLease(const KdLease&) = delete;
    KdLease& operator=(const KdLease&) = delete;
    ~KdLease() {
        std::lock_guard<std::mutex> lock(kdMutex());
        for (auto& g : m_geometries) {
            auto it = kdAttachments().find(g.get());
            if (it == kdAttachments().end() || --it->second.users > 0) continue;
            if (it->second.ours) g->setShape(it->second.previous.get());
            kdAttachments().erase(it);
        }
    }
    /// osg::KdTreeBuilder on one geometry, unless another accelerator already did.
    void attach(osg::Geometry& g) {
        std::lock_guard<std::mutex> lock(kdMutex());
        KdAttachment& a = kdAttachments()[&g];
        if (a.users++ == 0) {
            a.previous = g.getShape();
            a.ours = dynamic_cast<osg::KdTree*>(g.getShape()) == nullptr && !hasQuadStrip(g);
            if (a.ours) {
                osg::ref_ptr<osg::KdTreeBuilder> builder = new osg::KdTreeBuilder;
                builder->apply(g);
            }
        }
        m_geometries.push_back(&g);
    }

private:
    std::vector<osg::ref_ptr<osg::Geometry>> m_geometries;
};

// ---- primitive tables -------------------------------------------------------

struct TriangleCollector {
    std::vector<std::array<uint32_t, 3>>* out = nullptr;
    void operator()(unsigned a, unsigned b, unsigned c) { out->push_back({a, b, c}); }
};

/// The vertex indices of one OSG primitive (1 to 4 of them).
struct OsgPrimitive {
    uint32_t count = 0;
    std::array<uint32_t, 4> v{};
};

/// Records OSG's primitives in the order LineSegmentIntersector numbers them.
struct PrimitiveRecorder {
    const osg::Vec3* base = nullptr;
    std::vector<OsgPrimitive>* out = nullptr;
    void add(std::initializer_list<const osg::Vec3*> vs) {
        OsgPrimitive p;
        for (const osg::Vec3* v : vs) p.v[p.count++] = uint32_t(v - base);
        out->push_back(p);
    }
    void operator()(const osg::Vec3& a, bool) { add({&a}); }
    void operator()(const osg::Vec3& a, const osg::Vec3& b, bool) { add({&a, &b}); }
    void operator()(const osg::Vec3& a, const osg::Vec3& b, const osg::Vec3& c, bool) { add({&a, &b, &c}); }
    void operator()(const osg::Vec3& a, const osg::Vec3& b, const osg::Vec3& c, const osg::Vec3& d, bool) {
        add({&a, &b, &c, &d});
    }
};

using TriKey = std::array<uint32_t, 3>;
TriKey sortedKey(uint32_t a, uint32_t b, uint32_t c) {
    TriKey k{a, b, c};
    std::sort(k.begin(), k.end());
    return k;
}

enum class Cast { All, None, Mixed };

}  // namespace

/// Whether OSG's intersectors and kd-tree can read the geometry's vertices:
/// a non-empty Vec3Array (osg::KdTree builds on nothing else, and the line
/// segment intersector was seen to dereference null on the other types).
bool osgTraversalReads(const osg::Drawable* d) {
    const osg::Geometry* g = d ? d->asGeometry() : nullptr;
    const osg::Array* v = g ? g->getVertexArray() : nullptr;
    if (!v || v->getNumElements() == 0 || !v->getDataPointer()) return false;
    return v->getType() == osg::Array::Vec3ArrayType;
}

namespace {

/// One osg::Drawable of the graph that extraction kept, with every
/// DrawableRecord that instances it and its primitive -> triangle table.
struct GeometryInfo {
    const osg::Drawable* drawable = nullptr;
    std::vector<uint32_t> records;       // indices into RenderScene::drawables
    std::vector<uint32_t> primFirst;     // CSR over OSG primitive index
    std::vector<uint32_t> primOrdinals;  // triangle ordinals within the drawable
    uint32_t triangleCount = 0;
    Cast cast = Cast::All;
    bool kdTree = false;
};

/// True when `recordPath` (root .. drawable) runs through the first `n` nodes of `path`.
bool samePath(const osg::NodePath& recordPath, const osg::NodePath& path, size_t n) {
    return recordPath.size() == n + 1 && std::equal(path.begin(), path.begin() + long(n), recordPath.begin());
}

struct Candidate {
    double t = 0, u = 0, v = 0, outside = 1e300;
};

}  // namespace

// ---- the graph as the accelerator sees it ---------------------------------

namespace {

class Graph {
public:
    Graph(const RenderScene& scene, const SceneGraphBinding& graph, OsgAccelerator::Mode mode)
        : m_root(graph.root), m_mode(mode) {
        if (!graph.root || graph.drawables.size() != scene.drawables.size())
            throw Error(scene.sourceFile + ": the OSG accelerators need the scene graph");
        // What tracing reads of the RenderScene is copied here (as Embree
        // copies its vertices), so the accelerator does not depend on where
        // the RenderScene object lives: a PreparedScene may be moved (into
        // the sweep's cache, out of a function) or the scene dropped.
        m_positions = scene.positions;
        m_triangles = scene.triangles;
        m_filtered.resize(scene.triangles.size());
        for (size_t t = 0; t < scene.triangles.size(); ++t)
            m_filtered[t] = scene.materials[scene.triangleMaterial[t]].filtered();
        m_instances.reserve(scene.drawables.size());
        for (uint32_t r = 0; r < scene.drawables.size(); ++r) {
            const DrawableRecord& rec = scene.drawables[r];
            m_instances.push_back(
                {graph.drawables[r].nodePath, rec.firstTriangle, scene.materials[rec.material].castShadow});
        }
        for (uint32_t r = 0; r < scene.drawables.size(); ++r) {
            const osg::Drawable* d = graph.drawables[r].drawable.get();
            // A geometry OSG's own traversal cannot read is left out of it
            // (found by fuzzing: a null dereference inside OSG's intersector).
            if (!osgTraversalReads(d)) continue;
            auto [it, added] = m_byDrawable.emplace(d, uint32_t(m_geometries.size()));
            if (added) {
                m_geometries.emplace_back();
                m_geometries.back().drawable = d;
            }
            m_geometries[it->second].records.push_back(r);
        }
        for (GeometryInfo& g : m_geometries) {
            osg::Geometry* geom = const_cast<osg::Drawable*>(g.drawable)->asGeometry();
            if (!geom) throw Error(scene.drawables[g.records[0]].pathString() + ": not an osg::Geometry");
            if (mode == OsgAccelerator::Mode::KdTree) m_kdLease.attach(*geom);
            buildTable(scene, g, *geom);
            m_kdTrees += g.kdTree ? 1 : 0;
        }
        precomputeBounds();

        // The segment of an unbounded ray ends where it leaves a sphere around
        // both the graph's bound and the extracted triangles.
        // In the scene frame, as the rays are; the graph's walk is in world
        // coordinates, m_origin added in double.
        m_origin = osg::Vec3d(scene.origin.x, scene.origin.y, scene.origin.z);
        osg::BoundingSphere bs = graph.root->getBound();
        bs.center() = osg::Vec3d(bs.center()) - m_origin;
        osg::BoundingBox box;
        for (const Vec3& p : scene.positions) box.expandBy(p.x, p.y, p.z);
        bs.expandBy(box);
        m_center = bs.center();
        m_radius = double(bs.radius()) * 1.001 + 1e-6 * (m_center.length() + 1.0);

        // Billboards face the render camera exactly as extraction turned them.
        osg::Vec3d eye = osg::Vec3d(scene.camera.eye.x, scene.camera.eye.y, scene.camera.eye.z) + m_origin;
        osg::Vec3d center = osg::Vec3d(scene.camera.center.x, scene.camera.center.y, scene.camera.center.z) + m_origin;
        osg::Vec3d up(scene.camera.up.x, scene.camera.up.y, scene.camera.up.z);
        m_view = osg::Matrixd::lookAt(eye, center, up);
        m_inverseView = osg::Matrixd::inverse(m_view);
        m_eye = osg::Vec3d(0, 0, 0) * m_inverseView;
    }

    bool useKdTrees() const { return m_mode == OsgAccelerator::Mode::KdTree; }
    /// Whether a resolved hit counts under `q` (the hit filter asked only about filtered triangles).
    bool accepted(const Ray& ray, const Hit& h, const HitQuery& q) const {
        return !q.filter || !m_filtered[h.prim] || q.filter->accept(ray, h, q);
    }
    osg::Node* root() const { return m_root.get(); }
    size_t kdTreeCount() const { return m_kdTrees; }
    /// The copies and tables above plus, for kdtree, the kd-trees' nodes and
    /// index arrays (the graph's own vertex arrays are the scene's, not counted).
    uint64_t memoryBytes() const {
        uint64_t b = m_positions.capacity() * sizeof(Vec3) + m_triangles.capacity() * sizeof(m_triangles[0]) +
                     m_filtered.capacity() / 8 + m_instances.capacity() * sizeof(Instance) +
                     m_geometries.capacity() * sizeof(GeometryInfo) +
                     m_byDrawable.size() * (sizeof(void*) * 2 + sizeof(uint32_t) + sizeof(void*));
        for (const Instance& i : m_instances) b += i.nodePath.capacity() * sizeof(osg::Node*);
        for (const GeometryInfo& g : m_geometries) {
            b += (g.records.capacity() + g.primFirst.capacity() + g.primOrdinals.capacity()) * sizeof(uint32_t);
            if (!g.kdTree) continue;
            const auto* geom = g.drawable->asGeometry();
            if (const auto* kd = geom ? dynamic_cast<const osg::KdTree*>(geom->getShape()) : nullptr)
                b += kd->getNodes().capacity() * sizeof(osg::KdTree::KdNode) +
                     (kd->getVertexIndices().capacity() + kd->getPrimitiveIndices().capacity()) * sizeof(unsigned);
        }
        return b;
    }
    uint64_t unmappedHits() const { return m_unmapped.load(std::memory_order_relaxed); }
    const osg::Matrixd& view() const { return m_view; }
    const osg::Matrixd& inverseView() const { return m_inverseView; }
    const osg::Vec3d& eye() const { return m_eye; }
    /// World position of the scene frame's origin (RenderScene::origin).
    const osg::Vec3d& origin() const { return m_origin; }

    /// Whether the walk should intersect `d`, reached through the first
    /// `parentLen` nodes of `path`.
    bool accepts(const osg::Drawable& d, const osg::NodePath& path, size_t parentLen, bool shadow) const {
        auto it = m_byDrawable.find(&d);
        if (it == m_byDrawable.end()) return false;
        const GeometryInfo& g = m_geometries[it->second];
        if (!shadow || g.cast == Cast::All) return true;
        if (g.cast == Cast::None) return false;
        for (uint32_t r : g.records) {
            const Instance& inst = m_instances[r];
            if (samePath(inst.nodePath, path, parentLen)) return inst.castShadow;
        }
        return true;
    }

    /// The part [t0, t1] of the ray inside the scene's sphere and [tnear, tfar].
    bool segment(const Ray& ray, double& t0, double& t1) const {
        osg::Vec3d o(ray.origin.x, ray.origin.y, ray.origin.z), d(ray.dir.x, ray.dir.y, ray.dir.z);
        double a = d * d;
        if (!(a > 0.0) || !std::isfinite(a)) return false;
        osg::Vec3d oc = o - m_center;
        double b = 2.0 * (d * oc), c = oc * oc - m_radius * m_radius;
        double disc = b * b - 4.0 * a * c;
        if (!(disc >= 0.0)) return false;
        double sq = std::sqrt(disc);
        t0 = std::max(double(ray.tnear), (-b - sq) / (2.0 * a));
        t1 = std::min(double(ray.tfar), (-b + sq) / (2.0 * a));
        return t1 > t0;
    }

    enum class Resolved { Unknown, SelfHit, Ok };

    /// Ties OSG's hit to a RenderScene triangle. SelfHit: OSG's surface of
    /// that primitive lies ahead of the origin while extraction's lies at or
    /// behind it. That happens on non-planar quads, which OSG splits along
    /// the other diagonal: a ray leaving extraction's surface can start just
    /// behind OSG's. Such a hit is the surface the ray leaves, not a blocker.
    Resolved resolve(const osgUtil::LineSegmentIntersector::Intersection& h, const Ray& ray, double t0, double t1,
                     Hit& out) const {
        auto it = m_byDrawable.find(h.drawable.get());
        if (it == m_byDrawable.end()) return Resolved::Unknown;
        const GeometryInfo& g = m_geometries[it->second];
        const double tOsg = t0 + h.ratio * (t1 - t0);

        // Instances: the records on the hit's node path (all of them when the
        // path cannot tell, as for one drawable at several billboard positions).
        size_t n = h.nodePath.size();
        if (n > 0 && h.nodePath.back() == h.drawable.get()) --n;
        bool anyOnPath = false;
        if (g.records.size() > 1)
            for (uint32_t r : g.records) anyOnPath |= samePath(m_instances[r].nodePath, h.nodePath, n);
        auto forEachRecord = [&](auto&& fn) {
            for (uint32_t r : g.records)
                if (!anyOnPath || samePath(m_instances[r].nodePath, h.nodePath, n)) fn(m_instances[r]);
        };

        Candidate best;
        uint32_t bestTri = Hit::kNone;
        auto consider = [&](uint32_t tri) {
            Candidate c = solve(ray, tri);
            // Inside beats outside; among the inside ones, the t OSG reported.
            double ko = c.outside > 1e-7 ? c.outside : 0.0, kb = best.outside > 1e-7 ? best.outside : 0.0;
            if (bestTri == Hit::kNone || ko < kb || (ko == kb && std::fabs(c.t - tOsg) < std::fabs(best.t - tOsg))) {
                best = c;
                bestTri = tri;
            }
        };
        const uint32_t p = h.primitiveIndex;
        if (p + 1 < g.primFirst.size())
            forEachRecord([&](const Instance& rec) {
                for (uint32_t k = g.primFirst[p]; k < g.primFirst[p + 1]; ++k)
                    consider(rec.firstTriangle + (SPECULA_MUTANT("osg-prim-neighbour")
                                                      ? std::min<uint32_t>(g.primOrdinals[k] + 1, g.triangleCount - 1)
                                                      : g.primOrdinals[k]));
            });
        if (bestTri == Hit::kNone) {
            // The table does not know this primitive: search the drawable.
            m_unmapped.fetch_add(1, std::memory_order_relaxed);
            forEachRecord([&](const Instance& rec) {
                for (uint32_t k = 0; k < g.triangleCount; ++k) consider(rec.firstTriangle + k);
            });
        }
        if (bestTri == Hit::kNone) return Resolved::Unknown;
        if (best.outside <= 1e-7 && best.t <= double(ray.tnear)) return Resolved::SelfHit;

        double u = std::max(best.u, 0.0), v = std::max(best.v, 0.0);
        if (u + v > 1.0) {
            double s = u + v;
            u /= s;
            v /= s;
        }
        out.prim = bestTri;
        out.t = float(std::min(std::max(best.t, double(ray.tnear)), double(ray.tfar)));
        out.u = float(SPECULA_MUTANT("osg-uv-swapped") ? v : u);
        out.v = float(SPECULA_MUTANT("osg-uv-swapped") ? u : v);
        return Resolved::Ok;
    }

private:
    /// Ray against the plane of RenderScene triangle `tri`, in double, with no
    /// rejection: `outside` says how far the barycentrics leave the triangle.
    Candidate solve(const Ray& ray, uint32_t tri) const {
        const auto& idx = m_triangles[tri];
        auto dv = [](const Vec3& p) { return osg::Vec3d(p.x, p.y, p.z); };
        osg::Vec3d p0 = dv(m_positions[idx[0]]), p1 = dv(m_positions[idx[1]]), p2 = dv(m_positions[idx[2]]);
        osg::Vec3d o = dv(ray.origin), d = dv(ray.dir);
        osg::Vec3d e1 = p1 - p0, e2 = p2 - p0;
        osg::Vec3d pv = d ^ e2;
        double det = e1 * pv;
        Candidate c;
        if (det == 0.0 || !std::isfinite(det)) return c;
        double inv = 1.0 / det;
        osg::Vec3d tv = o - p0;
        c.u = (tv * pv) * inv;
        osg::Vec3d q = tv ^ e1;
        c.v = (d * q) * inv;
        c.t = (e2 * q) * inv;
        c.outside = std::max({0.0, -c.u, -c.v, c.u + c.v - 1.0});
        return c;
    }

    void buildTable(const RenderScene& scene, GeometryInfo& g, osg::Geometry& geom) {
        const DrawableRecord& first = scene.drawables[g.records[0]];
        g.triangleCount = first.triangleCount;
        for (uint32_t r : g.records)
            if (scene.drawables[r].triangleCount != g.triangleCount)
                throw Error(scene.drawables[r].pathString() + ": instances of one drawable differ in triangle count");
        bool castAll = true, castNone = true;
        for (uint32_t r : g.records) {
            bool casts = m_instances[r].castShadow;
            castAll &= casts;
            castNone &= !casts;
        }
        g.cast = castAll ? Cast::All : castNone ? Cast::None : Cast::Mixed;

        // 1. The extraction's triangles, replayed exactly as core/scene/extract.cpp makes them.
        std::vector<std::array<uint32_t, 3>> tris;
        for (unsigned s = 0; s < geom.getNumPrimitiveSets(); ++s) {
            GlTriangleIndexFunctor<TriangleCollector> f;
            f.out = &tris;
            geom.getPrimitiveSet(s)->accept(f);
        }
        if (tris.size() != g.triangleCount)
            throw Error(first.pathString() + ": the geometry has " + std::to_string(tris.size()) +
                        " triangles but extraction recorded " + std::to_string(g.triangleCount) +
                        " (was the graph edited after extraction?)");
        std::vector<std::pair<TriKey, uint32_t>> byKey(tris.size());
        for (uint32_t i = 0; i < tris.size(); ++i) byKey[i] = {sortedKey(tris[i][0], tris[i][1], tris[i][2]), i};
        std::sort(byKey.begin(), byKey.end());

        // 2. OSG's primitives: from the kd-tree's own records when there is
        // one (the numbers its intersections report), else replayed with the
        // functor the plain LineSegmentIntersector path uses.
        std::vector<OsgPrimitive> prims;
        auto* kd = useKdTrees() ? dynamic_cast<const osg::KdTree*>(geom.getShape()) : nullptr;
        auto* verts = dynamic_cast<const osg::Vec3Array*>(geom.getVertexArray());
        if (kd) {
            g.kdTree = true;
            const osg::KdTree::Indices& vi = kd->getVertexIndices();
            for (unsigned off : kd->getPrimitiveIndices()) {
                uint32_t original = vi[off], count = vi[off + 1];
                if (count < 1 || count > 4) continue;
                if (original >= prims.size()) prims.resize(original + 1);
                prims[original].count = count;
                for (uint32_t k = 0; k < count; ++k) prims[original].v[k] = vi[off + 2 + k];
            }
        } else if (verts && !verts->empty()) {
            osg::TemplatePrimitiveFunctor<PrimitiveRecorder> rec;
            rec.base = &verts->front();
            rec.out = &prims;
            geom.accept(rec);
        }

        // 3. Primitive -> the extraction triangles over its vertices.
        auto find = [&](uint32_t a, uint32_t b, uint32_t c, std::vector<uint32_t>& into) {
            TriKey k = sortedKey(a, b, c);
            auto lo = std::lower_bound(byKey.begin(), byKey.end(), std::make_pair(k, 0u));
            for (; lo != byKey.end() && lo->first == k; ++lo)
                if (std::find(into.begin(), into.end(), lo->second) == into.end()) into.push_back(lo->second);
        };
        g.primFirst.assign(1, 0);
        std::vector<uint32_t> found;
        for (const OsgPrimitive& p : prims) {
            found.clear();
            if (p.count == 3) {
                find(p.v[0], p.v[1], p.v[2], found);
            } else if (p.count == 4) {
                find(p.v[0], p.v[1], p.v[2], found);
                find(p.v[0], p.v[2], p.v[3], found);
                find(p.v[0], p.v[1], p.v[3], found);
                find(p.v[1], p.v[2], p.v[3], found);
            }
            g.primOrdinals.insert(g.primOrdinals.end(), found.begin(), found.end());
            g.primFirst.push_back(uint32_t(g.primOrdinals.size()));
        }
    }

    /// Bounds are computed lazily by OSG and cached in the nodes; compute
    /// them all now so concurrent walks only read.
    void precomputeBounds() {
        struct BoundVisitor : osg::NodeVisitor {
            BoundVisitor() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
            void apply(osg::Node& n) override {
                n.getBound();
                traverse(n);
            }
            void apply(osg::Drawable& d) override {
                d.getBound();
                d.getBoundingBox();
            }
            void apply(osg::Geode& g) override {
                g.getBound();
                for (unsigned i = 0; i < g.getNumDrawables(); ++i)
                    if (osg::Drawable* d = g.getDrawable(i)) apply(*d);
            }
        } v;
        m_root->accept(v);
    }

    /// One DrawableRecord as tracing needs it (indexed alike).
    struct Instance {
        osg::NodePath nodePath;  // raw pointers into the graph m_root holds
        uint32_t firstTriangle = 0;
        bool castShadow = true;
    };

    osg::ref_ptr<osg::Node> m_root;                    // the graph stays alive as long as the accelerator walks it
    std::vector<Vec3> m_positions;                     // RenderScene::positions
    std::vector<std::array<uint32_t, 3>> m_triangles;  // RenderScene::triangles
    std::vector<bool> m_filtered;                      // per triangle: Material::filtered()
    std::vector<Instance> m_instances;                 // RenderScene::drawables
    OsgAccelerator::Mode m_mode;
    KdLease m_kdLease;  // before the tables, so a throwing constructor still releases the kd-trees
    std::vector<GeometryInfo> m_geometries;
    std::unordered_map<const osg::Drawable*, uint32_t> m_byDrawable;
    size_t m_kdTrees = 0;
    osg::Vec3d m_center;
    osg::Vec3d m_origin;
    double m_radius = 0;
    osg::Matrixd m_view, m_inverseView;
    osg::Vec3d m_eye;
    mutable std::atomic<uint64_t> m_unmapped{0};
};

// ---- the walk ----------------------------------------------------------------

/// osgUtil::IntersectionVisitor, told which drawables extraction kept.
class GraphVisitor : public osgUtil::IntersectionVisitor {
public:
    GraphVisitor() { setTraversalMode(TRAVERSE_ACTIVE_CHILDREN); }

    const Graph* graph = nullptr;
    bool shadow = false;

    void apply(osg::Camera& cam) override {
        // Extraction's rule: cameras rendering elsewhere are not in the view;
        // the rest are plain groups.
        bool nestedInView = cam.getReferenceFrame() == osg::Transform::RELATIVE_RF &&
                            cam.getRenderOrder() == osg::Camera::NESTED_RENDER;
        if (!nestedInView && getNodePath().size() > 1) return;
        osgUtil::IntersectionVisitor::apply(static_cast<osg::Group&>(cam));
    }

    void apply(osg::LOD& lod) override {
        // Extraction picked the level, by distance or by size on screen as the
        // cull visitor does; the visitor's own pick (distance 0, or the finest
        // level) may be another. Every level is walked, and accepts() lets
        // through only the drawables extraction kept.
        if (!enter(lod)) return;
        for (unsigned i = 0; i < lod.getNumChildren(); ++i) lod.getChild(i)->accept(*this);
        leave();
    }

    void apply(osg::Geode& geode) override {
        if (!enter(geode)) return;
        const osg::NodePath& path = getNodePath();
        for (unsigned i = 0; i < geode.getNumDrawables(); ++i) {
            osg::Drawable* d = geode.getDrawable(i);
            if (d && validNodeMask(*d) && graph->accepts(*d, path, path.size(), shadow)) intersect(d);
        }
        leave();
    }

    void apply(osg::Drawable& d) override {
        const osg::NodePath& path = getNodePath();  // ends with d
        if (graph->accepts(d, path, path.empty() ? 0 : path.size() - 1, shadow)) intersect(&d);
    }

    void apply(osg::Billboard& bb) override {
        if (!enter(bb)) return;
        // The matrix extraction gives each drawable (core/scene/extract.cpp).
        osg::Matrixd localToWorld = getModelMatrix() ? osg::Matrixd(*getModelMatrix()) : osg::Matrixd::identity();
        osg::Vec3 eyeLocal = graph->eye() * osg::Matrixd::inverse(localToWorld);
        const osg::NodePath& path = getNodePath();
        for (unsigned i = 0; i < bb.getNumDrawables(); ++i) {
            osg::Drawable* d = bb.getDrawable(i);
            if (!d || !graph->accepts(*d, path, path.size(), shadow)) continue;
            osg::Matrix modelView = localToWorld * graph->view();
            bb.computeMatrix(modelView, eyeLocal, bb.getPosition(i));
            osg::ref_ptr<osg::RefMatrix> world = new osg::RefMatrix(osg::Matrixd(modelView) * graph->inverseView());
            pushModelMatrix(world.get());
            push_clone();
            intersect(d);
            pop_clone();
            popModelMatrix();
        }
        leave();
    }
};

/// One visitor and intersector per thread: OSG's are not shareable, and
/// making them per ray would add allocations OSG's own cost does not include.
/// Neither holds anything between calls (the hits are cleared), so one pair
/// serves every accelerator the thread uses.
struct ThreadWalker {
    osg::ref_ptr<GraphVisitor> visitor = new GraphVisitor;
    osg::ref_ptr<osgUtil::LineSegmentIntersector> lsi =
        new osgUtil::LineSegmentIntersector(osg::Vec3d(0, 0, 0), osg::Vec3d(0, 0, 1));
};

ThreadWalker& threadWalker() {
    thread_local ThreadWalker w;
    return w;
}

/// Walks the graph along [t0, t1] of `ray`; `read` sees the intersector before it is cleared.
template <class Read>
auto walk(const Graph& g, const Ray& ray, double t0, double t1, bool shadow,
          osgUtil::Intersector::IntersectionLimit limit, Read&& read) {
    ThreadWalker& w = threadWalker();
    osg::Vec3d o = osg::Vec3d(ray.origin.x, ray.origin.y, ray.origin.z) + g.origin(),
               d(ray.dir.x, ray.dir.y, ray.dir.z);
    w.lsi->reset();
    w.lsi->setStart(o + d * t0);
    w.lsi->setEnd(o + d * t1);
    w.lsi->setIntersectionLimit(limit);
    w.visitor->setIntersector(w.lsi.get());
    w.visitor->setUseKdTreeWhenAvailable(g.useKdTrees());
    w.visitor->graph = &g;
    w.visitor->shadow = shadow;
    struct Clear {
        ThreadWalker& w;
        ~Clear() {
            w.lsi->reset();  // drops the hits' references to drawables
            w.visitor->graph = nullptr;
        }
    } clear{w};
    g.root()->accept(*w.visitor);
    return read(*w.lsi);
}

}  // namespace

struct OsgAccelerator::Impl {
    Impl(const RenderScene& scene, const SceneGraphBinding& g, Mode mode) : graph(scene, g, mode), mode(mode) {}
    Graph graph;
    Mode mode;
};

namespace {
const SceneGraphBinding& requireGraph(const RenderScene& scene, const SceneGraphBinding* graph) {
    if (!graph) throw Error(scene.sourceFile + ": the OSG accelerators need the scene graph");
    return *graph;
}
}  // namespace

OsgAccelerator::OsgAccelerator(const RenderScene& scene, const SceneGraphBinding* graph, Mode mode)
    : m(std::make_unique<Impl>(scene, requireGraph(scene, graph), mode)) {}
OsgAccelerator::~OsgAccelerator() = default;

const char* OsgAccelerator::name() const {
    return m->mode == Mode::KdTree ? "kdtree" : "none";
}
size_t OsgAccelerator::kdTreeCount() const {
    return m->graph.kdTreeCount();
}
uint64_t OsgAccelerator::unmappedHits() const {
    return m->graph.unmappedHits();
}
uint64_t OsgAccelerator::memoryBytes() const {
    return m->graph.memoryBytes();
}

bool OsgAccelerator::intersect(const Ray& ray, Hit& hit) const {
    return intersectFiltered(ray, hit, HitQuery());
}

bool OsgAccelerator::occluded(const Ray& ray) const {
    return occludedFiltered(ray, HitQuery());
}

bool OsgAccelerator::intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const {
    hit.prim = Hit::kNone;
    double t0, t1;
    if (!m->graph.segment(ray, t0, t1)) return false;
    using Resolved = Graph::Resolved;
    // The nearest hit, unless it is the surface the ray leaves (see resolve)
    // or the hit filter rejects it; then all hits, nearest first, without those.
    bool selfHit = false;
    bool found = walk(m->graph, ray, t0, t1, false, osgUtil::Intersector::LIMIT_NEAREST,
                      [&](osgUtil::LineSegmentIntersector& lsi) {
                          for (const auto& h : lsi.getIntersections()) {
                              Resolved r = m->graph.resolve(h, ray, t0, t1, hit);
                              if (r == Resolved::Ok) {
                                  if (m->graph.accepted(ray, hit, query)) return true;
                                  selfHit = true;  // rejected: farther hits may have been cut off
                                  continue;
                              }
                              selfHit |= r == Resolved::SelfHit;
                          }
                          return false;
                      });
    if (found || !selfHit) {
        if (!found) hit.prim = Hit::kNone;
        return found;
    }
    found =
        walk(m->graph, ray, t0, t1, false, osgUtil::Intersector::NO_LIMIT, [&](osgUtil::LineSegmentIntersector& lsi) {
            for (const auto& h : lsi.getIntersections())
                if (m->graph.resolve(h, ray, t0, t1, hit) == Resolved::Ok && m->graph.accepted(ray, hit, query))
                    return true;
            return false;
        });
    if (!found) hit.prim = Hit::kNone;
    return found;
}

bool OsgAccelerator::occludedFiltered(const Ray& ray, const HitQuery& query) const {
    double t0, t1;
    if (!m->graph.segment(ray, t0, t1)) return false;
    using Resolved = Graph::Resolved;
    // Any hit (LIMIT_ONE) settles it, unless it is the surface the ray
    // leaves; then every hit is looked at.
    auto anyBlocker = [&](osgUtil::LineSegmentIntersector& lsi) {
        Hit scratch;
        for (const auto& h : lsi.getIntersections()) {
            const Resolved r = m->graph.resolve(h, ray, t0, t1, scratch);
            if (r == Resolved::SelfHit) continue;
            if (r == Resolved::Ok && !m->graph.accepted(ray, scratch, query)) continue;  // filtered out
            return 1;
        }
        return lsi.containsIntersections() ? -1 : 0;  // -1: only the surface left, or filtered hits
    };
    int first = walk(m->graph, ray, t0, t1, true, osgUtil::Intersector::LIMIT_ONE, anyBlocker);
    if (first >= 0) return first == 1;
    return walk(m->graph, ray, t0, t1, true, osgUtil::Intersector::NO_LIMIT, anyBlocker) == 1;
}

std::unique_ptr<Accelerator> createOsgAccelerator(const RenderScene& scene, const SceneGraphBinding* graph,
                                                  OsgAccelerator::Mode mode) {
    return std::make_unique<OsgAccelerator>(scene, graph, mode);
}

}  // namespace specula
