#pragma once
/// The workbench's undo history: after every scene edit (lights, materials,
/// Photorealism keys, transforms, structural edits, the camera) a snapshot
/// of the graph and the camera. Undo and redo restore a snapshot; the render
/// scene is re-extracted from it, so an unchanged triangle set keeps the BVH
/// as any edit does. A snapshot copies nodes, drawables, state sets, state
/// attributes and user data (what edits change) and shares vertex arrays,
/// primitive sets and images with the graph (which edits never change in
/// place), so it costs little more than the node count. Each object is
/// copied once however many paths reach it (core/scene/graph_copy.h): the
/// snapshot of an instanced scene is instanced.
#include <osg/Node>
#include <osg/Quat>
#include <osg/Transform>
#include <osg/observer_ptr>
#include <osg/ref_ptr>
#include <string>
#include <vector>

#include "core/base/options.h"

namespace specula::gui {

/// What a transform edit sets: a MatrixTransform's matrix, or a
/// PositionAttitudeTransform's position, attitude, scale and pivot.
struct TransformState {
    bool pat = false;
    osg::Matrixd matrix;
    osg::Vec3d position, scale{1, 1, 1}, pivot;
    osg::Quat attitude;
};
TransformState captureTransform(const osg::Transform& t);
/// Puts `s` back on `t` (of the kind it was captured from).
void restoreTransform(osg::Transform& t, const TransformState& s);

/// A step that only changed one transform of the live graph: undo and redo
/// set it back instead of restoring the graph snapshot, which keeps the
/// live graph (and so the instancing of its subtrees) and lets the session
/// move instances only (Session::undo).
struct TransformStep {
    osg::observer_ptr<osg::Transform> node;
    TransformState before, after;
};

struct HistoryEntry {
    std::string label;              // what the edit was ("light", "material", "camera", ...)
    osg::ref_ptr<osg::Node> graph;  // the graph after it (never edited itself)
    CameraOverride camera;          // the render camera after it
    bool userCamera = false;        // the GL view's camera (else the scene's own)
    double time = 0;                // when it was recorded (coalescing)
    /// Set (node valid) when the step only changed one transform.
    TransformStep transform;
    /// The nodes of `graph` whose subtrees extraction instanced because the
    /// user had edited them (AppState::instancedNodes) when it was recorded:
    /// a restore instances the same ones, so the step traces as it did.
    std::vector<osg::ref_ptr<osg::Node>> instanced;
};

/// A copy of `root` an edit of the original cannot reach (see above).
osg::ref_ptr<osg::Node> snapshotGraph(osg::Node* root);
/// The same, and `followed[i]` the copy of `follow[i]` (null when not below `root`).
osg::ref_ptr<osg::Node> snapshotGraph(osg::Node* root, const std::vector<const osg::Node*>& follow,
                                      std::vector<osg::ref_ptr<osg::Node>>& followed);

class EditHistory {
public:
    /// A new document: the history is its state as opened.
    /// `instanced`: the nodes of `root` extraction instances (HistoryEntry::instanced).
    void reset(osg::Node* root, const CameraOverride& camera, bool userCamera, const std::string& label = "opened",
               const std::vector<const osg::Node*>& instanced = {});
    /// After an edit: drops what could be redone, then appends. An edit of
    /// the same kind within `coalesceSeconds` of the last one (a slider being
    /// dragged, the trackball moving) replaces it instead, so one gesture is
    /// one step. A camera-only entry shares the graph of the one before.
    /// `step`: the edit changed that one transform only (a coalesced step
    /// keeps the first edit's `before`; two transforms in one step have none).
    void record(const std::string& label, osg::Node* root, bool graphChanged, const CameraOverride& camera,
                bool userCamera, double now, double coalesceSeconds = 0.75, const TransformStep* step = nullptr,
                const std::vector<const osg::Node*>& instanced = {});
    bool canUndo() const { return m_current > 0; }
    bool canRedo() const { return m_current + 1 < m_entries.size(); }
    /// The entry to restore, or null at either end; the current step moves.
    const HistoryEntry* undo();
    const HistoryEntry* redo();
    const HistoryEntry* jumpTo(size_t index);
    const std::vector<HistoryEntry>& entries() const { return m_entries; }
    size_t current() const { return m_current; }
    const HistoryEntry* currentEntry() const { return m_entries.empty() ? nullptr : &m_entries[m_current]; }
    /// The step the file on disk holds (saved or opened), for the dirty flag.
    void markSaved() { m_saved = m_current; }
    bool atSaved() const { return m_saved == m_current; }
    /// Oldest entries go beyond this many steps.
    static constexpr size_t kMaxEntries = 100;

private:
    std::vector<HistoryEntry> m_entries;
    size_t m_current = 0;
    size_t m_saved = 0;  // SIZE_MAX: no entry matches the file
};

}  // namespace specula::gui
