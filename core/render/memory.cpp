#include "core/render/memory.h"

#include <set>

#include "core/base/process_memory.h"

namespace specula {

namespace {
template <class V>
uint64_t bytesOf(const V& v) {
    return uint64_t(v.size()) * sizeof(typename V::value_type);
}
}  // namespace

uint64_t sceneGeometryBytes(const RenderScene& s) {
    uint64_t b = bytesOf(s.positions) + bytesOf(s.normals) + bytesOf(s.uvs) + bytesOf(s.colors) + bytesOf(s.triangles) +
                 bytesOf(s.triangleMaterial) + bytesOf(s.triangleSource) + bytesOf(s.flatNormals) +
                 bytesOf(s.flatColors);
    for (const auto& unit : s.texCoords) b += bytesOf(unit);
    return b;
}

uint64_t sceneTextureBytes(const RenderScene& s) {
    std::set<const MipPyramid*> seen;
    uint64_t b = 0;
    for (const Texture& t : s.textures) {
        if (!t.pyramid || !seen.insert(t.pyramid.get()).second) continue;
        for (const TextureLevel& level : t.pyramid->levels) b += bytesOf(level.texels);
    }
    return b;
}

uint64_t imageBytes(const Image& image) {
    return bytesOf(image.pixels);
}

MemoryUsage measureMemory(const RenderScene& scene, const Accelerator& accel, uint64_t framebufferBytes) {
    MemoryUsage m;
    m.geometryBytes = sceneGeometryBytes(scene);
    m.bvhBytes = accel.memoryBytes();
    m.textureBytes = sceneTextureBytes(scene);
    m.framebufferBytes = framebufferBytes;
    m.peakRssBytes = peakRssBytes();
    return m;
}

}  // namespace specula
