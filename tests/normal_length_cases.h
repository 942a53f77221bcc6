#pragma once
// Scenes where GL lights with a normal of another length than 1: GL_NORMALIZE
// and GL_RESCALE_NORMAL are off by default, so a scaled transform, or a file's
// non-unit or zero normals (OSG's PLY reader gives a point cloud zero normals),
// scale the diffuse and specular terms (docs/rendering-model.md, "Normal
// lengths"). Shared by normal_lengths_test.cpp (the analytic values) and the
// GL view's check of the same scenes (tests/gui/x_normal_lengths_gl_test.cpp).
#include <functional>
#include <osg/Node>
#include <string>
#include <vector>

namespace specula::test {

struct NormalLengthCase {
    std::string name;
    /// The length GL lights the quad's centre with: its diffuse term is that
    /// times the unit normal's (ambient 0, so the pixel is 0.8 * length, clamped).
    double length;
    bool scaled;  // SceneFeatures::scaledNormals
    std::function<osg::ref_ptr<osg::Node>()> make;
};

/// A white quad (or a grid of points) spanning (-1, -1)-(1, 1) at z = 0 facing
/// +z, diffuse 1, ambient 0, lit by the headlight from a camera at (0, 0, 4)
/// looking down -z (normalLengthCamera).
const std::vector<NormalLengthCase>& normalLengthCases();

}  // namespace specula::test
