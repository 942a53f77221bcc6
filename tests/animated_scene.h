#pragma once
/// A generated scene whose pose depends on the simulation time, for the
/// animation tests (tests/animate_test.cpp, tests/gui/x_animate_test.cpp).
/// Seen from (0, 0, 10) down -Z, unlit quads over a grey backdrop:
///  - "mover": a red quad on an AnimationPathCallback (LOOP) from (-2, 1.5) at
///    t = 0 to (2, 1.5) at t = 2: centre x = -2 + 2 t;
///  - "sequence": an osg::Sequence, 0.5 s a frame, LOOP: green "seq0" at
///    x in [-2.5, -1.5] for t in [0, 0.5], blue "seq1" at x in [1.5, 2.5]
///    for (0.5, 1.0], then green again (stepped at 60 Hz as the viewer draws);
///    seq1 holds a second blue quad above it (y in [0.6, 0.9]), so 4 triangles to seq0's 2;
///  - "switch": an osg::Switch an update callback sets by the simulation
///    time: yellow "sw0" for t < 0.5, cyan "sw1" after.
#include <osg/Group>
#include <osg/ref_ptr>
#include <string>

#include "core/render/settings.h"

namespace specula::test {

/// withSwitch false leaves the callback-driven Switch out (a file cannot
/// hold its C++ callback), for scenes written to disk: tests/animated.osgt
/// (the Python tests' scene) is that, as osgDB::writeNodeFile writes it.
osg::ref_ptr<osg::Group> makeAnimatedScene(bool withSwitch = true);
/// The camera and size the scene is meant to be seen with.
RenderSettings animatedSceneSettings(double time);
/// The centre x of the mover at time t (the path, evaluated by hand).
double moverX(double t);
/// The pixel (column) of world x on row y = `worldY` for animatedSceneSettings (fovy 30, eye at z 10).
int pixelColumn(const RenderSettings& s, double worldX);
int pixelRow(const RenderSettings& s, double worldY);

}  // namespace specula::test
