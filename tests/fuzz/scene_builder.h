#pragma once
/// Builds an OSG scene graph in memory from fuzz bytes (no file reader):
/// random nodes (Group, MatrixTransform with singular and NaN matrices,
/// Geode, Billboard, LOD, Switch, LightSource, osgText labels, and the
/// update callbacks a simulation time poses: AnimationPathCallback,
/// Sequence, a Switch toggled by time), geometries with every primitive
/// mode and out-of-range indices, arrays of mismatched lengths and
/// bindings, and every state attribute in the table of scene_builder.cpp
/// with random values (NaN, zero, huge); the render settings get a random
/// simulation time. Used by the libFuzzer target
/// tests/fuzz/fuzz_scene.cpp and by tests/fuzz_scene_test.cpp, which
/// replays the recorded findings through the same code.
#include <cstddef>
#include <cstdint>
#include <osg/Node>
#include <osg/ref_ptr>
#include <vector>

#include "core/render/settings.h"

namespace specula::fuzz {

struct FuzzScene {
    osg::ref_ptr<osg::Node> root;
    RenderSettings settings;  // 8x8, depth 3, one thread; the accelerator and the time from the bytes
    /// How many things each state-attribute maker (attributeKinds()) and
    /// each node maker (nodeKinds()) built: what a test checks every maker
    /// is reached by.
    std::vector<unsigned> attributesMade, nodesMade;
};

FuzzScene buildScene(const uint8_t* data, size_t size);

/// buildScene, then extraction and the tiny render in-process. Returns
/// false when Specula refused the scene with a specula::Error (a clean
/// refusal); anything else escaping is a finding.
bool runScene(const uint8_t* data, size_t size);

/// The number of entries in the state-attribute table.
size_t attributeKinds();

/// The number of node makers of buildScene.
size_t nodeKinds();

}  // namespace specula::fuzz
