#pragma once
/// The timings of every render pass the workbench ran: stage times, ray
/// counts, Mrays/s, whether the BVH was reused, the edit-to-image latency;
/// exported as Markdown, CSV or JSON (each JSON record is the same
/// timingJson object `specula render --timings` writes, plus the workbench's
/// own fields).
#include <cstdint>
#include <string>
#include <vector>

#include "core/render/memory.h"
#include "core/render/renderer.h"
#include "core/render/settings.h"

namespace specula::gui {

struct TimingRecord {
    uint64_t job = 0;
    std::string scene;
    std::string reason;       // what started it: "load", "edit", "camera", "settings", "restart"
    RenderSettings settings;  // as rendered (width/height of the pass)
    int threads = 0;
    int passScale = 1;      // > 1: the low-resolution first pass of a camera move
    bool completed = true;  // false: cancelled by a newer edit
    bool accelReused = false;
    StageTimes times;  // load only on the render right after loading
    RayCounts rays;
    double editToImage = 0;  // seconds from the edit to the pass's last tile; 0 when not measured
    MemoryUsage memory;      // bytes per part after the pass (core/render/memory.h)

    double mraysPerSecond() const { return times.render > 0 ? double(rays.total()) / times.render / 1e6 : 0.0; }
};

enum class ExportFormat { Markdown, Csv, Json };

class TimingHistory {
public:
    void add(const TimingRecord& r);
    void clear() { m_records.clear(); }
    const std::vector<TimingRecord>& records() const { return m_records; }
    /// The newest completed full-resolution record, or null.
    const TimingRecord* lastComplete() const;

    std::string toMarkdown() const;
    std::string toCsv() const;
    std::string toJson() const;
    std::string format(ExportFormat f) const;

private:
    static constexpr size_t kMaxRecords = 10000;
    std::vector<TimingRecord> m_records;
};

/// .md / .markdown -> Markdown, .csv -> CSV, anything else -> JSON.
ExportFormat exportFormatFor(const std::string& path);
const char* toString(ExportFormat f);

}  // namespace specula::gui
