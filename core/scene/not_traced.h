#pragma once
/// What the tracer does not draw as the GL view does, named instead of
/// dropped silently (docs/rendering-model.md, "What is not traced"). One
/// table of kinds (not_traced.cpp): a new kind is one line there plus a
/// call of noteNotTraced where extraction meets it.
#include <cstdint>
#include <memory>
#include <osg/Node>
#include <osg/StateSet>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "core/scene/scene.h"
#include "core/scene/state_inherit.h"

namespace specula {

struct NotTracedKind {
    const char* kind;  // the id in `specula info` and its JSON
    const char* what;  // what it is and what the tracer does instead
};

/// Every kind, in the order warnings list them.
const std::vector<NotTracedKind>& notTracedKinds();

/// Records `kind` at `path` (once per kind and path). `kind` must be in the table.
void noteNotTraced(std::vector<NotTraced>& out, const char* kind, const osg::NodePath& path);

/// Checks one node for the kinds a node is (osgFX effects, osgShadow
/// scenes, osgParticle systems, osgText labels, other drawables that are
/// not osg::Geometry, ...). `path` ends at `node`. The kinds state is are
/// found by noteNotTracedState, where the state takes effect.
void noteNotTracedNode(std::vector<NotTraced>& out, const osg::Node& node, const osg::NodePath& path);

/// The part of the GL state the not-traced kinds depend on, as osg::State
/// applies it to a drawable: every state set on the path from the root
/// (the viewer's defaults) down to the drawable's own, inherited with
/// OVERRIDE / PROTECTED (core/scene/state_inherit.h), and the render bin
/// as the cull visitor picks it. Immutable and shared: a state set that
/// holds nothing checked here shares its parent's.
class NotTracedState {
public:
    /// The viewer's starting state (osg::StateSet::setGlobalDefaults,
    /// osgUtil::SceneView): GL_DEPTH_TEST on, GL_LIGHT0 on with the headlight.
    static std::shared_ptr<const NotTracedState> viewerDefaults(bool headlight);
    /// `parent` with `node`'s state set and `clipNodePlanes` (bit i: the node
    /// is an osg::ClipNode giving plane i) on top.
    static std::shared_ptr<const NotTracedState> inherit(const std::shared_ptr<const NotTracedState>& parent,
                                                         const osg::Node& node, unsigned clipNodePlanes);

    /// What GL draws with this state and the tracer does not: kinds of the table.
    const std::vector<const char*>& kinds() const { return m_kinds; }
    /// Bit i: GL_CLIP_PLANEi on with no plane set on the path (a ClipNode elsewhere may give one).
    unsigned bareClipPlanes() const { return m_bareClipPlanes; }
    /// The GLSL program in effect (glsl-program), or null.
    const osg::StateAttribute* program() const;

    const osg::StateAttribute* attribute(osg::StateAttribute::Type type, unsigned member = 0) const;
    const osg::StateAttribute* textureAttribute(unsigned unit, osg::StateAttribute::Type type) const;
    bool modeOn(GLenum mode) const;  // unset: off (the viewer's defaults are set)
    bool textureModeOn(unsigned unit, GLenum mode) const;

private:
    const StateSlot* find(uint64_t key) const;
    void applyStateSet(const osg::StateSet& ss);
    void findKinds();

    std::vector<std::pair<uint64_t, StateSlot>> m_slots;  // by key, sorted
    unsigned m_units = 0;                                 // texture units any slot names
    unsigned m_clipNodePlanes = 0;  // bit i: an osg::ClipNode above gives plane i (positional state)
    unsigned m_bareClipPlanes = 0;
    bool m_depthSortedBin = false;  // in the depth-sorted (transparent) bin
    int m_binOverrides = 0;         // enclosing state sets with OVERRIDE_RENDERBIN_DETAILS
    std::vector<const char*> m_kinds;
};

/// What one extraction walk keeps for naming state: the (kind, path) pairs
/// noted, so each is noted once in constant time, and the clip planes of
/// the whole view.
struct NotTracedWalk {
    std::unordered_set<std::string> seen;
    unsigned stagePlanes = 0;                            // bit i: a ClipNode of the view gives plane i
    std::vector<std::pair<std::string, unsigned>> bare;  // drawables with GL_CLIP_PLANEi on and no plane of their own
};

/// `parent` with `node`'s state on top (NotTracedState::inherit); a ClipNode's planes go to `walk`.
std::shared_ptr<const NotTracedState> inheritNotTraced(const std::shared_ptr<const NotTracedState>& parent,
                                                       const osg::Node& node, NotTracedWalk& walk);

/// Records the kinds of `state` at the drawable `path` ends at (once per
/// kind and path). An osgText label's own GLSL program is what its traced
/// glyphs reproduce: not named.
void noteNotTracedState(std::vector<NotTraced>& out, NotTracedWalk& walk, const NotTracedState& state,
                        const osg::Drawable& drawable, const osg::NodePath& path);

/// After the walk: a ClipNode's planes are positional state of the whole
/// view (osgUtil::CullVisitor::apply(ClipNode&)), so GL clips every drawable
/// whose GL_CLIP_PLANEi is on, under the ClipNode or not.
void finishNotTraced(std::vector<NotTraced>& out, NotTracedWalk& walk);

/// One warning per kind present: "not traced: 2 GLSL programs (osg::Program) at root/a, root/b: ...".
std::vector<std::string> notTracedWarnings(const std::vector<NotTraced>& items);

}  // namespace specula
