#include "panels/tradeoff_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/gui/app_state.h"
#include "app/gui/commands.h"
#include "app/gui/widgets.h"
#include "eval/format.h"

namespace specula::gui::tradeoff_panel {

namespace {

const ImU32 kFront = IM_COL32(255, 170, 40, 255), kOther = IM_COL32(150, 150, 160, 255),
            kAxis = IM_COL32(200, 200, 200, 255), kGrid = IM_COL32(90, 90, 100, 255),
            kApplied = IM_COL32(255, 255, 255, 255);

std::string num(double v) {
    return plotNumber(v);
}

const char* const kMetrics[] = {"rmse", "psnr", "ssim", "flip"};  // in ErrorMetric's order

const char* metricLabel(ErrorMetric m) {
    switch (m) {
        case ErrorMetric::Rmse:
            return "RMSE";
        case ErrorMetric::Psnr:
            return "PSNR [dB] (higher is better)";
        case ErrorMetric::Ssim:
            return "SSIM (higher is better)";
        case ErrorMetric::Flip:
            return "FLIP";
    }
    return "RMSE";
}

void drawPlot(AppState& app, TradeoffState& t, const SweepResult& r) {
    ImVec2 avail = ImGui::GetContentRegionAvail();
    float h = std::max(160.f, avail.y * 0.6f);
    if (!ImGui::BeginChild("plot", ImVec2(0, h), true, ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoMove)) {
        ImGui::EndChild();
        return;
    }
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    ImVec2 size = ImGui::GetContentRegionAvail();
    size.x = std::max(size.x, 60.f);
    size.y = std::max(size.y, 60.f);
    ImGui::InvisibleButton("canvas", size);
    const bool hovered = ImGui::IsItemHovered();
    const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);

    const float lineH = ImGui::GetTextLineHeight();
    const float left = 8 * ImGui::CalcTextSize("0").x, bottom = 2 * lineH, top = 6, right = 12;
    const float x0 = p0.x + left, x1 = p0.x + size.x - right, y0 = p0.y + top, y1 = p0.y + size.y - bottom;
    t.plotX0 = x0, t.plotY0 = y0, t.plotX1 = x1, t.plotY1 = y1;
    double tMax = 0, eMax = 0;
    // The plotted error is the front's metric; an infinite PSNR (an image equal to the reference) sits at the top.
    for (const PlotPoint& p : t.plot.points) {
        tMax = std::max(tMax, p.time);
        if (std::isfinite(p.error)) eMax = std::max(eMax, p.error);
    }
    tMax = tMax > 0 ? tMax * 1.08 : 1;
    eMax = eMax > 0 ? eMax * 1.1 : 1;
    auto plotted = [&](const PlotPoint& p) { return std::isfinite(p.error) ? p.error : eMax; };
    auto sx = [&](double v) { return float(x0 + (x1 - x0) * (v / tMax)); };
    auto sy = [&](double v) { return float(y1 - (y1 - y0) * (v / eMax)); };

    // Axes from 0, a grid at quarters with their values.
    for (int i = 1; i <= 4; ++i) {
        float gx = x0 + (x1 - x0) * i / 4.f, gy = y1 - (y1 - y0) * i / 4.f;
        dl->AddLine(ImVec2(gx, y0), ImVec2(gx, y1), kGrid);
        dl->AddLine(ImVec2(x0, gy), ImVec2(x1, gy), kGrid);
        std::string tx = num(tMax * i / 4), ty = num(eMax * i / 4);
        dl->AddText(ImVec2(gx - ImGui::CalcTextSize(tx.c_str()).x * 0.5f, y1 + 2), kAxis, tx.c_str());
        dl->AddText(ImVec2(p0.x, gy - lineH * 0.5f), kAxis, ty.c_str());
    }
    dl->AddLine(ImVec2(x0, y0), ImVec2(x0, y1), kAxis);
    dl->AddLine(ImVec2(x0, y1), ImVec2(x1, y1), kAxis);
    dl->AddText(ImVec2(p0.x, y1 + 2), kAxis, "0");
    const char* xl = "render time [s]";
    dl->AddText(ImVec2(x1 - ImGui::CalcTextSize(xl).x, y1 + 2 + lineH), kAxis, xl);
    dl->AddText(ImVec2(x0 + 4, y0), kAxis, metricLabel(t.plot.metric));

