#include "panels/light_panel.h"

#include <imgui.h>

#include <algorithm>

#include "app/gui/layout.h"
#include "app/gui/scene_edits.h"
#include "app/gui/widgets.h"
#include "core/scene/extract.h"

namespace specula::gui::light_panel {

namespace {

const Light* extracted(const AppState& app, const LightNode& n) {
    for (const Light& l : app.scene->lights)
        if (!l.headlight && l.name == n.pathString) return &l;
    return nullptr;
}

/// Draws one light's widgets; returns true when the light was edited.
bool drawLight(AppState& app, Commands& cmd, const LightNode& node) {
    osg::Light* l = node.source->getLight();
    if (!l) {
        ImGui::TextDisabled("%s: LightSource without a light", node.pathString.c_str());
        return false;
    }
    const int num = l->getLightNum();
    bool changed = false;
    bool on = lightEnabledAtRoot(app.doc->root.get(), num);
    const Light* ex = extracted(app, node);
    std::string title = "GL_LIGHT" + std::to_string(num) + "  " +
                        (node.source->getName().empty() ? node.pathString : node.source->getName());
    ImGui::PushID(node.source.get());
    if (ImGui::Checkbox("##on", &on)) {
        setLightEnabledAtRoot(app.doc->root.get(), num, on);
        changed = true;
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("GL_LIGHT%d at the root: ON, or OFF|OVERRIDE", num);
    ImGui::SameLine();
    bool open = ImGui::CollapsingHeader(title.c_str(), ImGuiTreeNodeFlags_AllowItemOverlap);
    if (open) {
        ImGui::Indent();
        ImGui::TextDisabled("%s", node.pathString.c_str());
        if (ex) {
            if (ex->directional)
                ImGui::TextDisabled("world: directional, towards (%.3g, %.3g, %.3g)", ex->direction.x, ex->direction.y,
                                    ex->direction.z);
            else
                ImGui::TextDisabled("world: at (%.3g, %.3g, %.3g)%s", ex->position.x, ex->position.y, ex->position.z,
                                    ex->isSpot() ? ", spot" : "");
        } else {
            ImGui::TextDisabled("not in the traced scene (disabled, hidden or a duplicate number)");
        }
        osg::Vec4 pos = l->getPosition();
        bool directional = pos.w() == 0.f;
        if (dragVec4("position (local)", pos)) {
            l->setPosition(pos);
            changed = true;
        }
        if (ImGui::Checkbox("directional (w = 0)", &directional)) {
            pos.w() = directional ? 0.f : 1.f;
            l->setPosition(pos);
            changed = true;
        }
        osg::Vec4 c = l->getAmbient();
        if (colorEdit("ambient", c)) l->setAmbient(c), changed = true;
        c = l->getDiffuse();
        if (colorEdit("diffuse", c)) l->setDiffuse(c), changed = true;
        c = l->getSpecular();
        if (colorEdit("specular", c)) l->setSpecular(c), changed = true;

        bool spot = l->getSpotCutoff() != 180.f;
        if (ImGui::Checkbox("spot", &spot)) {
            l->setSpotCutoff(spot ? 45.f : 180.f);
            changed = true;
        }
        if (spot) {
            float cutoff = l->getSpotCutoff();
            if (ImGui::SliderFloat("cutoff (deg)", &cutoff, 0.f, 90.f)) l->setSpotCutoff(cutoff), changed = true;
            float exponent = l->getSpotExponent();
            if (ImGui::SliderFloat("exponent", &exponent, 0.f, 128.f)) l->setSpotExponent(exponent), changed = true;
            osg::Vec3 dir = l->getDirection();
            if (dragVec3("direction (local)", dir)) l->setDirection(dir), changed = true;
        }
        float k[3] = {l->getConstantAttenuation(), l->getLinearAttenuation(), l->getQuadraticAttenuation()};
        if (ImGui::DragFloat3("attenuation c/l/q", k, 0.005f, 0.f, 100.f)) {
            l->setConstantAttenuation(std::max(k[0], 0.f));
            l->setLinearAttenuation(std::max(k[1], 0.f));
            l->setQuadraticAttenuation(std::max(k[2], 0.f));
            changed = true;
        }
        ImGui::TextDisabled("reference frame: %s", lightSourceIsRelative(*node.source) ? "relative" : "absolute");
        if (ImGui::SmallButton("Select")) app.selection.set(node.path);
        ImGui::SameLine();
        if (ImGui::SmallButton("Remove")) cmd.removeLight(node.source.get());
        ImGui::Unindent();
    }
    ImGui::PopID();
    return changed;
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Lights", &app.panels.lights)) {
        ImGui::End();
        return;
    }
    ImGui::Checkbox("Headlight", &app.edit.headlight);
    helpMarker(
        "OSG's default light: GL_LIGHT0 at (0,0,1,0) in eye space, used when the scene has no light 0. "
        "A render setting (--no-headlight).");
    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::End();
        return;
    }
    std::vector<LightNode> lights = findLights(app.doc->root.get());
    bool headlightUsed = false;
    for (const Light& l : app.scene->lights) headlightUsed |= l.headlight;
    ImGui::SameLine();
    ImGui::TextDisabled(headlightUsed ? "(in use)" : "(not used)");
    if (ImGui::Button("Add light")) cmd.addLight();
    noteControl("Add light");
    ImGui::SameLine();
    ImGui::TextDisabled("%zu LightSource nodes", lights.size());
    ImGui::Separator();
    if (lights.empty()) ImGui::TextDisabled("The scene has no LightSource.");
    bool changed = false;
    pushItemWidthForLabel("attenuation c/l/q");
    for (const LightNode& n : lights) changed |= drawLight(app, cmd, n);
    ImGui::PopItemWidth();
    if (changed) cmd.sceneEdited(EditScope::Shading, "light");
    ImGui::End();
}

}  // namespace specula::gui::light_panel
