#include "core/inspect/aov_memory.h"

namespace specula {

namespace {
template <class V>
uint64_t bytesOf(const V& v) {
    return uint64_t(v.size()) * sizeof(typename V::value_type);
}
}  // namespace

uint64_t aovBufferBytes(const AovBuffers& b) {
    return bytesOf(b.depth) + bytesOf(b.normal) + bytesOf(b.albedo) + bytesOf(b.objectId) + bytesOf(b.rays) +
           bytesOf(b.recursion) + bytesOf(b.mip) + bytesOf(b.objectColors) + bytesOf(b.timeNs);
}

}  // namespace specula
