#include "panels/timings_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <vector>

#include "app/gui/file_actions.h"
#include "app/gui/layout.h"
#include "app/gui/widgets.h"
#include "core/base/process_memory.h"

namespace specula::gui::timings_panel {

namespace {

constexpr size_t kPlotPoints = 200;

/// Bytes per part of the scene being traced, as `--timings` writes them
/// (docs/performance.md, "Memory"): one wrapped line under the figures.
void drawMemory(const MemoryUsage& m) {
    ImGui::PushTextWrapPos(0.f);
    ImGui::TextDisabled("memory: geometry %s, BVH %s, textures %s, frame buffers %s; %s accounted; peak RSS %s",
                        formatBytes(m.geometryBytes).c_str(), formatBytes(m.bvhBytes).c_str(),
                        formatBytes(m.textureBytes).c_str(), formatBytes(m.framebufferBytes).c_str(),
                        formatBytes(m.accountedBytes()).c_str(), formatBytes(m.peakRssBytes).c_str());
    ImGui::PopTextWrapPos();
}

void drawLast(const TimingRecord& r) {
    ImGui::Text("%dx%d, depth %d, %s, %d threads", r.settings.width, r.settings.height, r.settings.depth,
                toString(r.settings.accel), r.threads);
    // Name/value pairs two to a row, so the figures fit a short panel.
    std::vector<std::pair<const char*, std::string>> cells;
    if (r.times.load > 0) cells.emplace_back("load", formatSeconds(r.times.load));
    cells.emplace_back("prepare", formatSeconds(r.times.prepare));
    cells.emplace_back("build", r.accelReused ? std::string("0 (reused)") : formatSeconds(r.times.build));
    cells.emplace_back("render", formatSeconds(r.times.render));
    cells.emplace_back("total", formatSeconds(r.times.total()));
    char speed[32];
    std::snprintf(speed, sizeof speed, "%.2f Mrays/s", r.mraysPerSecond());
    cells.emplace_back("speed", speed);
    if (r.editToImage > 0) cells.emplace_back("edit to image", formatSeconds(r.editToImage));
    if (ImGui::BeginTable("stages", 4, ImGuiTableFlags_SizingFixedFit)) {
        for (size_t i = 0; i < cells.size(); ++i) {
            if (i % 2 == 0) ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextDisabled("%s", cells[i].first);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(cells[i].second.c_str());
        }
        ImGui::EndTable();
    }
    ImGui::PushTextWrapPos(0.f);
    ImGui::TextDisabled("rays: %s primary, %s shadow, %s reflection, %s refraction",
                        formatCount(r.rays.primary).c_str(), formatCount(r.rays.shadow).c_str(),
                        formatCount(r.rays.reflection).c_str(), formatCount(r.rays.refraction).c_str());
    if (r.rays.cutMinWeight > 0)
        ImGui::TextDisabled("%s secondary rays cut by --min-weight (error bound summed %.4g)",
                            formatCount(r.rays.cutMinWeight).c_str(), r.rays.cutBound());
    ImGui::PopTextWrapPos();
}

void drawPlot(const TimingHistory& h) {
    std::vector<float> ms, mrays;
    for (const TimingRecord& r : h.records())
        if (r.completed && r.passScale == 1) {
            ms.push_back(float(r.times.render * 1e3));
            mrays.push_back(float(r.mraysPerSecond()));
        }
    if (ms.size() > kPlotPoints) {
        ms.erase(ms.begin(), ms.end() - kPlotPoints);
        mrays.erase(mrays.begin(), mrays.end() - kPlotPoints);
    }
    if (ms.empty()) return;
    float maxMs = *std::max_element(ms.begin(), ms.end());
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "render ms (last %.1f)", ms.back());
    ImGui::PlotLines("##ms", ms.data(), int(ms.size()), 0, overlay, 0.f, maxMs * 1.1f, ImVec2(-1, 60));
    float maxR = *std::max_element(mrays.begin(), mrays.end());
    std::snprintf(overlay, sizeof overlay, "Mrays/s (last %.2f)", mrays.back());
    ImGui::PlotLines("##mrays", mrays.data(), int(mrays.size()), 0, overlay, 0.f, maxR * 1.1f, ImVec2(-1, 60));
}

void drawTable(const TimingHistory& h) {
    const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
                                  ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollX;
    if (!ImGui::BeginTable("history", 10, flags, ImVec2(0, std::max(120.f, ImGui::GetContentRegionAvail().y - 4))))
        return;
    ImGui::TableSetupScrollFreeze(0, 1);
    for (const char* c : {"job", "why", "size", "done", "prepare", "build", "render", "rays", "Mrays/s", "edit->image"})
        ImGui::TableSetupColumn(c);
    ImGui::TableHeadersRow();
    const auto& recs = h.records();
    ImGuiListClipper clipper;
    clipper.Begin(int(recs.size()));
    while (clipper.Step())
        for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
            const TimingRecord& r = recs[recs.size() - 1 - size_t(i)];  // newest first
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::Text("%llu", (unsigned long long)r.job);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(r.reason.c_str());
            ImGui::TableNextColumn();
            ImGui::Text("%dx%d", r.settings.width, r.settings.height);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(r.completed ? "yes" : "cancelled");
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(formatSeconds(r.times.prepare).c_str());
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(r.accelReused ? "reused" : formatSeconds(r.times.build).c_str());
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(formatSeconds(r.times.render).c_str());
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(formatCount(r.rays.total()).c_str());
            ImGui::TableNextColumn();
            ImGui::Text("%.2f", r.mraysPerSecond());
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(r.editToImage > 0 ? formatSeconds(r.editToImage).c_str() : "");
        }
    ImGui::EndTable();
}

