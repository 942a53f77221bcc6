#include "panels/material_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "app/gui/layout.h"
#include "app/gui/scene_edits.h"
#include "app/gui/subtree_materials.h"
#include "app/gui/widgets.h"
#include "core/scene/photorealism.h"

namespace specula::gui::material_panel {

namespace {

const char* kColorModes[] = {"OFF", "AMBIENT", "DIFFUSE", "SPECULAR", "EMISSION", "AMBIENT_AND_DIFFUSE"};
const osg::Material::ColorMode kColorModeValues[] = {osg::Material::OFF,      osg::Material::AMBIENT,
                                                     osg::Material::DIFFUSE,  osg::Material::SPECULAR,
                                                     osg::Material::EMISSION, osg::Material::AMBIENT_AND_DIFFUSE};

std::string nodeName(const osg::Node* n) {
    return n->getName().empty() ? std::string("(unnamed ") + n->className() + ")" : n->getName();
}

std::string rgb(Vec3 c) {
    char b[96];
    std::snprintf(b, sizeof b, "%g %g %g", c.x, c.y, c.z);
    return b;
}

/// Which faces the colour widgets edit (front values are shown).
int g_face = 0;  // 0 front and back, 1 front, 2 back

bool drawMaterial(osg::Material& m) {
    static const char* faces[] = {"front and back", "front", "back"};
    ImGui::Combo("faces", &g_face, faces, 3);
    osg::Material::Face face = g_face == 0   ? osg::Material::FRONT_AND_BACK
                               : g_face == 1 ? osg::Material::FRONT
                                             : osg::Material::BACK;
    osg::Material::Face shown = g_face == 2 ? osg::Material::BACK : osg::Material::FRONT;
    bool changed = false;
    osg::Vec4 c = m.getAmbient(shown);
    if (colorEdit("ambient", c)) m.setAmbient(face, c), changed = true;
    c = m.getDiffuse(shown);
    if (colorEdit("diffuse", c)) m.setDiffuse(face, c), changed = true;
    c = m.getSpecular(shown);
    if (colorEdit("specular", c)) m.setSpecular(face, c), changed = true;
    c = m.getEmission(shown);
    if (colorEdit("emission", c)) m.setEmission(face, c), changed = true;
    float shininess = m.getShininess(shown);
    if (ImGui::SliderFloat("shininess", &shininess, 0.f, 128.f)) m.setShininess(face, shininess), changed = true;
    int mode = 0;
    for (int i = 0; i < 6; ++i)
        if (kColorModeValues[i] == m.getColorMode()) mode = i;
    if (ImGui::Combo("colour mode", &mode, kColorModes, 6)) {
        m.setColorMode(kColorModeValues[mode]);
        changed = true;
    }
    helpMarker("Which material component the geometry's colour array replaces (glColorMaterial).");
    return changed;
}

/// A key set above the selected node: in effect here, with the node path
/// of the node that set it (the nearest one on the path).
void inheritedLine(const char* key, const std::string& value, const osg::NodePath& path) {
    const std::string from = photorealismSource(path, key);
    const std::string text = "set: " + value + " (inherited from " + (from.empty() ? "?" : from) + ")";
    ImGui::PushTextWrapPos(0.f);
    ImGui::TextColored(ImVec4(0.55f, 0.8f, 1.f, 1.f), "%s", text.c_str());
    ImGui::PopTextWrapPos();
    noteText(std::string("Material.") + key, text);
}

/// A colour-valued Photorealism key on `node`: a checkbox for "set here",
/// the colour when set, and what is inherited otherwise.
bool drawColorKey(osg::Node& node, const osg::NodePath& path, const char* key, const char* label,
                  const std::optional<Vec3>& own, const std::optional<Vec3>& effective, Vec3 initial) {
    bool changed = false;
    bool set = own.has_value();
    ImGui::PushID(key);
    if (ImGui::Checkbox(label, &set)) {
        if (set)
            setPhotorealismValue(node, key, rgb(effective.value_or(initial)));
        else
            removePhotorealismValue(node, key);
        changed = true;
    }
    if (set && own) {
        float v[3] = {own->x, own->y, own->z};
        if (ImGui::ColorEdit3("##value", v, ImGuiColorEditFlags_Float)) {
            for (float& x : v) x = std::max(x, 0.f);
            setPhotorealismValue(node, key, rgb({v[0], v[1], v[2]}));
            changed = true;
        }
    } else if (effective) {
        inheritedLine(key, rgb(*effective), path);
    }
    ImGui::PopID();
    return changed;
}

bool drawPhotorealism(AppState& app, osg::Node& node, const osg::NodePath& path) {
    std::vector<std::string> warnings;
    PhotorealismFlags own, effective;
    try {
        own = readPhotorealismFlags(node, nodeName(&node), &warnings);
        effective = effectivePhotorealismFlags(path, nodeName(&node), &warnings);
    } catch (const std::exception& e) {
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", e.what());
        return false;
    }
    bool changed = false;
    changed |= drawColorKey(node, path, "reflectiveColor", "mirror (reflectiveColor)", own.reflectiveColor,
                            effective.reflectiveColor, Vec3(0.8f));

    int cast = own.castShadow ? (*own.castShadow ? 1 : 2) : 0;
    const char* castNames[] = {"inherit", "1 (casts)", "0 (shadow rays pass)"};
    if (ImGui::Combo("castShadow", &cast, castNames, 3)) {
        if (cast == 0)
            removePhotorealismValue(node, "castShadow");
        else
            setPhotorealismValue(node, "castShadow", cast == 1 ? "1" : "0");
        changed = true;
    }
    if (!own.castShadow) {
        if (effective.castShadow) {
            inheritedLine("castShadow", *effective.castShadow ? "1" : "0", path);
        } else {
            ImGui::SameLine();
            ImGui::TextDisabled("in effect: 1 (the default)");
        }
    }

    bool refr = own.refractiveIndex.has_value();
    if (ImGui::Checkbox("dielectric (refractiveIndex)", &refr)) {
        if (refr)
            setPhotorealismValue(node, "refractiveIndex", "1.5");
        else
            removePhotorealismValue(node, "refractiveIndex");
        changed = true;
    }
    if (refr && own.refractiveIndex) {
        float n = *own.refractiveIndex;
        if (ImGui::SliderFloat("index", &n, 1.0f, 3.0f)) {
            char b[32];
            std::snprintf(b, sizeof b, "%g", std::min(std::max(n, 0.01f), 10.f));
            setPhotorealismValue(node, "refractiveIndex", b);
            changed = true;
        }
    } else if (effective.refractiveIndex) {
        char b[32];
        std::snprintf(b, sizeof b, "%g", double(*effective.refractiveIndex));
        inheritedLine("refractiveIndex", b, path);
    }
    changed |= drawColorKey(node, path, "transmissiveColor", "transmissiveColor", own.transmissiveColor,
                            effective.transmissiveColor, Vec3(1.f));
    for (const auto& w : warnings) ImGui::TextDisabled("%s", w.c_str());
    return changed;
}

ImVec4 swatch(const Vec4& c) {
    return ImVec4(c.x, c.y, c.z, 1.f);
}

/// The materials under `node` (everything when null): one row per render
/// material with the drawables that use it; clicking a drawable selects it.
void drawSubtreeMaterials(AppState& app, const osg::Node* node) {
    if (!app.graph) return;
    const std::vector<SubtreeMaterial> list = subtreeMaterials(*app.scene, *app.graph, node);
    ImGui::TextDisabled("%zu material%s under %s", list.size(), list.size() == 1 ? "" : "s",
                        node ? "this node" : "the scene");
    noteText("Material.subtree", std::to_string(list.size()));
    osg::NodePath pick;
    int row = 0;
    for (const SubtreeMaterial& m : list) {
        ImGui::PushID(int(m.index));
        ImGui::ColorButton("##diffuse", swatch(m.material.front.diffuse), ImGuiColorEditFlags_NoTooltip);
        ImGui::SameLine();
        std::string what = "material " + std::to_string(m.index);
        if (m.material.isMirror()) what += ", mirror " + rgb(m.material.reflective);
        if (m.material.refractiveIndex > 0) {
            char b[48];
            std::snprintf(b, sizeof b, ", glass n=%g", double(m.material.refractiveIndex));
            what += b;
        }
        if (m.material.texture >= 0) what += ", textured";
        ImGui::TextUnformatted(what.c_str());
        constexpr size_t kShown = 12;  // per material; a mesh of thousands of parts stays readable
        for (size_t k = 0; k < m.drawables.size(); ++k) {
            const SubtreeDrawable& d = m.drawables[k];
            ImGui::Indent();
            if (k == kShown) {
                ImGui::TextDisabled("... and %zu more", m.drawables.size() - kShown);
                ImGui::Unindent();
                break;
            }
            const std::string label =
                d.pathText + "  (" + formatCount(d.triangles) + " triangles)##" + std::to_string(row);
            if (ImGui::Selectable(label.c_str(), false)) pick = d.path;
            noteControl(("subtree material " + std::to_string(row)).c_str());
            noteText("Material.subtree " + std::to_string(row), d.pathText);
            ++row;
            ImGui::Unindent();
        }
        ImGui::PopID();
    }
    if (!pick.empty()) {
        app.selection.set(pick);
        app.revealSelection = true;
    }
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Material", &app.panels.material)) {
        ImGui::End();
        return;
    }
    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::End();
        return;
    }
    if (app.selection.empty()) {
        ImGui::TextWrapped("Pick a drawable below, select a node in the Scene panel, or click the result view.");
        drawSubtreeMaterials(app, nullptr);
        ImGui::End();
        return;
    }
    osg::NodePath path = app.selection.nodePath();
    osg::Node* node = path.back();
    ImGui::Text("%s  %s", nodeName(node).c_str(), node->className());
    // A group (a Transform, a Geode): the materials of what is under it, to pick from.
    if (node->asGroup() && ImGui::CollapsingHeader("Materials under this node", ImGuiTreeNodeFlags_DefaultOpen))
        drawSubtreeMaterials(app, node);
    bool changed = false;
    pushItemWidthForLabel("transmissiveColor");

