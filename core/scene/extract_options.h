#pragma once
/// What extraction (core/scene/extract.h) is asked for, as plain data so the
/// renderer's header can name it without OSG.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/base/options.h"

namespace specula {

struct ExtractOptions {
    bool headlight = true;
    CameraOverride camera;
    int width = 510, height = 302;  // for the aspect ratio of OSG's home position
    /// Refuse textures larger than this many texels (memory budget).
    size_t maxTextureTexels = size_t(16384) * 16384;
    /// Simulation time the graph is posed at first (core/scene/animate.h).
    double time = 0;
    /// Refuse a scene whose flattened form is estimated above this many bytes
    /// (core/scene/graph_counts.h); 0: memoryBudgetDefault().
    uint64_t memoryBudgetBytes = 0;
    /// Extract each osg::Geometry reached by several node paths once, as a
    /// prototype traced through instances (docs/rendering-model.md,
    /// "Instances"); else flatten every path.
    bool instancing = false;
    /// With instancing: nodes (osg::Node pointers, opaque here) whose
    /// subtree's geometries are instanced even where one path reaches them,
    /// so a transform above them moves instances only (the workbench adds
    /// the transforms it edits; docs/rendering-model.md, "Instances").
    std::vector<const void*> instancedSubgraphs;
    /// Threads for the per-geometry work (index checks, flattening): 0 one
    /// per hardware thread, 1 none besides the caller. The RenderScene is the
    /// same for every count (docs/performance.md, "Parallel prepare and build").
    int threads = 0;
    /// The smallest batch of per-geometry work (vertices or indices) handed
    /// to the pool; smaller ones run on the caller, since waking workers
    /// costs more than they take. 0: every batch (the tests use it).
    size_t minParallelWork = 32768;
};

}  // namespace specula
