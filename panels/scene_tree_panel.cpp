#include "panels/scene_tree_panel.h"

#include <imgui.h>

#include <osg/Geode>
#include <osg/LightSource>

#include "app/gui/widgets.h"

namespace specula::gui::scene_tree_panel {

namespace {

/// Children shown per group before "... N more": a terrain with thousands
/// of siblings stays usable (the rest are reachable by picking in the result view).
constexpr unsigned kMaxChildrenShown = 2000;

std::string label(const AppState& app, osg::Node* n) {
    std::string s = n->getName().empty() ? std::string("(unnamed)") : n->getName();
    s += "  ";
    s += n->className();
    if (auto* ls = dynamic_cast<osg::LightSource*>(n))
        if (ls->getLight()) s += "  GL_LIGHT" + std::to_string(ls->getLight()->getLightNum());
    auto it = app.subtreeTriangles.find(n);
    if (it != app.subtreeTriangles.end()) s += "  " + formatCount(it->second) + " tris";
    if (n->getNodeMask() == 0) s += "  (hidden)";
    return s;
}

void drawNode(AppState& app, osg::Node* n, osg::NodePath& path, int depth) {
    path.push_back(n);
    osg::Group* g = n->asGroup();
    bool leaf = !g || g->getNumChildren() == 0;
    ImGuiTreeNodeFlags flags =
        ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_OpenOnDoubleClick | ImGuiTreeNodeFlags_SpanAvailWidth;
    if (leaf) flags |= ImGuiTreeNodeFlags_Leaf | ImGuiTreeNodeFlags_NoTreePushOnOpen;
    bool selected = app.selection.node() == n && app.selection.path.size() == path.size();
    if (selected) flags |= ImGuiTreeNodeFlags_Selected;
    if (depth == 0) ImGui::SetNextItemOpen(true, ImGuiCond_FirstUseEver);
    // Picking in the result view opens the way to what was picked.
    if (app.revealSelection && !selected && app.selection.contains(n)) ImGui::SetNextItemOpen(true);
    ImGui::PushID(n);
    bool open = ImGui::TreeNodeEx("node", flags, "%s", label(app, n).c_str());
    if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) app.selection.set(path);
    if (selected && app.revealSelection) {
        ImGui::SetScrollHereY(0.5f);
        app.revealSelection = false;
    }
    if (open && !leaf) {
        unsigned shown = std::min(g->getNumChildren(), kMaxChildrenShown);
        for (unsigned i = 0; i < shown; ++i) drawNode(app, g->getChild(i), path, depth + 1);
        if (g->getNumChildren() > shown) ImGui::TextDisabled("... %u more children", g->getNumChildren() - shown);
        ImGui::TreePop();
    }
    ImGui::PopID();
    path.pop_back();
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Scene", &app.panels.sceneTree)) {
        ImGui::End();
        return;
    }
    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::TextWrapped("File > Open loads a scene (.osgt, .osg, .osgb, .ive, .iv, .obj, ...).");
        ImGui::End();
        return;
    }
    const RenderScene& s = *app.scene;
    ImGui::Text("%s%s", baseName(app.doc->path).c_str(), app.doc->dirty ? "  (edited)" : "");
    ImGui::TextDisabled("%zu nodes, %zu drawables, %s triangles, %zu lights, %zu textures", s.nodeCount,
                        s.drawables.size(), formatCount(s.triangleCount()).c_str(), s.lights.size(), s.textures.size());
    if (!app.selection.empty()) {
        ImGui::SameLine();
        if (ImGui::SmallButton("Clear selection")) app.selection.clear();
    }
    ImGui::Separator();
    ImGui::BeginChild("tree");
    osg::NodePath path;
    drawNode(app, app.doc->root.get(), path, 0);
    app.revealSelection = false;
    ImGui::EndChild();
    ImGui::End();
}

}  // namespace specula::gui::scene_tree_panel
