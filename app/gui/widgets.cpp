#include "app/gui/widgets.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace specula::gui {

bool colorEdit(const char* label, osg::Vec4& c) {
    float v[4] = {c.r(), c.g(), c.b(), c.a()};
    if (!ImGui::ColorEdit4(label, v, ImGuiColorEditFlags_Float)) return false;
    c.set(v[0], v[1], v[2], v[3]);
    return true;
}

bool dragVec3(const char* label, osg::Vec3& p, float speed) {
    float v[3] = {p.x(), p.y(), p.z()};
    if (!ImGui::DragFloat3(label, v, speed)) return false;
    p.set(v[0], v[1], v[2]);
    return true;
}

bool dragVec4(const char* label, osg::Vec4& p, float speed) {
    float v[4] = {p.x(), p.y(), p.z(), p.w()};
    if (!ImGui::DragFloat4(label, v, speed)) return false;
    p.set(v[0], v[1], v[2], v[3]);
    return true;
}

void pushItemWidthForLabel(const char* widestLabel, bool withHelpMarker) {
    const ImGuiStyle& st = ImGui::GetStyle();
    float label = ImGui::CalcTextSize(widestLabel).x + st.ItemInnerSpacing.x;
    if (withHelpMarker) label += ImGui::CalcTextSize("(?)").x + st.ItemSpacing.x;
    ImGui::PushItemWidth(std::max(60.f, ImGui::GetContentRegionAvail().x - label - 2.f));
}

void sameLineIfFits(float width) {
    const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
    if (ImGui::GetItemRectMax().x + ImGui::GetStyle().ItemSpacing.x + width <= right) ImGui::SameLine();
}

float buttonWidth(const char* label) {
    return ImGui::CalcTextSize(label, nullptr, true).x + 2 * ImGui::GetStyle().FramePadding.x;
}

void helpMarker(const char* text) {
    ImGui::SameLine();
    ImGui::TextDisabled("(?)");
    if (ImGui::IsItemHovered()) {
        ImGui::BeginTooltip();
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.f);
        ImGui::TextUnformatted(text);
        ImGui::PopTextWrapPos();
        ImGui::EndTooltip();
    }
}

std::string formatSeconds(double s) {
    char b[32];
    if (s < 1.0)
        std::snprintf(b, sizeof b, "%.1f ms", s * 1e3);
    else
        std::snprintf(b, sizeof b, "%.2f s", s);
    return b;
}

std::string formatCount(unsigned long long n) {
    char b[32];
    if (n >= 10000000ull)
        std::snprintf(b, sizeof b, "%.1fM", double(n) / 1e6);
    else if (n >= 10000ull)
        std::snprintf(b, sizeof b, "%.0fk", double(n) / 1e3);
    else
        std::snprintf(b, sizeof b, "%llu", n);
    return b;
}

std::string baseName(const std::string& path) {
    size_t s = path.find_last_of('/');
    return s == std::string::npos ? path : path.substr(s + 1);
}

}  // namespace specula::gui
