#include "core/scene/graph_counts.h"

#include <atomic>
#include <osg/Billboard>
#include <osg/Camera>
#include <osg/Geometry>
#include <osg/NodeVisitor>
#include <osg/PrimitiveSet>
#include <unordered_map>
#include <vector>

#include "core/base/error.h"
#include "core/base/process_memory.h"
#include "core/scene/graph_checks.h"

namespace specula {

namespace {

/// Triangles osg::TriangleIndexFunctor makes of `count` indices in `mode`,
/// by its loops' arithmetic: the indices themselves are never read, so a
/// count no array backs (a file's, a fuzzer's) costs nothing and reads
/// nothing. GL_TRIANGLES drops an incomplete last triangle, as GL and
/// extraction do.
uint64_t trianglesFor(GLenum mode, uint64_t count) {
    switch (mode) {
        case GL_TRIANGLES:
            return count / 3;
        case GL_TRIANGLE_STRIP:
        case GL_TRIANGLE_FAN:
        case GL_POLYGON:
            return count > 2 ? count - 2 : 0;
        case GL_QUADS:
            return count / 4 * 2;
        case GL_QUAD_STRIP:
            return count > 3 ? (count - 2) / 2 * 2 : 0;
        default:
            return 0;
    }
}

/// Triangles extraction makes of `d` (core/scene/extract.cpp, addGeometry).
uint64_t trianglesOf(const osg::Drawable& d) {
    const osg::Geometry* g = d.asGeometry();
    if (!g) return 0;
    const osg::Array* verts = g->getVertexArray();
    if (!verts || verts->getNumElements() == 0) return 0;
    uint64_t n = 0;
    for (unsigned s = 0; s < g->getNumPrimitiveSets(); ++s) {
        const osg::PrimitiveSet* ps = g->getPrimitiveSet(s);
        if (!ps) continue;
        const GLenum mode = ps->getMode();
        if (auto* lengths = dynamic_cast<const osg::DrawArrayLengths*>(ps)) {
            for (GLsizei len : *lengths) n += len > 0 ? trianglesFor(mode, uint64_t(len)) : 0;
        } else if (auto* multi = dynamic_cast<const osg::MultiDrawArrays*>(ps)) {
            for (GLsizei len : multi->getCounts()) n += len > 0 ? trianglesFor(mode, uint64_t(len)) : 0;
        } else {
            n += trianglesFor(mode, ps->getNumIndices());
        }
    }
    return n;
}

/// Records the graph as extraction walks it, each node expanded once: the
/// child references of every node (repeated for a child referenced twice)
/// and a post-order, so path counts follow without enumerating paths.
class SharingVisitor : public osg::NodeVisitor {
public:
    SharingVisitor() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}

    struct Node {
        const osg::Node* node = nullptr;
        std::vector<uint32_t> children;
        uint64_t triangles = 0;  // its own (drawables)
        bool drawable = false, expanded = false, open = false;
    };
    std::vector<Node> nodes;
    std::vector<uint32_t> postOrder;

    void apply(osg::Node& n) override {
        visit(n, [&] { traverse(n); });
    }
    void apply(osg::Camera& cam) override {
        // Extraction's rule: a camera that renders elsewhere is not in the view.
        bool nestedInView = cam.getReferenceFrame() == osg::Transform::RELATIVE_RF &&
                            cam.getRenderOrder() == osg::Camera::NESTED_RENDER;
        if (!nestedInView && getNodePath().size() > 1) return;
        apply(static_cast<osg::Node&>(cam));
    }
    void apply(osg::Drawable& d) override { visitDrawable(d); }
    void apply(osg::Billboard& bb) override {
        // Extraction turns every geometry of a billboard, masks aside.
        visit(bb, [&] {
            for (unsigned i = 0; i < bb.getNumDrawables(); ++i)
                if (osg::Drawable* d = bb.getDrawable(i); d && d->asGeometry()) visitDrawable(*d);
        });
    }

private:
    void visitDrawable(osg::Drawable& d) {
        visit(d, [&] {
            Node& n = nodes[m_ids[&d]];
            n.drawable = true;
            n.triangles = trianglesOf(d);
        });
    }

    template <class Expand>
    void visit(osg::Node& n, Expand&& expand) {
        auto [it, added] = m_ids.emplace(&n, uint32_t(nodes.size()));
        const uint32_t id = it->second;
        if (added) {
            nodes.emplace_back();
            nodes.back().node = &n;
        }
        if (!m_stack.empty()) nodes[m_stack.back()].children.push_back(id);
        if (nodes[id].open) throw Error(nodePathString(getNodePath()) + ": the node contains itself");
        if (nodes[id].expanded) return;
        nodes[id].expanded = nodes[id].open = true;
        m_stack.push_back(id);
        expand();
        m_stack.pop_back();
        nodes[id].open = false;
        postOrder.push_back(id);
    }

