#include "app/gui/timing_history.h"

#include <cctype>
#include <cstdio>
#include <sstream>

#include "eval/format.h"
#include "eval/report.h"

namespace specula::gui {

using text::csvField;
using text::fmt;

namespace {

/// One row of the Markdown and CSV exports, in column order.
std::vector<std::string> row(const TimingRecord& r) {
    return {std::to_string(r.job),
            r.scene,
            r.reason,
            std::to_string(r.settings.width),
            std::to_string(r.settings.height),
            std::to_string(r.settings.depth),
            toString(r.settings.accel),
            std::to_string(r.threads),
            std::to_string(r.passScale),
            r.completed ? "yes" : "no",
            r.accelReused ? "yes" : "no",
            fmt("%.4f", r.times.load),
            fmt("%.4f", r.times.prepare),
            fmt("%.4f", r.times.build),
            fmt("%.4f", r.times.render),
            fmt("%.4f", r.times.total()),
            std::to_string(r.rays.primary),
            std::to_string(r.rays.shadow),
            std::to_string(r.rays.reflection),
            std::to_string(r.rays.refraction),
            std::to_string(r.rays.total()),
            fmt("%.3f", r.mraysPerSecond()),
            fmt("%.4f", r.editToImage)};
}

const std::vector<std::string>& columns() {
    static const std::vector<std::string> c{
        "job",     "scene",    "reason",     "width",      "height",     "depth",       "accel",          "threads",
        "pass",    "complete", "bvh_reused", "load_s",     "prepare_s",  "build_s",     "render_s",       "total_s",
        "primary", "shadow",   "reflection", "refraction", "rays_total", "mrays_per_s", "edit_to_image_s"};
    return c;
}

std::string mdField(std::string s) {
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
    return s;
}

}  // namespace

void TimingHistory::add(const TimingRecord& r) {
    if (m_records.size() >= kMaxRecords) m_records.erase(m_records.begin(), m_records.begin() + kMaxRecords / 10);
    m_records.push_back(r);
}

const TimingRecord* TimingHistory::lastComplete() const {
    for (auto it = m_records.rbegin(); it != m_records.rend(); ++it)
        if (it->completed && it->passScale == 1) return &*it;
    return nullptr;
}

std::string TimingHistory::toMarkdown() const {
    std::ostringstream o;
    o << "|";
    for (const auto& c : columns()) o << " " << c << " |";
    o << "\n|";
    for (size_t i = 0; i < columns().size(); ++i) o << "---|";
    o << "\n";
    for (const auto& r : m_records) {
        o << "|";
        for (const auto& f : row(r)) o << " " << mdField(f) << " |";
        o << "\n";
    }
    return o.str();
}

std::string TimingHistory::toCsv() const {
    std::ostringstream o;
    const auto& c = columns();
    for (size_t i = 0; i < c.size(); ++i) o << (i ? "," : "") << c[i];
    o << "\n";
    for (const auto& r : m_records) {
        auto f = row(r);
        for (size_t i = 0; i < f.size(); ++i) o << (i ? "," : "") << csvField(f[i]);
        o << "\n";
    }
    return o.str();
}

std::string TimingHistory::toJson() const {
    nlohmann::json renders = nlohmann::json::array();
    for (const auto& r : m_records) {
        nlohmann::json j = timingJson(r.scene, r.settings, r.times, r.rays, r.threads);
        j["job"] = r.job;
        j["reason"] = r.reason;
        j["pass_scale"] = r.passScale;
        j["completed"] = r.completed;
        j["bvh_reused"] = r.accelReused;
        j["edit_to_image_s"] = r.editToImage;
        j["memory"] = memoryJson(r.memory);
        renders.push_back(std::move(j));
    }
    return nlohmann::json{{"renders", renders}}.dump(2) + "\n";
}

std::string TimingHistory::format(ExportFormat f) const {
    switch (f) {
        case ExportFormat::Markdown:
            return toMarkdown();
        case ExportFormat::Csv:
            return toCsv();
        case ExportFormat::Json:
            return toJson();
    }
    return toJson();
}

ExportFormat exportFormatFor(const std::string& path) {
    auto ends = [&](const char* ext) {
        std::string e = ext;
        if (path.size() < e.size()) return false;
        for (size_t i = 0; i < e.size(); ++i)
            if (std::tolower(static_cast<unsigned char>(path[path.size() - e.size() + i])) != e[i]) return false;
        return true;
    };
    if (ends(".md") || ends(".markdown")) return ExportFormat::Markdown;
    if (ends(".csv")) return ExportFormat::Csv;
    return ExportFormat::Json;
}

const char* toString(ExportFormat f) {
    switch (f) {
        case ExportFormat::Markdown:
            return "Markdown";
        case ExportFormat::Csv:
            return "CSV";
        case ExportFormat::Json:
            return "JSON";
    }
    return "?";
}

}  // namespace specula::gui
