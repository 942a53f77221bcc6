#include "eval/format.h"

#include <cstdio>

namespace specula::text {

std::string fmt(const char* format, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

std::string fmtSeconds(double v) {
    if (v >= 100) return fmt("%.1f", v);
    if (v >= 10) return fmt("%.2f", v);
    if (v >= 1) return fmt("%.3f", v);
    if (v >= 0.001) return fmt("%.4f", v);
    return fmt("%.2e", v);
}

std::string fmtFactor(double v) {
    if (!(v > 0)) return "—";
    return fmt(v >= 100 ? "%.0f×" : v >= 10 ? "%.1f×" : "%.2f×", v);
}

std::string fmtList(const char* format, std::initializer_list<double> values) {
    std::string s;
    char buf[64];
    for (double v : values) {
        if (!s.empty()) s += ',';
        std::snprintf(buf, sizeof buf, format, v);
        s += buf;
    }
    return s;
}

std::string csvStageColumns() {
    std::string s;
    for (const char* st : {"prepare", "build", "render", "total", "render_cpu"})
        for (const char* k : {"median", "min", "max"}) s += std::string(",") + st + "_" + k;
    return s;
}

std::string csvStatCells(const char* format, double median, double min, double max) {
    return "," + fmtList(format, {median, min, max});
}

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) {
        if (c == '"') q += '"';
        q += c;
    }
    return q + "\"";
}

}  // namespace specula::text
