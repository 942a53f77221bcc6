#pragma once
/// The thesis's two intersection paths behind the Accelerator seam
/// (the thesis's table 4.1 paths, its section 4.2.1): `none` runs osgUtil::IntersectionVisitor
/// with a LineSegmentIntersector over the OSG graph as it is, `kdtree` does
/// the same after osg::KdTreeBuilder has given every extracted geometry a
/// kd-tree. Both intersect the graph itself (SceneGraphBinding::root), not the
/// extracted triangles, and map OSG's hit (drawable, primitive index, hit
/// point) back to the RenderScene triangle and its barycentrics so the same
/// Tracer shades every path alike.
///
/// What the graph walk does differently from a plain IntersectionVisitor, so
/// that it sees exactly what extraction (core/scene/extract.cpp) saw:
///  - drawables that extraction did not keep are skipped (no triangles, or
///    under a camera that renders elsewhere), and cameras kept by extraction
///    are walked as plain groups, as extraction treats them;
///  - billboards are turned to the render camera with the same matrix
///    extraction uses (OSG's own visitor would need the view it never gets);
///  - shadow rays skip drawables whose material has `castShadow 0` and stop
///    at the first hit (LIMIT_ONE, OSG's any-hit form); closest-hit rays use
///    LIMIT_NEAREST.
/// Known differences that remain: OSG's LineSegmentIntersector only tests
/// geometry whose vertex array is an osg::Vec3Array (extraction also reads
/// Vec2/Vec4/double arrays), and LOD children are chosen by OSG's rule
/// (highest detail) rather than by extraction's (the range holding the eye distance);
/// neither occurs in the bundled scenes or the external models the tests load.
#include <cstdint>
#include <memory>

#include "core/accel/accelerator.h"
#include "core/scene/scene_graph_map.h"

namespace specula {

/// Whether OSG's intersectors and kd-tree can read the geometry's vertices:
/// a non-empty Vec3Array. The OSG accelerators leave other geometries out
/// (OSG 3.6.5's line segment intersector dereferences null on a Vec3dArray).
bool osgTraversalReads(const osg::Drawable* d);

class OsgAccelerator final : public Accelerator {
public:
    enum class Mode { Plain, KdTree };

    /// Builds the per-geometry hit maps and, for Mode::KdTree, attaches
    /// kd-trees to the geometries (once; several accelerators over one
    /// graph share them, and the last one to go restores the graph).
    /// What tracing reads of `scene` and `graph` is copied and the graph
    /// referenced (osg::ref_ptr), so both may be moved or destroyed after
    /// construction; nothing may edit the graph while it traces. Constructing and destroying a KdTree
    /// accelerator set Drawable shapes (osg::Drawable::setShape): no other
    /// thread may walk the graph with OSG's own intersection visitor (GUI
    /// picking) at those moments. Throws specula::Error.
    /// Throws specula::Error when `graph` is null.
    OsgAccelerator(const RenderScene& scene, const SceneGraphBinding* graph, Mode mode);
    ~OsgAccelerator() override;

    const char* name() const override;
    bool intersect(const Ray& ray, Hit& hit) const override;
    bool occluded(const Ray& ray) const override;
    bool intersectFiltered(const Ray& ray, Hit& hit, const HitQuery& query) const override;
    bool occludedFiltered(const Ray& ray, const HitQuery& query) const override;
    uint64_t memoryBytes() const override;

    /// Geometries that intersect through a kd-tree (OSG builds none for
    /// geometries of at most 4 vertices; those use the plain path).
    size_t kdTreeCount() const;
    /// OSG hits that the primitive map could not tie to a RenderScene
    /// triangle and that were resolved by searching the whole drawable
    /// instead. Zero when OSG numbers primitives as this file expects.
    uint64_t unmappedHits() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

/// The OSG paths as createAccelerator builds them.
std::unique_ptr<Accelerator> createOsgAccelerator(const RenderScene& scene, const SceneGraphBinding* graph,
                                                  OsgAccelerator::Mode mode);

}  // namespace specula
