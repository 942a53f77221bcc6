#include "app/gui/app_state.h"

#include <algorithm>

#include "core/render/preset.h"

namespace specula::gui {

osg::NodePath Selection::nodePath() const {
    osg::NodePath p;
    for (const auto& n : path) p.push_back(n.get());
    return p;
}

bool Selection::contains(const osg::Node* n) const {
    return std::any_of(path.begin(), path.end(), [&](const osg::ref_ptr<osg::Node>& p) { return p.get() == n; });
}

void Selection::set(const osg::NodePath& p) {
    path.clear();
    for (osg::Node* n : p) path.emplace_back(n);
}

bool sameSettings(const RenderSettings& a, const RenderSettings& b) {
    // presetJson writes every setting, so a setting added to RenderSettings
    // (and to its preset form) is compared here without touching this file.
    nlohmann::json ja = presetJson(a), jb = presetJson(b);
    ja.erase("camera");
    jb.erase("camera");
    ja.erase("description");
    jb.erase("description");
    return ja == jb;
}

bool AppState::aovCurrent() const {
    return aov.buffers && scene && aov.scene == scene && sameSettings(aov.settings, live);
}

}  // namespace specula::gui