/// The benchmark: `specula bench`'s table for the chosen configurations,
/// on the graph as edited, with the live settings and camera.
void drawBench(AppState& app, Commands& cmd) {
    BenchPanel& b = app.bench;
    const bool running = b.status.state == BenchState::Running;
    ImGui::TextDisabled("benchmark");
    ImGui::SameLine();
    ImGui::BeginDisabled(running);
    ImGui::Checkbox("embree", &b.embree);
    ImGui::SameLine();
    ImGui::Checkbox("kdtree", &b.kdtree);
    ImGui::SameLine();
    ImGui::Checkbox("none", &b.none);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("--accel LIST (none is slow: it may trace a subset of rows)");
    ImGui::SetNextItemWidth(ImGui::CalcTextSize("1,2,4,8 ").x + 2 * ImGui::GetStyle().FramePadding.x);
    ImGui::InputText("threads", &b.threads);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("--threads LIST, e.g. 1,2; 0 = every hardware thread");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(ImGui::CalcTextSize("000").x + 40.f);
    ImGui::InputInt("repeat", &b.repeat, 1, 1);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("--repeat N measured runs per configuration, after a warm-up");
    ImGui::EndDisabled();
    if (!running) {
        if (ImGui::SmallButton("Run benchmark")) cmd.startBench();
    } else {
        if (ImGui::SmallButton("Cancel benchmark")) cmd.cancelBench();
        ImGui::SameLine();
        ImGui::ProgressBar(b.status.runsTotal ? float(b.status.runsDone) / float(b.status.runsTotal) : 0.f,
                           ImVec2(-1, 0), b.status.message.c_str());
    }
    if (b.status.report) {
        ImGui::SameLine();
        if (ImGui::SmallButton("Export table...")) openFileDialog(app, FileAction::ExportBench);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("the table `specula bench --out` writes: .md, .csv or .json by the extension");
        if (ImGui::BeginTable("bench", 4, ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_RowBg)) {
            for (const char* c : {"configuration", "total [s] median (min-max)", "render [s]", "Mrays/s"})
                ImGui::TableSetupColumn(c);
            ImGui::TableHeadersRow();
            for (const BenchRow& r : b.status.report->rows) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(r.label.c_str());
                ImGui::TableNextColumn();
                ImGui::Text("%s (%s-%s)", formatSeconds(r.total.median).c_str(), formatSeconds(r.total.min).c_str(),
                            formatSeconds(r.total.max).c_str());
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(formatSeconds(r.render.median).c_str());
                ImGui::TableNextColumn();
                ImGui::Text("%.2f", r.mraysPerSecond);
            }
            ImGui::EndTable();
        }
    }
    if (!b.error.empty() || b.status.state == BenchState::Failed) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s",
                           b.error.empty() ? b.status.message.c_str() : b.error.c_str());
        ImGui::PopTextWrapPos();
    }
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Timings", &app.panels.timings)) {
        ImGui::End();
        return;
    }
    // Export works on an empty history too (it writes the header).
    // The last render's figures first: they are what the panel is for.
    const TimingRecord* last = app.history.lastComplete();
    if (last) {
        drawLast(*last);
        noteControl("timing figures");
        drawMemory(last->memory);
        const EditCost& e = app.lastEdit;
        if (e.job && e.known) {
            const std::string text = "last edit (" + e.what + "): " + std::to_string(e.bvhBuilds) + " BVH builds, " +
                                     std::to_string(e.bottomLevelBuilds) + " bottom-level, " +
                                     std::to_string(e.topLevelCommits) + " top-level re-commits";
            ImGui::TextDisabled("%s", text.c_str());
            noteText("Timings.lastEdit", text);
        }
    } else {
        ImGui::TextDisabled(app.hasScene() ? "No completed render yet" : "No scene loaded");
    }
    ImGui::Separator();
    drawBench(app, cmd);
    ImGui::Separator();
    // The job log: every pass the workbench ran (exported as it is, header only when empty).
    ImGui::TextDisabled("job log: %zu passes", app.history.records().size());
    ImGui::SameLine();
    if (ImGui::SmallButton("Export log...")) openFileDialog(app, FileAction::ExportJobLog);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("every render pass, as .md, .csv or JSON (by the extension)");
    ImGui::SameLine();
    if (ImGui::SmallButton("Clear")) app.history.clear();
    if (!last) {
        ImGui::End();
        return;
    }
    drawPlot(app.history);
    drawTable(app.history);
    ImGui::End();
}

}  // namespace specula::gui::timings_panel
