#include "core/accel/accelerator.h"

#include <cstring>

#include "core/accel/osg_accel.h"
#include "core/base/error.h"

namespace specula {

namespace {

/// The instances' local-to-world matrices, bit for bit (a shared array is the same).
bool sameMatrices(const RenderScene& a, const RenderScene& b) {
    if (a.instanceToWorld == b.instanceToWorld) return true;
    if (!a.instanceToWorld || !b.instanceToWorld || a.instanceToWorld->size() != b.instanceToWorld->size())
        return false;
    return a.instanceToWorld->empty() || std::memcmp(a.instanceToWorld->data(), b.instanceToWorld->data(),
                                                     a.instanceToWorld->size() * sizeof(AffineMatrix)) == 0;
}

/// The prototypes and instances an accelerator is built from (Embree keeps
/// each instance's transform and its material's shadow and filter flags).
bool sameInstances(const RenderScene& a, const RenderScene& b, bool transforms = true) {
    if (a.instancing != b.instancing || a.instances.size() != b.instances.size() ||
        a.prototypes.size() != b.prototypes.size() || a.protoPositions.size() != b.protoPositions.size() ||
        a.protoTriangles.size() != b.protoTriangles.size() || a.origin != b.origin)
        return false;
    if (a.instances.empty()) return true;
    if (std::memcmp(a.protoPositions.data(), b.protoPositions.data(), a.protoPositions.size() * sizeof(Vec3d)) != 0 ||
        std::memcmp(a.protoTriangles.data(), b.protoTriangles.data(),
                    a.protoTriangles.size() * sizeof(a.protoTriangles[0])) != 0)
        return false;
    for (size_t i = 0; i < a.instances.size(); ++i) {
        const InstanceRecord &ia = a.instances[i], &ib = b.instances[i];
        const Material &ma = a.materials[ia.material], &mb = b.materials[ib.material];
        if (ia.prototype != ib.prototype || ma.castShadow != mb.castShadow || ma.filtered() != mb.filtered())
            return false;
    }
    if (transforms && !sameMatrices(a, b)) return false;
    for (size_t p = 0; p < a.prototypes.size(); ++p)
        if (a.prototypes[p].firstTriangle != b.prototypes[p].firstTriangle ||
            a.prototypes[p].triangleCount != b.prototypes[p].triangleCount)
            return false;
    return true;
}

}  // namespace

bool sameGeometry(const RenderScene& a, const RenderScene& b) {
    return sameBottomLevels(a, b) && sameMatrices(a, b);
}

bool sameBottomLevels(const RenderScene& a, const RenderScene& b) {
    if (!sameInstances(a, b, false)) return false;
    if (a.positions.size() != b.positions.size() || a.triangles.size() != b.triangles.size()) return false;
    if (!a.positions.empty() &&
        std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)) != 0)
        return false;
    if (!a.triangles.empty() &&
        std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(a.triangles[0])) != 0)
        return false;
    // Embree keeps shadow casters and `castShadow 0` triangles in separate
    // geometries; dielectrics are compared too in case an accelerator
    // treats them apart for shadow rays.
    for (size_t t = 0; t < a.triangles.size(); ++t) {
        const Material& ma = a.materials[a.triangleMaterial[t]];
        const Material& mb = b.materials[b.triangleMaterial[t]];
        if (ma.castShadow != mb.castShadow || (ma.refractiveIndex > 0.f) != (mb.refractiveIndex > 0.f) ||
            ma.filtered() != mb.filtered())
            return false;
    }
    // Points' and lines' radii follow the camera (extraction), so a camera
    // move changes them and Embree must rebuild.
    if (a.widePrims.size() != b.widePrims.size()) return false;
    for (size_t k = 0; k < a.widePrims.size(); ++k) {
        const WidePrimitive &wa = a.widePrims[k], &wb = b.widePrims[k];
        if (wa.radius[0] != wb.radius[0] || wa.radius[1] != wb.radius[1] || wa.point != wb.point ||
            wa.square != wb.square)
            return false;
    }
    if (a.widePrims.empty()) return true;
    // The square points' filter reads the camera's axes.
    return a.camera.eye == b.camera.eye && a.camera.center == b.camera.center && a.camera.up == b.camera.up;
}

std::unique_ptr<Accelerator> createAccelerator(AccelKind kind, const RenderScene& scene, const SceneGraphBinding* graph,
                                               int buildThreads) {
    switch (kind) {
        case AccelKind::Embree:
            return createEmbreeAccelerator(scene, buildThreads);
        case AccelKind::KdTree:
        case AccelKind::None:
            if (!scene.instances.empty())
                throw Error(scene.sourceFile + ": the " + toString(kind) +
                            " accelerator traces the OSG graph and needs the scene flattened; it was extracted "
                            "with instances (extract it for this accelerator, or with --instancing off)");
            break;
        default:
            break;
    }
    switch (kind) {
        case AccelKind::Embree:
            return createEmbreeAccelerator(scene, buildThreads);
        case AccelKind::KdTree:
            return createOsgAccelerator(scene, graph, OsgAccelerator::Mode::KdTree);
        case AccelKind::None:
            return createOsgAccelerator(scene, graph, OsgAccelerator::Mode::Plain);
        default:
            throw Error(std::string("accelerator '") + toString(kind) + "' is not available in this build");
    }
}

}  // namespace specula
