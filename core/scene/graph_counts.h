#pragma once
/// How much of a scene graph is shared, counted on the graph before (or
/// without) flattening: unique against drawn triangles and the instances an
/// instancing build would make (`specula info`), and the memory budget that
/// refuses a scene whose flattened form would not fit (docs/performance.md,
/// "Memory").
#include <cstdint>
#include <osg/Node>
#include <string>

namespace specula {

/// Counted over the nodes extraction walks (active children, node masks,
/// cameras that render in the view, every drawable of a billboard), with
/// triangles as extraction makes them (osg::TriangleIndexFunctor over each
/// osg::Geometry with a vertex array).
///
/// A node's *paths* are the root-to-node paths the walk takes to it; a node
/// is *shared* when it has more than one. Sharing only grows downwards, so
/// along each path there is a first shared node: the root of the outermost
/// shared subgraph on that path.
struct GraphCounts {
    /// Triangles summed over every path: what extraction flattens and traces.
    uint64_t trianglesDrawn = 0;
    /// Triangles of distinct osg::Geometry objects, each once however many paths reach it.
    uint64_t trianglesUnique = 0;
    /// Geometries with triangles, over every path / each once.
    uint64_t drawablesDrawn = 0, drawablesUnique = 0;
    /// Paths whose first shared node has triangles below it: the instances a
    /// one-level build (a top level of instances over one bottom-level
    /// structure per outermost shared subgraph, nested sharing flattened
    /// into it) would create. A Geode under N MatrixTransforms: N.
    uint64_t instances = 0;
    /// Distinct first shared nodes: the bottom-level structures of that build.
    uint64_t sharedSubgraphs = 0;
    /// References (parent to child, each parent counted once) into nodes
    /// reached by more than one reference: the instances a multi-level
    /// build, with one structure per shared node, would create. For M copies
    /// of a group holding N copies of a Geode: M + N (instances: M).
    uint64_t instancesNested = 0;
};

/// Walks `root` (a graph checkGraphStructure accepted: no cycles, bounded
/// depth). Throws specula::Error on a cycle.
GraphCounts countGraph(osg::Node* root);

/// Bytes flattening is estimated to need per drawn triangle: the render
/// scene's arrays and the Embree BVH with its copies, as measured on a
/// shared indexed mesh (docs/performance.md, "Memory").
constexpr uint64_t kFlattenedBytesPerTriangle = 200;
/// trianglesDrawn * kFlattenedBytesPerTriangle.
uint64_t estimateFlattenedBytes(const GraphCounts& c);
/// Bytes per instance of an instancing build: its record, its drawable
/// record and path, Embree's instance (docs/performance.md, "Scale").
constexpr uint64_t kInstanceBytes = 1024;
/// An instancing build: the unique triangles at kFlattenedBytesPerTriangle
/// and kInstanceBytes per path to a shared geometry beyond its first
/// (drawablesDrawn - drawablesUnique); billboards and geometry instancing
/// cannot take are flattened all the same, so this is a lower bound there.
uint64_t estimateInstancedBytes(const GraphCounts& c);

/// The budget flattening may use when ExtractOptions::memoryBudgetBytes is
/// 0: set by `--memory-budget-mb`, else defaultMemoryBudgetBytes(). 0 here
/// goes back to that default.
void setMemoryBudgetDefault(uint64_t bytes);
uint64_t memoryBudgetDefault();
/// Three quarters of the physical memory (0: unknown, no budget).
uint64_t defaultMemoryBudgetBytes();

/// Throws specula::Error naming `file`, the drawn and unique triangles, the
/// estimate, the budget and the flag that raises it when the flattened form
/// of `root` would exceed `budgetBytes` (0: memoryBudgetDefault()). Returns
/// the counts otherwise.
/// With `instancing`, the estimate is estimateInstancedBytes.
GraphCounts checkFlattenBudget(osg::Node* root, const std::string& file, uint64_t budgetBytes = 0,
                               bool instancing = false);

}  // namespace specula
