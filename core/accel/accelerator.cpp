#include "core/accel/accelerator.h"

#include "core/accel/osg_accel.h"
#include "core/base/error.h"

namespace specula {

std::unique_ptr<Accelerator> createAccelerator(AccelKind kind, const RenderScene& scene,
                                               const SceneGraphBinding* graph) {
    switch (kind) {
        case AccelKind::Embree:
            return createEmbreeAccelerator(scene);
        case AccelKind::KdTree:
            return createOsgAccelerator(scene, graph, OsgAccelerator::Mode::KdTree);
        case AccelKind::None:
            return createOsgAccelerator(scene, graph, OsgAccelerator::Mode::Plain);
        default:
            throw Error(std::string("accelerator '") + toString(kind) + "' is not available in this build");
    }
}

}  // namespace specula
