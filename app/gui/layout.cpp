#include "app/gui/layout.h"

#include <imgui_internal.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace specula::gui {

LayoutRect tileFor(const std::string& n, ImVec2 d, float top) {
    // Tree, material and inspector on the left; GL view and result in the
    // middle with timings and log below; lights and settings on the right.
    const float h = d.y - top;
    const float left = std::floor(d.x * 0.22f), right = std::floor(d.x * 0.25f);
    const float mid = d.x - left - right;
    const float viewH = std::floor(h * 0.36f), bottom = h - 2 * viewH;
    const float timingsW = std::floor(mid * 0.55f);
    if (n == "Scene") return {0, top, left, std::floor(h * 0.34f)};
    if (n == "Material") return {0, top + std::floor(h * 0.34f), left, std::floor(h * 0.67f) - std::floor(h * 0.34f)};
    if (n == "Ray inspector") return {0, top + std::floor(h * 0.67f), left, h - std::floor(h * 0.67f)};
    if (n == "GL View") return {left, top, mid, viewH};
    if (n == "Result") return {left, top + viewH, mid, viewH};
    if (n == "Timings") return {left, top + 2 * viewH, timingsW, bottom};
    if (n == "Log") return {left + timingsW, top + 2 * viewH, mid - timingsW, bottom};
    if (n == "Lights") return {left + mid, top, right, std::floor(h * 0.3f)};
    if (n == "Transform")
        return {left + mid, top + std::floor(h * 0.3f), right, std::floor(h * 0.5f) - std::floor(h * 0.3f)};
    if (n == "Render Settings") return {left + mid, top + std::floor(h * 0.5f), right, h - std::floor(h * 0.5f)};
    if (n == "Trade-off") return {left, top + viewH, mid, h - viewH};  // over the result and the timings
    // Anything else (help, demo): centred, half the viewport.
    return {std::floor(d.x * 0.25f), top + std::floor(h * 0.25f), std::floor(d.x * 0.5f), std::floor(h * 0.5f)};
}

namespace {

float menuHeight() {
    return ImGui::GetFrameHeight();
}

bool near(float a, float b) {
    return std::fabs(a - b) < 0.5f;
}

/// A panel's window: by its title, or by its "###id" when the title changes (the log's error count).
ImGuiWindow* windowNamed(const std::string& name) {
    if (ImGuiWindow* w = ImGui::FindWindowByName(name.c_str())) return w;
    return ImGui::FindWindowByName(("###" + name).c_str());
}

}  // namespace

void Layout::install() {
    ImGuiSettingsHandler h;
    h.TypeName = "SpeculaLayout";
    h.TypeHash = ImHashStr("SpeculaLayout");
    h.ReadOpenFn = readOpen;
    h.ReadLineFn = readLine;
    h.WriteAllFn = writeAll;
    h.UserData = this;
    ImGui::GetCurrentContext()->SettingsHandlers.push_back(h);
}

void* Layout::readOpen(ImGuiContext*, ImGuiSettingsHandler* h, const char* name) {
    return std::strcmp(name, "Placed") == 0 ? h->UserData : nullptr;
}

void Layout::readLine(ImGuiContext*, ImGuiSettingsHandler*, void* entry, const char* line) {
    // "NAME=1": the user placed that window; its [Window] entry holds where.
    auto* self = static_cast<Layout*>(entry);
    const char* eq = std::strrchr(line, '=');
    if (!eq || eq == line) return;
    self->m_windows[std::string(line, eq)].user = std::atoi(eq + 1) != 0;
}

void Layout::writeAll(ImGuiContext*, ImGuiSettingsHandler* h, ImGuiTextBuffer* out) {
    auto* self = static_cast<Layout*>(h->UserData);
    out->appendf("[%s][Placed]\n", h->TypeName);
    for (const auto& [name, e] : self->m_windows)
        if (e.user) out->appendf("%s=1\n", name.c_str());
    out->append("\n");
}

void Layout::before(const char* window) {
    Entry& e = m_windows[window];
    m_drawn.push_back(window);
    if (e.user) return;
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    if (e.tiledFor.x == d.x && e.tiledFor.y == d.y) return;
    e.tile = tileFor(window, d, menuHeight());
    e.tiledFor = d;
    ImGui::SetNextWindowPos(ImVec2(e.tile.x, e.tile.y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(e.tile.w, e.tile.h), ImGuiCond_Always);
}

void Layout::after() {
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    const float top = menuHeight();
    for (const std::string& name : m_drawn) {
        ImGuiWindow* w = windowNamed(name);
        if (!w || !w->WasActive) continue;
        Entry& e = m_windows[name];
        if (!e.user && e.tiledFor.x > 0 &&
            !(near(w->Pos.x, e.tile.x) && near(w->Pos.y, e.tile.y) && near(w->SizeFull.x, e.tile.w) &&
              near(w->SizeFull.y, e.tile.h))) {
            e.user = true;  // moved or resized by the user: it keeps its place from now on
            ImGui::MarkIniSettingsDirty();
        }
        // Kept reachable: the whole window (so its title bar) inside the viewport.
        ImVec2 size = w->SizeFull;
        size.x = std::min(size.x, d.x);
        size.y = std::min(size.y, std::max(d.y - top, 1.f));
        ImVec2 pos = w->Pos;
        pos.x = std::clamp(pos.x, 0.f, std::max(d.x - size.x, 0.f));
        pos.y = std::clamp(pos.y, top, std::max(d.y - (w->Collapsed ? w->TitleBarHeight() : size.y), top));
        if (size.x != w->SizeFull.x || size.y != w->SizeFull.y) ImGui::SetWindowSize(w, size, ImGuiCond_Always);
        if (pos.x != w->Pos.x || pos.y != w->Pos.y) ImGui::SetWindowPos(w, pos, ImGuiCond_Always);
    }
    m_drawn.clear();
}

void Layout::reset() {
    for (auto& [name, e] : m_windows) e = Entry{};
    ImGui::MarkIniSettingsDirty();
}

bool Layout::userPlaced(const std::string& window) const {
    auto it = m_windows.find(window);
    return it != m_windows.end() && it->second.user;
}

namespace {
std::map<std::string, ControlRect> g_controls;
std::map<std::string, std::string> g_texts;
std::vector<TipRect> g_tips;
std::string g_shownTip;
}  // namespace

void settingTip(const char* text) {
    g_tips.push_back({ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), text});
    if (ImGui::IsItemHovered()) {
        ImGui::SetTooltip("%s", text);
        g_shownTip = text;
    }
}

void noteAction() {
    g_tips.push_back({ImGui::GetItemRectMin(), ImGui::GetItemRectMax(), ""});
}

const std::vector<TipRect>& notedTips() {
    return g_tips;
}

const std::string& shownTip() {
    return g_shownTip;
}

void noteControl(const char* name) {
    ImGuiWindow* w = ImGui::GetCurrentWindow();
    ControlRect r;
    r.window = w->RootWindow ? w->RootWindow->Name : w->Name;
    r.min = ImGui::GetItemRectMin();
    r.max = ImGui::GetItemRectMax();
    r.clipMin = w->InnerClipRect.Min;
    r.clipMax = w->InnerClipRect.Max;
    g_controls[name] = r;
}

const std::map<std::string, ControlRect>& notedControls() {
    return g_controls;
}
void noteText(const std::string& key, const std::string& text) {
    g_texts[key] = text;
}

const std::map<std::string, std::string>& notedTexts() {
    return g_texts;
}

void clearNotedControls() {
    g_controls.clear();
    g_texts.clear();
    g_tips.clear();
    g_shownTip.clear();
}

}  // namespace specula::gui
