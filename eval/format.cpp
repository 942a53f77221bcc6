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
