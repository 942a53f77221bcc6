#pragma once
/// The workbench's log: load errors (specula::Error messages), extraction
/// warnings, finished renders. The log panel shows it; the app keeps working
/// after any error. UI thread only.
#include <string>
#include <vector>

namespace specula::gui {

enum class LogLevel { Info, Warning, Error };

struct LogEntry {
    LogLevel level = LogLevel::Info;
    double time = 0;  // seconds since the log was created
    std::string text;
};

class Log {
public:
    Log();
    void info(const std::string& text) { add(LogLevel::Info, text); }
    void warning(const std::string& text) { add(LogLevel::Warning, text); }
    void error(const std::string& text) { add(LogLevel::Error, text); }
    void add(LogLevel level, const std::string& text);
    void clear();

    const std::vector<LogEntry>& entries() const { return m_entries; }
    size_t errorCount() const { return m_errors; }
    /// The newest error, or "" (shown in the status bar).
    const std::string& lastError() const { return m_lastError; }

private:
    static constexpr size_t kMaxEntries = 5000;  // oldest entries are dropped beyond this
    std::vector<LogEntry> m_entries;
    size_t m_errors = 0;
    std::string m_lastError;
    double m_start = 0;
};

const char* toString(LogLevel level);

}  // namespace specula::gui
