#include "core/render/memory.h"

#include <set>

#include "core/base/process_memory.h"
#include "core/scene/instancing.h"

namespace specula {

uint64_t sceneGeometryBytes(const RenderScene& s) {
    uint64_t b = elementBytes(s.positions) + elementBytes(s.normals) + elementBytes(s.uvs) + elementBytes(s.colors) +
                 elementBytes(s.triangles) + elementBytes(s.triangleMaterial) + elementBytes(s.triangleSource) +
                 elementBytes(s.flatNormals) + elementBytes(s.flatColors) + elementBytes(s.flatCorners);
    for (const auto& unit : s.texCoords) b += elementBytes(unit);
    return b + instancingBytes(s) + sceneDrawableBytes(s);
}

uint64_t sceneDrawableBytes(const RenderScene& s) {
    return elementBytes(s.drawables) + (s.nodePaths ? s.nodePaths->bytes() : 0);
}

uint64_t sceneTextureBytes(const RenderScene& s) {
    std::set<const MipPyramid*> seen;
    uint64_t b = 0;
    for (const Texture& t : s.textures) {
        if (!t.pyramid || !seen.insert(t.pyramid.get()).second) continue;
        for (const TextureLevel& level : t.pyramid->levels) b += elementBytes(level.texels);
    }
    return b;
}

uint64_t imageBytes(const Image& image) {
    return elementBytes(image.pixels);
}

MemoryUsage measureMemory(const RenderScene& scene, const Accelerator& accel, uint64_t framebufferBytes) {
    MemoryUsage m;
    m.geometryBytes = sceneGeometryBytes(scene);
    m.bvhBytes = accel.memoryBytesBeside(scene);
    m.textureBytes = sceneTextureBytes(scene);
    m.framebufferBytes = framebufferBytes;
    m.peakRssBytes = peakRssBytes();
    return m;
}

}  // namespace specula
