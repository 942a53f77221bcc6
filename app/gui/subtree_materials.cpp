#include "app/gui/subtree_materials.h"

#include <algorithm>

#include "core/scene/graph_checks.h"
#include "core/scene/photorealism.h"

namespace specula::gui {

std::vector<SubtreeMaterial> subtreeMaterials(const RenderScene& scene, const SceneGraphBinding& graph,
                                              const osg::Node* node) {
    std::vector<SubtreeMaterial> out;
    for (size_t i = 0; i < scene.drawables.size() && i < graph.drawables.size(); ++i) {
        const DrawableRecord& d = scene.drawables[i];
        const osg::NodePath& nodePath = graph.drawables[i].nodePath;
        if (node && std::find(nodePath.begin(), nodePath.end(), node) == nodePath.end()) continue;
        auto it = std::find_if(out.begin(), out.end(), [&](const SubtreeMaterial& m) { return m.index == d.material; });
        if (it == out.end()) {
            SubtreeMaterial m;
            m.index = d.material;
            if (d.material < scene.materials.size()) m.material = scene.materials[d.material];
            out.push_back(m);
            it = out.end() - 1;
        }
        it->drawables.push_back({nodePath, d.pathString(), d.triangleCount});
    }
    return out;
}

std::string photorealismSource(const osg::NodePath& path, const std::string& key) {
    if (path.size() < 2) return "";
    for (size_t i = path.size() - 1; i-- > 0;) {
        PhotorealismFlags f;
        try {
            f = readPhotorealismFlags(*path[i], "", nullptr);
        } catch (const std::exception&) {
            continue;  // a malformed string there: the panel shows its error on that node
        }
        const bool set = key == "reflectiveColor"     ? f.reflectiveColor.has_value()
                         : key == "castShadow"        ? f.castShadow.has_value()
                         : key == "refractiveIndex"   ? f.refractiveIndex.has_value()
                         : key == "transmissiveColor" ? f.transmissiveColor.has_value()
                                                      : false;
        if (set) return nodePathString(osg::NodePath(path.begin(), path.begin() + long(i) + 1));
    }
    return "";
}

}  // namespace specula::gui
