#include "panels/inspector_panel.h"

#include <imgui.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/base/image.h"

namespace specula::gui::inspector_panel {

namespace {

const ImVec4 kLit(0.45f, 0.85f, 0.45f, 1.f), kBlocked(0.95f, 0.4f, 0.35f, 1.f), kDim(0.6f, 0.6f, 0.6f, 1.f);

std::string f3(Vec3 v) {
    char b[96];
    std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
    return b;
}
std::string f2(Vec2 v) {
    char b[64];
    std::snprintf(b, sizeof b, "(%.4g, %.4g)", v.x, v.y);
    return b;
}
std::string fnum(float v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

/// A colour swatch followed by its numbers (and its 8-bit bytes when asked).
void colorValue(const char* label, Vec3 c, bool bytes = false) {
    ImGui::PushID(label);
    ImVec4 col(std::fmin(std::fmax(c.x, 0.f), 1.f), std::fmin(std::fmax(c.y, 0.f), 1.f),
               std::fmin(std::fmax(c.z, 0.f), 1.f), 1.f);
    float h = ImGui::GetTextLineHeight();
    ImGui::ColorButton("##swatch", col, ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoDragDrop, ImVec2(h, h));
    ImGui::SameLine();
    if (bytes)
        ImGui::Text("%s %s  bytes %d %d %d", label, f3(c).c_str(), int(toByte(c.x)), int(toByte(c.y)),
                    int(toByte(c.z)));
    else
        ImGui::Text("%s %s", label, f3(c).c_str());
    ImGui::PopID();
}

/// The last named node on the path ("MirrorA.mesh"), else the whole path.
std::string shortName(const ObjectRef& o) {
    for (auto it = o.names.rbegin(); it != o.names.rend(); ++it)
        if (!it->empty() && it->front() != '[') return *it;
    return o.path;
}

void drawHit(const RayNode& n) {
    const HitRecord& h = *n.hit;
    if (ImGui::TreeNodeEx("hit", ImGuiTreeNodeFlags_None, "hit %s", shortName(h.object).c_str())) {
        ImGui::TextWrapped("node path: %s", h.object.path.c_str());
        ImGui::Text("drawable %u  primitive set %u  triangle %u (render triangle %u)", h.object.drawable,
                    h.object.primitiveSet, h.object.primitiveIndex, h.object.triangle);
        ImGui::Text("t %s  point %s", fnum(h.t).c_str(), f3(h.point).c_str());
        ImGui::Text("barycentric %s", f3(Vec3(1.f - h.u - h.v, h.u, h.v)).c_str());
        ImGui::Text("geometric normal %s", f3(h.geometricNormal).c_str());
        ImGui::Text("shading normal   %s  (%s face)", f3(h.shadingNormal).c_str(), h.frontFace ? "front" : "back");
        ImGui::Text("uv %s", f2(h.uv).c_str());
        colorValue("vertex colour", h.vertexColor.xyz());
        ImGui::TreePop();
    }
    const Material& m = h.material;
    if (ImGui::TreeNodeEx("material", ImGuiTreeNodeFlags_None, "material %u%s%s", h.materialIndex,
                          m.isMirror() ? "  mirror" : "", m.refractiveIndex > 0.f ? "  glass" : "")) {
        ImGui::Text("lighting %s  two-sided %s  castShadow %d", m.lighting ? "on" : "off", m.twoSided ? "yes" : "no",
                    m.castShadow ? 1 : 0);
        colorValue("diffuse", m.front.diffuse.xyz());
        colorValue("ambient", m.front.ambient.xyz());
        colorValue("specular", m.front.specular.xyz());
        ImGui::Text("shininess %s", fnum(m.front.shininess).c_str());
        if (m.isMirror()) colorValue("reflectiveColor", m.reflective);
        if (m.refractiveIndex > 0.f) {
            ImGui::Text("refractiveIndex %s", fnum(m.refractiveIndex).c_str());
            colorValue("transmissiveColor", m.transmissive);
        }
        if (m.texture >= 0)
            ImGui::Text("texture %s (%s, %s)", h.textureName.c_str(), h.textureFormat.c_str(), toString(m.texEnv));
        ImGui::TreePop();
    }
}

void drawLights(const RayNode& n, InspectorView& view) {
    const ImGuiTableFlags flags =
        ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollX;
    if (n.lights.empty()) return;
    // A scrolling table takes all the height left in the window unless told
    // otherwise, which pushed the child rays a window's height down: size
    // it to its rows (and the horizontal scroll bar).
    int rows = 0;
    for (const LightRecord& l : n.lights) rows += (l.term.enabled || view.showOffLights) ? 1 : 0;
    const ImGuiStyle& st = ImGui::GetStyle();
    const float rowH = ImGui::GetTextLineHeight() + 2 * st.CellPadding.y;
    const ImVec2 outer(0.f, rowH * float(rows + 1) + st.ScrollbarSize + 4 * st.CellPadding.y);
    if (!ImGui::BeginTable("lights", 8, flags, outer)) return;
    for (const char* c : {"light", "shadow", "att", "spot", "N.L", "ambient", "diffuse", "specular"})
        ImGui::TableSetupColumn(c);
    ImGui::TableHeadersRow();
    for (size_t i = 0; i < n.lights.size(); ++i) {
        const LightRecord& l = n.lights[i];
        const LightTerm& t = l.term;
        if (!t.enabled && !view.showOffLights) continue;
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::PushID(int(i));
        std::string name = std::to_string(t.light) + " " + l.name;
        ImGui::Selectable(name.c_str(), false, ImGuiSelectableFlags_SpanAllColumns);
        bool hovered = ImGui::IsItemHovered();
        if (hovered) {
            view.hoveredRay = n.id;
            view.hoveredLight = int(i);
        }
        ImGui::PopID();
        ImGui::TableNextColumn();
        if (!t.enabled) {
            ImGui::TextColored(kDim, "off");
        } else if (t.shadow == LightTerm::Shadow::Lit) {
            ImGui::TextColored(kLit, "lit");
        } else if (t.shadow == LightTerm::Shadow::Blocked) {
            ImGui::TextColored(kBlocked, "blocked");
        } else {
            ImGui::TextColored(kDim, t.attenuation * t.spot == 0.f ? "outside cone" : "faces away");
        }
        ImGui::TableNextColumn();
        ImGui::Text("%s", fnum(t.attenuation).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%s", fnum(t.spot).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%s", fnum(t.nDotL).c_str());
        for (Vec4 c : {t.ambient, t.diffuse, t.specular}) {
            ImGui::TableNextColumn();
            ImGui::Text("%s", f3(c.xyz()).c_str());
        }
        // What the shadow ray met, as a tooltip over the row.
        if (hovered && t.shadow != LightTerm::Shadow::NotTraced) {
            ImGui::BeginTooltip();
            const ShadowDiagnosis& d = l.diagnosis;
            ImGui::Text("shadow ray from %s dir %s, t up to %s", f3(t.shadowRay.origin).c_str(),
                        f3(t.shadowRay.dir).c_str(), fnum(t.shadowRay.tfar).c_str());
            if (d.blocker)
                ImGui::Text("blocked by %s at t %s", d.blocker->object.path.c_str(), fnum(d.blocker->t).c_str());
            for (const auto& c : d.passedThrough)
                ImGui::Text("%s %s at t %s", c.tints ? "tinted by" : "passed through (castShadow 0)",
                            c.object.path.c_str(), fnum(c.t).c_str());
            if (t.transmission != Vec3(1.f)) ImGui::Text("transmission %s", f3(t.transmission).c_str());
            if (!d.agreesWithTracer) ImGui::TextColored(kBlocked, "the diagnostic walk disagrees with the tracer");
            ImGui::EndTooltip();
        }
    }
    ImGui::EndTable();
    // The blockers also in plain text, so they show without hovering.
    for (const LightRecord& l : n.lights) {
        if (l.diagnosis.blocker)
            ImGui::TextColored(kBlocked, "light %d blocked by %s", l.term.light,
                               l.diagnosis.blocker->object.path.c_str());
        for (const auto& c : l.diagnosis.passedThrough)
            ImGui::TextColored(kDim, "light %d %s %s", l.term.light, c.tints ? "tinted by" : "passed through",
                               c.object.path.c_str());
    }
}

void drawNode(const RayTree& tree, const RayNode& n, InspectorView& view) {
    std::string label = toString(n.kind);
    label += !n.cut.empty() ? "  -> cut (" + n.cut + ")" : n.hit ? "  -> " + shortName(n.hit->object) : "  -> miss";
    ImGui::PushID(n.id);
    bool open = ImGui::TreeNodeEx("ray", ImGuiTreeNodeFlags_DefaultOpen | ImGuiTreeNodeFlags_SpanAvailWidth, "%s",
                                  label.c_str());
    if (ImGui::IsItemHovered()) {
        view.hoveredRay = n.id;
        view.hoveredLight = -1;
    }
    ImGui::SameLine();
    colorValue("=", n.color);
    if (open) {
        ImGui::TextColored(kDim, "from %s dir %s", f3(n.ray.origin).c_str(), f3(n.ray.dir).c_str());
        ImGui::TextColored(kDim, "t in [%s, %s]  depth left %d", fnum(n.ray.tnear).c_str(), fnum(n.ray.tfar).c_str(),
                           n.depthLeft);
        if (n.parent >= 0 || n.weight != Vec3(1.f)) colorValue("weight", n.weight);
        if (!n.cut.empty()) {
            ImGui::TextColored(kDim, "not traced: its path weight fell below --min-weight (%s)",
                               fnum(tree.settings.minWeight).c_str());
        } else if (!n.hit) {
            colorValue("background", n.color);
        } else {
            drawHit(n);
            if (n.local) {
                const LocalTerms& t = *n.local;
                colorValue("emission", t.emission.xyz());
                colorValue("global ambient", t.globalAmbient.xyz());
                drawLights(n, view);
                colorValue("lit (clamped)", t.lit.xyz());
                if (t.textured) {
                    colorValue("texel", t.texel.xyz());
                    ImGui::SameLine();
                    ImGui::Text(" alpha %s  mip level %s  footprint %s", fnum(t.texel.w).c_str(), fnum(t.lod).c_str(),
                                fnum(t.footprint).c_str());
                }
                colorValue("local", t.result);
            }
            for (int c : n.children) drawNode(tree, tree.nodes[size_t(c)], view);
        }
        ImGui::TreePop();
    }
    ImGui::PopID();
}

}  // namespace

void draw(AppState& app, Commands&) {
    const RayTree* tree = app.inspected.get();
    const RayTree* previous = app.inspectedBefore.get();
    InspectorView& view = app.inspectorView;
    view.hoveredRay = -1;
    view.hoveredLight = -1;
    if (!ImGui::Begin("Ray inspector", &app.panels.inspector)) {
        ImGui::End();
        return;
    }
    if (!tree || tree->roots.empty()) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextDisabled("No pixel picked: click a pixel in the result view");
        ImGui::PopTextWrapPos();
        ImGui::End();
        return;
    }
    ImGui::Text("Pixel %d, %d", tree->x, tree->y);
    if (app.picked && app.picked->triangle >= 0 && app.scene && app.graph &&
        size_t(app.picked->triangle) < app.scene->triangleSource.size()) {
        const DrawableLink& d = app.graph->forTriangle(*app.scene, uint32_t(app.picked->triangle));
        if (app.selection.node() != d.nodePath.back()) {
            ImGui::SameLine();
            if (ImGui::SmallButton("Select the object hit")) {
                app.selection.set(d.nodePath);
                app.revealSelection = true;
            }
        }
    }
    ImGui::SameLine();
    ImGui::Checkbox("picks select", &app.pickSelects);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("A click in the result view also selects what it hits (the material panel follows)");
    colorValue("colour", tree->color, true);
    if (previous && previous->x == tree->x && previous->y == tree->y && !previous->roots.empty()) {
        colorValue("before the edit", previous->color, true);
        Vec3 d = tree->color - previous->color;
        ImGui::TextColored(kDim, "change %s", f3(d).c_str());
    }
    const RayCounts& c = tree->counts;
    ImGui::Text("rays: %llu primary, %llu shadow, %llu reflection, %llu refraction; %d of %d bounces",
                (unsigned long long)c.primary, (unsigned long long)c.shadow, (unsigned long long)c.reflection,
                (unsigned long long)c.refraction, tree->generations(), tree->settings.depth);
    if (ImGui::SmallButton("Copy JSON")) ImGui::SetClipboardText(rayTreeJson(*tree).dump(2).c_str());
    ImGui::SameLine();
    ImGui::Checkbox("show lights that are off", &view.showOffLights);
    ImGui::Separator();
    for (size_t k = 0; k < tree->roots.size(); ++k) {
        if (tree->roots.size() > 1) ImGui::TextColored(kDim, "sample %zu of %zu", k + 1, tree->roots.size());
        drawNode(*tree, tree->nodes[size_t(tree->roots[k])], view);
    }
    ImGui::End();
}

}  // namespace specula::gui::inspector_panel
