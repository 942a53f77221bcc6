#pragma once
/// Simulation time: poses a scene graph as osgViewer's frames show it at a
/// simulation time, by running OSG's update traversal (osgUtil::UpdateVisitor
/// with a FrameStamp) over it, so AnimationPathCallback, osgAnimation's
/// callbacks, Sequence and Switch-toggling callbacks move the graph before
/// extraction reads it. (osgParticle advances in the cull traversal, which
/// this does not run: particle systems are named as not traced.) The rules (first frame, fixed step,
/// what cannot rewind): docs/rendering-model.md, "Animation and simulation time".
#include <osg/Node>
#include <string>
#include <vector>

#include "core/base/options.h"

namespace specula {

/// The step of the simulation when the graph integrates over time (a
/// Sequence): a 60 Hz display's frame.
constexpr double kSimulationStep = 1.0 / 60.0;

/// Poses `root` at simulation time `seconds` (>= 0). The first pose of a
/// graph runs the viewer's first frame (frame 1 at simulation time 0) and
/// then advances: in steps of kSimulationStep when the graph holds a
/// Sequence, in one traversal otherwise. A later call
/// continues from the time the graph was last posed at. A time before it:
/// one traversal at that time for time-absolute animation; the Sequences
/// restarted and the frames run again from 0 for a stepped graph. NaN and
/// negative times pose at 0; a time above kMaxSimulationTime is refused
/// with an Error.
/// Thread: the one that owns the graph.
void poseSceneAtTime(osg::Node* root, double seconds);

/// The simulation time `root` was last posed at, or -1 when never.
double posedTime(const osg::Node* root);

/// Whether the graph's pose depends on the path through time, not only on
/// the time (it holds a Sequence).
bool integratesOverTime(osg::Node* root);

/// One warning per particle system in the graph ("NODEPATH: ..."): the
/// tracer draws no particles. Where the not-traced list of `specula info`
/// gets its particle entries.
void listUntracedParticleSystems(osg::Node* root, std::vector<std::string>& warnings);

}  // namespace specula
