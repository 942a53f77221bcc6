#pragma once
/// What the tracer does not draw as the GL view does, named instead of
/// dropped silently (docs/rendering-model.md, "What is not traced"). One
/// table of kinds (not_traced.cpp): a new kind is one line there plus a
/// call of noteNotTraced where extraction meets it.
#include <osg/Node>
#include <osg/StateSet>
#include <string>
#include <vector>

#include "core/scene/scene.h"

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
/// not osg::Geometry, ...) and its state set for the kinds state is
/// (GLSL programs). `path` ends at `node`.
void noteNotTracedNode(std::vector<NotTraced>& out, const osg::Node& node, const osg::NodePath& path);

/// One warning per kind present: "not traced: 2 GLSL programs (osg::Program) at root/a, root/b: ...".
std::vector<std::string> notTracedWarnings(const std::vector<NotTraced>& items);

}  // namespace specula
