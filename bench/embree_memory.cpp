// embree_memory.cpp - what a scene costs Specula per unique triangle against
// what Embree itself needs for the same triangles (docs/performance.md,
// "Memory per unique triangle").
//
//   specula_embree_memory SCENE [--instancing auto|off]
//
// Prepares SCENE as `specula render` does (Embree) and counts Specula's
// bytes: the RenderScene's arrays and everything its accelerator holds
// (MemoryUsage geometry + bvh). Then builds the bare structure Embree needs
// to answer the same rays, on a fresh device with the same scene flags and
// build quality: one triangle geometry over shared float3 vertices and uint3
// indices for the flat triangles, and for an instanced scene one bottom-level
// scene per prototype with one instance per copy. Its bytes are what
// Embree's memory monitor counts after the commit plus the two buffers.
// Prints one JSON object; it also gives the bytes of the drawable records
// and their node paths (sceneDrawableBytes, part of the geometry bytes, so
// of `ratio`; `ratio_with_drawable_records` is now the same figure) and the
// ratio without them.
#include <embree3/rtcore.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/render/memory.h"
#include "core/render/renderer.h"

using namespace specula;

namespace {

bool countBytes(void* user, ssize_t bytes, bool) {
    static_cast<std::atomic<int64_t>*>(user)->fetch_add(bytes, std::memory_order_relaxed);
    return true;
}

struct Bare {
    uint64_t deviceBytes = 0, bufferBytes = 0;
};

RTCScene newScene(RTCDevice d) {
    RTCScene s = rtcNewScene(d);
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);  // as Specula builds its scenes
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    return s;
}

/// Attaches `count` triangles of `tri` over `verts` (x, y, z per vertex, padded) to `s`.
void attachTriangles(RTCDevice d, RTCScene s, const std::vector<float>& verts, size_t vertexCount, const uint32_t* tri,
                     size_t count) {
    RTCGeometry g = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, verts.data(), 0, 3 * sizeof(float),
                               vertexCount);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, tri, 0, 3 * sizeof(uint32_t), count);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
}

template <class V>
std::vector<float> packed(const std::vector<V>& p) {
    std::vector<float> out(p.size() * 3 + 4, 0.f);  // Embree may read 16 bytes past the last vertex
    for (size_t i = 0; i < p.size(); ++i) {
        out[3 * i + 0] = float(p[i].x);
        out[3 * i + 1] = float(p[i].y);
        out[3 * i + 2] = float(p[i].z);
    }
    return out;
}

Bare bareEmbree(const RenderScene& scene) {
    std::atomic<int64_t> bytes{0};
    RTCDevice d = rtcNewDevice("verbose=0");
    if (!d) throw Error("Embree: could not create a device");
    rtcSetDeviceMemoryMonitorFunction(d, countBytes, &bytes);
    Bare b;
    RTCScene top = newScene(d);
    // Flat triangles (RenderScene::triangles holds triangles first, then points and lines).
    const size_t flat = scene.triangleCount();
    std::vector<float> verts = packed(scene.positions);
    std::vector<uint32_t> index;
    index.reserve(flat * 3);
    for (size_t t = 0; t < flat; ++t)
        for (uint32_t k : scene.triangles[t]) index.push_back(k);
    if (flat) attachTriangles(d, top, verts, scene.positions.size(), index.data(), flat);
    // Prototypes and their instances.
    std::vector<float> protoVerts = packed(scene.protoPositions.get());
    std::vector<uint32_t> protoIndex;
    protoIndex.reserve(scene.protoTriangles.size() * 3);
    for (const auto& t : scene.protoTriangles)
        for (uint32_t k : t) protoIndex.push_back(k);
    std::vector<RTCScene> blas;
    for (const Prototype& p : scene.prototypes) {
        RTCScene s = newScene(d);
        attachTriangles(d, s, protoVerts, scene.protoPositions.size(), protoIndex.data() + 3 * size_t(p.firstTriangle),
                        p.triangleCount);
        rtcCommitScene(s);
        blas.push_back(s);
    }
    for (uint32_t i = 0; i < scene.instances.size(); ++i) {
        RTCGeometry g = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, blas[scene.instances[i].prototype]);
        float xfm[12];
        for (int k = 0; k < 12; ++k) xfm[k] = float(scene.instanceMatrix(i)[k]);
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
        rtcCommitGeometry(g);
        rtcAttachGeometry(top, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(top);
    if (rtcGetDeviceError(d) != RTC_ERROR_NONE) throw Error("Embree: building the bare scene failed");
    b.deviceBytes = uint64_t(std::max<int64_t>(0, bytes.load()));
    // The buffers Embree reads and does not copy: 12 bytes per vertex and per triangle.
    b.bufferBytes = uint64_t(scene.positions.size() + scene.protoPositions.size()) * 12 +
                    uint64_t(flat + scene.protoTriangles.size()) * 12;
    for (RTCScene s : blas) rtcReleaseScene(s);
    rtcReleaseScene(top);
    rtcReleaseDevice(d);
    return b;
}

[[noreturn]] void usage(const char* msg) {
    std::cerr << "specula_embree_memory: error: " << msg
              << "\nusage: specula_embree_memory SCENE [--instancing auto|off]" << std::endl;
    std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
    std::string path;
    RenderSettings settings;
    settings.accel = AccelKind::Embree;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--instancing") == 0) {
            if (i + 1 >= argc) usage("--instancing needs auto or off");
            const std::string v = argv[++i];
            if (v == "auto")
                settings.instancing = InstancingMode::Auto;
            else if (v == "off")
                settings.instancing = InstancingMode::Off;
            else
                usage(("--instancing: '" + v + "' is neither auto nor off").c_str());
        } else if (path.empty()) {
            path = argv[i];
        } else {
            usage(("unexpected argument '" + std::string(argv[i]) + "'").c_str());
        }
    }
    if (path.empty()) usage("no scene given");
    try {
        PreparedScene ps = prepareSceneFile(path, settings);
        const MemoryUsage m = measureMemory(ps.scene, *ps.accel, 0);
        uint64_t unique = ps.scene.triangleCount();
        for (const Prototype& p : ps.scene.prototypes) unique += p.triangleCount;
        const Bare bare = bareEmbree(ps.scene);
        const uint64_t specula = m.geometryBytes + m.bvhBytes, embree = bare.deviceBytes + bare.bufferBytes;
        nlohmann::json j;
        j["scene"] = path;
        j["unique_triangles"] = unique;
        j["specula_geometry_bytes"] = m.geometryBytes;
        j["specula_bvh_bytes"] = m.bvhBytes;
        j["embree_device_bytes"] = bare.deviceBytes;
        j["embree_buffer_bytes"] = bare.bufferBytes;
        j["specula_bytes_per_unique_triangle"] = unique ? double(specula) / double(unique) : 0.0;
        j["embree_bytes_per_unique_triangle"] = unique ? double(embree) / double(unique) : 0.0;
        j["ratio"] = embree ? double(specula) / double(embree) : 0.0;
        const uint64_t records = sceneDrawableBytes(ps.scene);  // within specula_geometry_bytes
        j["specula_drawable_record_bytes"] = records;
        j["ratio_with_drawable_records"] = embree ? double(specula) / double(embree) : 0.0;
        j["ratio_without_drawable_records"] = embree ? double(specula - records) / double(embree) : 0.0;
        std::cout << j.dump(2) << std::endl;
    } catch (const std::exception& e) {
        std::cerr << "specula_embree_memory: error: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}