    std::unordered_map<const osg::Node*, uint32_t> m_ids;
    std::vector<uint32_t> m_stack;
};

uint64_t saturatingMul(uint64_t a, uint64_t b) {
    if (a != 0 && b > UINT64_MAX / a) return UINT64_MAX;
    return a * b;
}
uint64_t saturatingAdd(uint64_t a, uint64_t b) {
    return a > UINT64_MAX - b ? UINT64_MAX : a + b;
}

std::atomic<uint64_t>& budgetOverride() {
    static std::atomic<uint64_t> b{0};
    return b;
}

}  // namespace

GraphCounts countGraph(osg::Node* root) {
    GraphCounts c;
    if (!root) return c;
    SharingVisitor v;
    root->accept(v);
    const auto& nodes = v.nodes;
    const size_t n = nodes.size();
    // Triangles below one instance of each node: children before parents.
    std::vector<uint64_t> below(n, 0);
    for (uint32_t id : v.postOrder) {
        uint64_t t = nodes[id].triangles;
        for (uint32_t ch : nodes[id].children) t = saturatingAdd(t, below[ch]);
        below[id] = t;
    }
    // Paths and references: parents before children (reverse post-order).
    std::vector<uint64_t> paths(n, 0), refs(n, 0);
    if (!v.postOrder.empty()) paths[v.postOrder.back()] = 1;  // the root finishes last
    for (auto it = v.postOrder.rbegin(); it != v.postOrder.rend(); ++it)
        for (uint32_t ch : nodes[*it].children) {
            paths[ch] = saturatingAdd(paths[ch], paths[*it]);
            ++refs[ch];
        }
    std::vector<bool> outermost(n, false);
    for (uint32_t id : v.postOrder) {
        const auto& node = nodes[id];
        if (node.drawable && node.triangles > 0) {
            c.trianglesDrawn = saturatingAdd(c.trianglesDrawn, saturatingMul(paths[id], node.triangles));
            c.trianglesUnique += node.triangles;
            c.drawablesDrawn = saturatingAdd(c.drawablesDrawn, paths[id]);
            ++c.drawablesUnique;
        }
        if (refs[id] > 1 && below[id] > 0) c.instancesNested += refs[id];
        if (paths[id] != 1) continue;
        for (uint32_t ch : node.children)
            if (paths[ch] > 1 && below[ch] > 0) {
                ++c.instances;
                if (!outermost[ch]) ++c.sharedSubgraphs;
                outermost[ch] = true;
            }
    }
    return c;
}

uint64_t estimateFlattenedBytes(const GraphCounts& c) {
    return saturatingMul(c.trianglesDrawn, kFlattenedBytesPerTriangle);
}

uint64_t estimateInstancedBytes(const GraphCounts& c) {
    return saturatingAdd(saturatingMul(c.trianglesUnique, kFlattenedBytesPerTriangle),
                         saturatingMul(c.drawablesDrawn - c.drawablesUnique, kInstanceBytes));
}

void setMemoryBudgetDefault(uint64_t bytes) {
    budgetOverride() = bytes;
}

uint64_t memoryBudgetDefault() {
    const uint64_t b = budgetOverride();
    return b ? b : defaultMemoryBudgetBytes();
}

uint64_t defaultMemoryBudgetBytes() {
    return physicalMemoryBytes() / 4 * 3;
}

GraphCounts checkFlattenBudget(osg::Node* root, const std::string& file, uint64_t budgetBytes, bool instancing) {
    GraphCounts c = countGraph(root);
    const uint64_t budget = budgetBytes ? budgetBytes : memoryBudgetDefault();
    const uint64_t need = instancing ? estimateInstancedBytes(c) : estimateFlattenedBytes(c);
    if (budget == 0 || need <= budget) return c;
    if (instancing && c.trianglesDrawn != c.trianglesUnique)
        throw Error(file + ": the scene would need about " + formatBytes(need) + " traced with instances (" +
                    std::to_string(c.trianglesUnique) + " unique triangles at " +
                    std::to_string(kFlattenedBytesPerTriangle) + " bytes each and " +
                    std::to_string(c.drawablesDrawn - c.drawablesUnique) + " instances at " +
                    std::to_string(kInstanceBytes) + "; " + std::to_string(c.trianglesDrawn) +
                    " drawn triangles flattened), above the memory budget of " + formatBytes(budget) +
                    "; raise it with --memory-budget-mb MB (default: 3/4 of physical memory)");
    throw Error(file + ": flattening the scene would need about " + formatBytes(need) + " (" +
                std::to_string(c.trianglesDrawn) + " drawn triangles at " + std::to_string(kFlattenedBytesPerTriangle) +
                " bytes each; " + std::to_string(c.trianglesUnique) + " unique, " + std::to_string(c.instances) +
                " instances), above the memory budget of " + formatBytes(budget) +
                "; raise it with --memory-budget-mb MB (default: 3/4 of physical memory)");
}

}  // namespace specula
