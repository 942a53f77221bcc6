#include "core/accelerator.h"

#include "core/error.h"

namespace specula {

std::unique_ptr<Accelerator> createAccelerator(AccelKind kind, const RenderScene& scene) {
    switch (kind) {
    case AccelKind::Embree: return createEmbreeAccelerator(scene);
    default:
        throw Error(std::string("accelerator '") + toString(kind) + "' is not available in this build");
    }
}

}  // namespace specula
