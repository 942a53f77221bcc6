#include "app/gui/edit_history.h"

#include <algorithm>
#include <cstdint>
#include <osg/MatrixTransform>
#include <osg/PositionAttitudeTransform>

#include "core/scene/graph_copy.h"

namespace specula::gui {

osg::ref_ptr<osg::Node> snapshotGraph(osg::Node* root) {
    // Everything an edit changes is copied, once per object however many
    // paths reach it (an instanced scene stays instanced); geometry data and
    // images are shared.
    return copySharedGraph(root, kEditableCopyFlags);
}

osg::ref_ptr<osg::Node> snapshotGraph(osg::Node* root, const std::vector<const osg::Node*>& follow,
                                      std::vector<osg::ref_ptr<osg::Node>>& followed) {
    osg::ref_ptr<osg::Node> copy = copySharedGraph(root, kEditableCopyFlags, follow, followed);
    followed.erase(std::remove(followed.begin(), followed.end(), nullptr), followed.end());
    return copy;
}

TransformState captureTransform(const osg::Transform& t) {
    TransformState s;
    if (const auto* pat = dynamic_cast<const osg::PositionAttitudeTransform*>(&t)) {
        s.pat = true;
        s.position = pat->getPosition();
        s.attitude = pat->getAttitude();
        s.scale = pat->getScale();
        s.pivot = pat->getPivotPoint();
    } else if (const auto* mt = dynamic_cast<const osg::MatrixTransform*>(&t)) {
        s.matrix = mt->getMatrix();
    }
    return s;
}

void restoreTransform(osg::Transform& t, const TransformState& s) {
    if (auto* pat = dynamic_cast<osg::PositionAttitudeTransform*>(&t)) {
        pat->setPosition(s.position);
        pat->setAttitude(s.attitude);
        pat->setScale(s.scale);
        pat->setPivotPoint(s.pivot);
    } else if (auto* mt = dynamic_cast<osg::MatrixTransform*>(&t)) {
        mt->setMatrix(s.matrix);
    }
}

void EditHistory::reset(osg::Node* root, const CameraOverride& camera, bool userCamera, const std::string& label,
                        const std::vector<const osg::Node*>& instanced) {
    m_entries.clear();
    HistoryEntry e;
    e.label = label;
    e.graph = snapshotGraph(root, instanced, e.instanced);
    e.camera = camera;
    e.userCamera = userCamera;
    m_entries.push_back(std::move(e));
    m_current = 0;
    m_saved = 0;
}

void EditHistory::record(const std::string& label, osg::Node* root, bool graphChanged, const CameraOverride& camera,
                         bool userCamera, double now, double coalesceSeconds, const TransformStep* step,
                         const std::vector<const osg::Node*>& instanced) {
    if (m_entries.empty()) {
        reset(root, camera, userCamera, "opened", instanced);
        return;
    }
    m_entries.resize(m_current + 1);  // what could be redone goes
    if (m_saved > m_current) m_saved = SIZE_MAX;
    const bool coalesce = m_current > 0 && m_entries[m_current].label == label &&
                          now - m_entries[m_current].time < coalesceSeconds && m_saved != m_current;
    HistoryEntry e;
    e.label = label;
    // A camera move leaves the graph as the current step has it.
    if (graphChanged) {
        e.graph = snapshotGraph(root, instanced, e.instanced);
    } else {
        e.graph = m_entries[m_current].graph;
        e.instanced = m_entries[m_current].instanced;
    }
    e.camera = camera;
    e.userCamera = userCamera;
    e.time = now;
    if (step) e.transform = *step;
    if (coalesce) {
        const TransformStep& old = m_entries[m_current].transform;
        if (step && old.node.valid() && old.node == step->node)
            e.transform.before = old.before;  // the gesture's start
        else
            e.transform = TransformStep{};  // more than one transform in the step
        m_entries[m_current] = std::move(e);
        return;
    }
    m_entries.push_back(std::move(e));
    m_current = m_entries.size() - 1;
    if (m_entries.size() > kMaxEntries) {
        m_entries.erase(m_entries.begin());
        --m_current;
        m_saved = m_saved == 0 || m_saved == SIZE_MAX ? SIZE_MAX : m_saved - 1;
    }
}

const HistoryEntry* EditHistory::undo() {
    return canUndo() ? &m_entries[--m_current] : nullptr;
}

const HistoryEntry* EditHistory::redo() {
    return canRedo() ? &m_entries[++m_current] : nullptr;
}

const HistoryEntry* EditHistory::jumpTo(size_t index) {
    if (index >= m_entries.size() || index == m_current) return nullptr;
    m_current = index;
    return &m_entries[m_current];
}

}  // namespace specula::gui