    for (PlotPoint& p : t.plot.points) p.sx = sx(p.time), p.sy = sy(plotted(p));
    // The front as a staircase-free polyline through its points, by time.
    for (size_t i = 1; i < t.plot.front.size(); ++i) {
        const PlotPoint &a = t.plot.points[t.plot.front[i - 1]], &b = t.plot.points[t.plot.front[i]];
        dl->AddLine(ImVec2(a.sx, a.sy), ImVec2(b.sx, b.sy), kFront, 2.f);
    }
    // The point under the mouse: the nearest within 8 pixels.
    t.hovered = -1;
    if (hovered) {
        ImVec2 m = ImGui::GetIO().MousePos;
        float best = 8.f * 8.f;
        for (size_t i = 0; i < t.plot.points.size(); ++i) {
            float dx = t.plot.points[i].sx - m.x, dy = t.plot.points[i].sy - m.y;
            if (dx * dx + dy * dy <= best) best = dx * dx + dy * dy, t.hovered = int(i);
        }
    }
    for (size_t i = 0; i < t.plot.points.size(); ++i) {
        const PlotPoint& p = t.plot.points[i];
        float rad = int(i) == t.hovered ? 6.f : 4.f;
        if (p.pareto)
            dl->AddCircleFilled(ImVec2(p.sx, p.sy), rad, kFront);
        else
            dl->AddCircle(ImVec2(p.sx, p.sy), rad, kOther, 0, 1.5f);
        if (int(i) == t.applied) dl->AddCircle(ImVec2(p.sx, p.sy), rad + 4.f, kApplied, 0, 1.5f);
    }
    if (t.hovered >= 0) {
        const PlotPoint& p = t.plot.points[size_t(t.hovered)];
        const SweepRow& row = r.rows[p.row];
        ImGui::BeginTooltip();
        ImGui::Text("%s%s", variedText(row).c_str(), p.pareto ? "  (Pareto front)" : "");
        ImGui::Text("time %s s  speed-up %.2fx  RMSE %s  PSNR %s dB  SSIM %s  FLIP %s", num(p.time).c_str(),
                    row.speedup, num(p.rmse).c_str(),
                    std::isfinite(row.error.psnr) ? num(row.error.psnr).c_str() : "inf", num(row.error.ssim).c_str(),
                    num(row.error.flip).c_str());
        ImGui::TextDisabled("click to apply these settings");
        ImGui::EndTooltip();
        if (clicked) applyPoint(app, size_t(t.hovered));
    }
    ImGui::EndChild();
}

void drawTable(AppState& app, TradeoffState& t, const SweepResult& r) {
    const ImGuiTableFlags flags =
        ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit | ImGuiTableFlags_ScrollY;
    if (!ImGui::BeginTable("rows", 8, flags, ImVec2(0, std::max(80.f, ImGui::GetContentRegionAvail().y)))) return;
    ImGui::TableSetupScrollFreeze(0, 1);
    for (const char* c : {"settings", "time [s]", "speed-up", "RMSE", "PSNR [dB]", "SSIM", "FLIP", "front"})
        ImGui::TableSetupColumn(c);
    ImGui::TableHeadersRow();
    for (size_t i = 0; i < t.plot.points.size(); ++i) {
        const PlotPoint& p = t.plot.points[i];
        const SweepRow& row = r.rows[p.row];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::PushID(int(i));
        if (ImGui::Selectable(variedText(row).c_str(), int(i) == t.applied || int(i) == t.hovered,
                              ImGuiSelectableFlags_SpanAllColumns))
            applyPoint(app, i);
        ImGui::PopID();
        ImGui::TableNextColumn();
        ImGui::Text("%s", num(p.time).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%.2f", row.speedup);
        ImGui::TableNextColumn();
        ImGui::Text("%s", num(p.rmse).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%s", std::isfinite(row.error.psnr) ? num(row.error.psnr).c_str() : "inf");
        ImGui::TableNextColumn();
        ImGui::Text("%s", num(row.error.ssim).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%s", num(row.error.flip).c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%s", p.pareto ? "yes" : "");
    }
    ImGui::EndTable();
}

}  // namespace

void draw(AppState& app, Commands& cmd) {
    TradeoffState& t = app.tradeoff;
    t.hovered = -1;
    if (!ImGui::Begin("Trade-off", &app.panels.tradeoff)) {
        ImGui::End();
        return;
    }
    const bool running = t.status.state == SweepState::Running;
    ImGui::TextDisabled("vary, one KEY=V1,V2,... a line (keys of specula sweep --vary)");
    ImGui::InputTextMultiline("##axes", &t.axes, ImVec2(-1, ImGui::GetTextLineHeight() * 3.6f));
    ImGui::SetNextItemWidth(100);
    if (ImGui::InputInt("repeat", &t.repeat)) t.repeat = std::clamp(t.repeat, 1, 20);
    ImGui::SameLine();
    if (!app.hasScene() || running) ImGui::BeginDisabled();
    if (ImGui::Button("Run sweep")) cmd.startSweep();
    if (!app.hasScene() || running) ImGui::EndDisabled();
    if (running) {
        ImGui::SameLine();
        if (ImGui::Button("Cancel##sweep")) cmd.cancelSweep();
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(90);
    int metric = int(t.metric);
    if (ImGui::Combo("front on", &metric, kMetrics, 4)) setMetric(t, ErrorMetric(metric));
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("--metric: the error the Pareto front is taken on (higher PSNR and SSIM are better)");
    if (!t.error.empty()) ImGui::TextColored(ImVec4(0.95f, 0.4f, 0.35f, 1), "%s", t.error.c_str());
    if (running) {
        const SweepStatus& s = t.status;
        char overlay[64];
        std::snprintf(overlay, sizeof overlay, "%d / %d renders", s.rendersDone, s.rendersTotal);
        ImGui::ProgressBar(s.rendersTotal ? float(s.rendersDone) / float(s.rendersTotal) : 0.f, ImVec2(-1, 0), overlay);
    } else if (t.status.state == SweepState::Failed || t.status.state == SweepState::Cancelled) {
        ImGui::TextDisabled("sweep %s: %s", toString(t.status.state), t.status.message.c_str());
    }
    if (!t.plotted) {
        if (!running) ImGui::TextDisabled("No sweep yet: Run sweep renders every combination and a reference");
        ImGui::End();
        return;
    }
    const SweepResult& r = *t.plotted;
    ImGui::TextDisabled("%zu rows at %dx%d; reference %s (%s s); times measured beside the workbench's renders",
                        r.rows.size(), r.reference.width, r.reference.height, r.referenceLabel.c_str(),
                        num(r.referenceTime).c_str());
    drawPlot(app, t, r);
    drawTable(app, t, r);
    ImGui::End();
}

}  // namespace specula::gui::tradeoff_panel
