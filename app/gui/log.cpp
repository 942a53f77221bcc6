#include "app/gui/log.h"

#include <cstdio>

#include "core/render/renderer.h"

namespace specula::gui {

Log::Log() : m_start(nowSeconds()) {}

void Log::add(LogLevel level, const std::string& text) {
    if (m_entries.size() >= kMaxEntries) m_entries.erase(m_entries.begin(), m_entries.begin() + kMaxEntries / 10);
    m_entries.push_back({level, nowSeconds() - m_start, text});
    if (level == LogLevel::Error) {
        ++m_errors;
        m_lastError = text;
    }
    // Errors and warnings also go to stderr so a workbench started from a
    // terminal (or a test) leaves a trace of what went wrong.
    if (level != LogLevel::Info) std::fprintf(stderr, "specula gui: %s: %s\n", toString(level), text.c_str());
}

void Log::clear() {
    m_entries.clear();
    m_errors = 0;
    m_lastError.clear();
}

const char* toString(LogLevel level) {
    switch (level) {
        case LogLevel::Info:
            return "info";
        case LogLevel::Warning:
            return "warning";
        case LogLevel::Error:
            return "error";
    }
    return "?";
}

}  // namespace specula::gui
