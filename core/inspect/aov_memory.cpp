#include "core/inspect/aov_memory.h"

#include "core/base/process_memory.h"

namespace specula {

uint64_t aovBufferBytes(const AovBuffers& b) {
    return elementBytes(b.depth) + elementBytes(b.normal) + elementBytes(b.albedo) + elementBytes(b.objectId) +
           elementBytes(b.rays) + elementBytes(b.recursion) + elementBytes(b.mip) + elementBytes(b.objectColors) +
           elementBytes(b.timeNs);
}

}  // namespace specula
