#include "panels/scene_tree_panel.h"

#include <imgui.h>

#include <algorithm>
#include <osg/Geode>
#include <osg/LightSource>

#include "app/gui/widgets.h"
#include "core/scene/graph_checks.h"

namespace specula::gui::scene_tree_panel {

namespace {

/// Children shown per group before "... N more": a terrain with thousands
/// of siblings stays usable (the rest are reachable by picking in the result view).
constexpr unsigned kMaxChildrenShown = 2000;

std::string label(const AppState& app, osg::Node* n, const osg::NodePath& path) {
    std::string s = n->getName().empty() ? std::string("(unnamed)") : n->getName();
    s += "  ";
    s += n->className();
    if (auto* ls = dynamic_cast<osg::LightSource*>(n))
        if (ls->getLight()) s += "  GL_LIGHT" + std::to_string(ls->getLight()->getLightNum());
    auto it = app.subtreeTriangles.find(n);
    if (it != app.subtreeTriangles.end()) s += "  " + formatCount(it->second) + " tris";
    if (n->getNodeMask() == 0) s += "  (hidden)";
    s += notTracedMark(app, path);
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
    bool open = ImGui::TreeNodeEx("node", flags, "%s", label(app, n, path).c_str());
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

/// Rows shown before "... N more": a scene of thousands of paged tiles stays usable.
constexpr size_t kMaxReferencesShown = 500;

ImVec4 statusColour(const std::string& status) {
    if (status == "loaded") return ImVec4(0.55f, 0.85f, 0.55f, 1);
    if (status == "not found") return ImVec4(0.9f, 0.8f, 0.4f, 1);
    return ImVec4(1.0f, 0.45f, 0.4f, 1);  // refused, failed, a removed script
}

void drawReferences(const AppState& app) {
    const LoadReport& r = app.loadReport;
    const size_t refused = std::count_if(r.references.begin(), r.references.end(),
                                         [](const ExternalReference& e) { return e.status != "loaded"; });
    std::string title = "External references (" + std::to_string(r.references.size());
    if (refused) title += ", " + std::to_string(refused) + " not loaded";
    if (!r.scripts.empty()) title += ", " + std::to_string(r.scripts.size()) + " scripts removed";
    title += ")###references";
    // Opened by itself the first time something is kept out, so a refusal is seen.
    if (refused || !r.scripts.empty()) ImGui::SetNextItemOpen(true, ImGuiCond_Once);
    if (!ImGui::CollapsingHeader(title.c_str())) return;
    const std::vector<ReferenceRow> rows = referenceRows(r);
    if (rows.empty()) ImGui::TextDisabled("The file names no other file.");
    ImGui::PushID("references");
    for (size_t i = 0; i < rows.size() && i < kMaxReferencesShown; ++i) {
        const ReferenceRow& row = rows[i];
        ImGui::PushID(static_cast<int>(i));
        ImGui::TextColored(statusColour(row.status), "%s", row.status.c_str());
        ImGui::SameLine();
        ImGui::TextUnformatted(row.heading.c_str());
        ImGui::Indent();
        for (const std::string& d : row.details) ImGui::TextDisabled("%s", d.c_str());
        ImGui::Unindent();
        ImGui::PopID();
    }
    if (rows.size() > kMaxReferencesShown)
        ImGui::TextDisabled("... %zu more (specula info --json lists them all)", rows.size() - kMaxReferencesShown);
    ImGui::PopID();
}

}  // namespace

std::string notTracedMark(const AppState& app, const osg::NodePath& path) {
    if (!app.scene || app.scene->notTraced.empty() || path.empty()) return {};
    const std::string where = nodePathString(path);
    std::string kinds;
    for (const NotTraced& n : app.scene->notTraced)
        if (n.path == where) kinds += (kinds.empty() ? "" : ", ") + n.kind;
    return kinds.empty() ? std::string() : "  [not traced: " + kinds + "]";
}

std::vector<ReferenceRow> referenceRows(const LoadReport& report) {
    std::vector<ReferenceRow> rows;
    for (const ExternalReference& e : report.references) {
        ReferenceRow row;
        row.status = e.status;
        row.heading = e.name + "  (" + e.kind + ")";
        row.details.push_back("resolved: " + (e.resolved.empty() ? std::string("-") : e.resolved));
        if (!e.node.empty()) row.details.push_back("node: " + e.node);
        if (!e.referrer.empty()) row.details.push_back("named by: " + e.referrer);
        if (!e.reason.empty()) row.details.push_back("reason: " + e.reason);
        rows.push_back(std::move(row));
    }
    for (const ScriptCallback& c : report.scripts) {
        ReferenceRow row;
        row.status = "script removed";
        row.heading = (c.script.empty() ? std::string("(unnamed script)") : c.script) + "  (" + c.slot + " callback)";
        row.details.push_back("node: " + c.node);
        rows.push_back(std::move(row));
    }
    return rows;
}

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
    drawReferences(app);
    ImGui::Separator();
    ImGui::BeginChild("tree");
    osg::NodePath path;
    drawNode(app, app.doc->root.get(), path, 0);
    app.revealSelection = false;
    ImGui::EndChild();
    ImGui::End();
}

}  // namespace specula::gui::scene_tree_panel
