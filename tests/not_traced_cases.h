#pragma once
// Scenes where what is not traced depends on OSG's state inheritance: a
// parent's state set switched off and a child's on, OVERRIDE, PROTECTED,
// a Geode's state set under a Drawable's. Shared by not_traced_test.cpp
// (what is named) and the GL view's check of the same scenes
// (tests/gui/x_not_traced_gl_test.cpp: named exactly where GL draws differently).
#include <functional>
#include <osg/Node>
#include <string>
#include <vector>

namespace specula::test {

struct InheritanceCase {
    std::string name;
    const char* kind;  // the kind the case is about
    bool named;        // GL applies it to the quad: named at quadPath
    bool glVisible;    // the GL view's coverage shows it (clip planes, polygon modes)
    std::function<osg::ref_ptr<osg::Node>()> make;
};

/// root "root" { "parent" { "child" { geode "quad" { the quad's Geometry } } } },
/// each level's state set filled by the case; the quad spans (-1, -1)-(1, 1) at z = 0, facing +z.
const std::vector<InheritanceCase>& inheritanceCases();
inline const char* kInheritanceQuadPath = "root/parent/child/quad/[Geometry]";

}  // namespace specula::test