    MaterialSlot slot = effectiveMaterial(path);
    if (ImGui::CollapsingHeader("osg::Material", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (!slot.material) {
            ImGui::TextDisabled("GL's default material is in effect (no osg::Material on the path)");
            if (ImGui::Button("Add a material here")) {
                addMaterial(path);
                changed = true;
            }
        } else {
            if (slot.owner != node) {
                ImGui::TextDisabled("inherited from %s%s: edits apply to everything under it",
                                    nodeName(slot.owner).c_str(), slot.overridden ? " (OVERRIDE)" : "");
                if (ImGui::SmallButton("Give this node its own material")) {
                    addMaterial(path);
                    changed = true;
                }
            } else {
                ImGui::TextDisabled("on this node's StateSet");
            }
            if (slot.material->referenceCount() > 1)
                ImGui::TextDisabled("shared: %d references to this material", slot.material->referenceCount());
            changed |= drawMaterial(*slot.material);
        }
    }
    const bool materialChanged = changed;
    if (ImGui::CollapsingHeader("Photorealism", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::TextDisabled("strings \"Photorealism: Material.<key> <values>\" on this node");
        changed |= drawPhotorealism(app, *node, path);
    }
    ImGui::PopItemWidth();
    if (changed) cmd.sceneEdited(EditScope::Shading, materialChanged ? "material" : "Photorealism");
    ImGui::End();
}

}  // namespace specula::gui::material_panel
