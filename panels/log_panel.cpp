#include "panels/log_panel.h"

#include <imgui.h>

namespace specula::gui::log_panel {

namespace {

struct Filter {
    bool info = true, warning = true, error = true;
    size_t lastCount = 0;
};
Filter g_filter;

ImVec4 colorOf(LogLevel l) {
    switch (l) {
        case LogLevel::Error:
            return ImVec4(1.f, 0.45f, 0.45f, 1.f);
        case LogLevel::Warning:
            return ImVec4(1.f, 0.85f, 0.4f, 1.f);
        case LogLevel::Info:
            break;
    }
    return ImGui::GetStyleColorVec4(ImGuiCol_Text);
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    std::string title = app.log.errorCount() ? "Log (" + std::to_string(app.log.errorCount()) + " errors)###Log"
                                             : std::string("Log###Log");
    if (!ImGui::Begin(title.c_str(), &app.panels.log)) {
        ImGui::End();
        return;
    }
    ImGui::Checkbox("info", &g_filter.info);
    ImGui::SameLine();
    ImGui::Checkbox("warnings", &g_filter.warning);
    ImGui::SameLine();
    ImGui::Checkbox("errors", &g_filter.error);
    ImGui::SameLine();
    if (ImGui::SmallButton("Clear")) app.log.clear();
    ImGui::Separator();
    const auto& entries = app.log.entries();
    if (entries.empty()) {
        ImGui::TextDisabled("No messages");
        ImGui::End();
        return;
    }
    ImGui::BeginChild("entries", ImVec2(0, 0), false, ImGuiWindowFlags_HorizontalScrollbar);
    for (const LogEntry& e : entries) {
        if ((e.level == LogLevel::Info && !g_filter.info) || (e.level == LogLevel::Warning && !g_filter.warning) ||
            (e.level == LogLevel::Error && !g_filter.error))
            continue;
        ImGui::TextDisabled("%8.2f", e.time);
        ImGui::SameLine();
        ImGui::PushStyleColor(ImGuiCol_Text, colorOf(e.level));
        ImGui::TextWrapped("%s", e.text.c_str());
        ImGui::PopStyleColor();
    }
    // Follow new messages unless the user scrolled up.
    if (entries.size() != g_filter.lastCount && ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 20.f)
        ImGui::SetScrollHereY(1.f);
    g_filter.lastCount = entries.size();
    ImGui::EndChild();
    ImGui::End();
}

}  // namespace specula::gui::log_panel
