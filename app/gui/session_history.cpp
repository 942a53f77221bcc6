// Session: undo, redo, the history list and Revert to file (edit_history.h).
#include <osg/Group>

#include "app/gui/session.h"
#include "core/scene/loader.h"

namespace specula::gui {

namespace {

/// The child indices from the root to the end of `path`; empty when a link is missing.
std::vector<unsigned> childIndices(const osg::NodePath& path) {
    std::vector<unsigned> out;
    for (size_t i = 1; i < path.size(); ++i) {
        osg::Group* g = path[i - 1]->asGroup();
        unsigned k = g ? g->getChildIndex(path[i]) : 0;
        if (!g || k >= g->getNumChildren()) return {};
        out.push_back(k);
    }
    return out;
}

osg::NodePath followIndices(osg::Node* root, const std::vector<unsigned>& indices) {
    osg::NodePath p{root};
    for (unsigned k : indices) {
        osg::Group* g = p.back()->asGroup();
        if (!g || k >= g->getNumChildren()) return {};
        p.push_back(g->getChild(k));
    }
    return p;
}

}  // namespace

void Session::replaceRoot(osg::ref_ptr<osg::Node> root) {
    if (m_state.live.accel != AccelKind::Embree) {
        // The OSG accelerators trace the graph itself: stop them before it goes.
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();
    }
    std::vector<unsigned> selected;
    if (!m_state.selection.empty()) selected = childIndices(m_state.selection.nodePath());
    const bool follow = m_state.selection.path.size() == 1 || !selected.empty();
    m_state.doc->root = root;
    m_state.selection.clear();
    if (follow) {
        osg::NodePath p = followIndices(root.get(), selected);
        if (!p.empty()) m_state.selection.set(p);
    }
}

void Session::restore(const HistoryEntry& e, const osg::Node* current, const std::string& why) {
    if (!m_state.doc) return;
    const double t0 = nowSeconds();
    // The live graph is always as the current step left it; between steps
    // that share a graph (camera moves) it stays, else a copy of the step's.
    if (e.graph.get() != current) {
        // The step's graph traces as it did: its edited transforms' copies
        // stay instanced (else their next move would re-extract once).
        std::vector<const osg::Node*> instanced;
        for (const auto& n : e.instanced) instanced.push_back(n.get());
        std::vector<osg::ref_ptr<osg::Node>> copies;
        replaceRoot(snapshotGraph(e.graph.get(), instanced, copies));
        m_state.instancedNodes.clear();
        for (const auto& n : copies) m_state.instancedNodes.emplace_back(n.get());
    }
    m_state.live.camera = e.camera;
    m_state.edit.camera = e.camera;
    m_state.userCamera = e.userCamera;
    ++m_state.cameraVersion;
    m_state.doc->dirty = !m_state.edits.atSaved();
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const SceneGraphBinding> graph;
    double prep = 0;
    if (!extract(scene, graph, prep)) return;
    adopt(scene, graph, prep);
    StageTimes times;
    times.prepare = prep;
    m_state.log.info(why + ": " + e.label);
    submit(why, false, t0, times);
}

namespace {

bool sameCamera(const CameraOverride& a, const CameraOverride& b) {
    return a.eye == b.eye && a.center == b.center && a.up == b.up && a.fovyDeg == b.fovyDeg;
}

}  // namespace

bool Session::replayTransform(const HistoryEntry& target, const TransformStep& step, const TransformState& state,
                              const std::string& why) {
    osg::ref_ptr<osg::Transform> node;
    if (!m_state.doc || !step.node.lock(node)) return false;
    // Only on the live graph the step was made on, with the camera as it is.
    bool live = false;
    for (const osg::NodePath& p : node->getParentalNodePaths())
        live |= !p.empty() && p.front() == m_state.doc->root.get();
    if (!live || !sameCamera(target.camera, m_state.live.camera) || target.userCamera != m_state.userCamera)
        return false;
    if (m_state.live.accel != AccelKind::Embree) {
        // The OSG accelerators walk the graph's matrices while they trace.
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();
    }
    const double t0 = nowSeconds();
    restoreTransform(*node, state);
    m_state.log.info(why + ": " + target.label);
    std::string full;
    if (moveTransform(*node, why, full, false)) return true;
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const SceneGraphBinding> graph;
    double prep = 0;
    if (!extract(scene, graph, prep)) return true;  // the graph is as the step has it; the error is logged
    adopt(scene, graph, prep);
    StageTimes times;
    times.prepare = prep;
    submit(why, false, t0, times);
    EditCost& cost = m_state.lastEdit;
    cost = EditCost{};
    cost.what = why;
    cost.job = m_lastJob;
    cost.reextracted = true;
    cost.triangles = m_state.scene->triangleCount();
    cost.fullReason = full;
    return true;
}

bool Session::undo() {
    const osg::Node* current = m_state.edits.currentEntry() ? m_state.edits.currentEntry()->graph.get() : nullptr;
    if (m_state.edits.canUndo()) {
        const TransformStep step = m_state.edits.currentEntry()->transform;
        const HistoryEntry& target = m_state.edits.entries()[m_state.edits.current() - 1];
        if (step.node.valid() && replayTransform(target, step, step.before, "undo")) {
            m_state.edits.undo();
            m_state.doc->dirty = !m_state.edits.atSaved();
            return true;
        }
    }
    const HistoryEntry* e = m_state.edits.undo();
    if (!e) return false;
    restore(*e, current, "undo");
    return true;
}

bool Session::redo() {
    const osg::Node* current = m_state.edits.currentEntry() ? m_state.edits.currentEntry()->graph.get() : nullptr;
    if (m_state.edits.canRedo()) {
        const HistoryEntry& target = m_state.edits.entries()[m_state.edits.current() + 1];
        const TransformStep step = target.transform;
        if (step.node.valid() && replayTransform(target, step, step.after, "redo")) {
            m_state.edits.redo();
            m_state.doc->dirty = !m_state.edits.atSaved();
            return true;
        }
    }
    const HistoryEntry* e = m_state.edits.redo();
    if (!e) return false;
    restore(*e, current, "redo");
    return true;
}

bool Session::jumpToHistory(size_t step) {
    const osg::Node* current = m_state.edits.currentEntry() ? m_state.edits.currentEntry()->graph.get() : nullptr;
    const HistoryEntry* e = m_state.edits.jumpTo(step);
    if (!e) return false;
    restore(*e, current, "history");
    return true;
}

bool Session::revertToFile() {
    if (!m_state.doc) return false;
    const std::string path = m_state.doc->path;
    osg::ref_ptr<osg::Node> root;
    std::vector<std::string> imageWarnings;
    LoadReport report;
    try {
        root = loadSceneFile(path, defaultLoadOptions(), &imageWarnings, &report);
    } catch (const std::exception& e) {
        m_state.log.error("revert: " + std::string(e.what()));
        return false;
    }
    for (const auto& w : imageWarnings) m_state.log.warning(w);
    m_state.loadReport = std::move(report);
    replaceRoot(root);
    // An undoable step like any edit; the camera stays where it is.
    sceneEdited(EditScope::Geometry, "revert to file");
    m_state.edits.markSaved();
    m_state.doc->dirty = false;
    return true;
}

}  // namespace specula::gui
