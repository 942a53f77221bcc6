#include "app/cli/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace specula::cli {

namespace {

constexpr double kTtyPeriod = 0.1;    // seconds between redraws of the bar
constexpr double kPlainPeriod = 5.0;  // seconds between plain lines

int terminalWidth() {
    winsize ws{};
    if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 20) return ws.ws_col;
    return 80;
}

double envSeconds(const char* name, double fallback) {
    const char* v = std::getenv(name);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    double d = std::strtod(v, &end);
    return (*end == '\0' && d >= 0 && std::isfinite(d)) ? d : fallback;
}

void writeErr(const std::string& s) {
    std::fwrite(s.data(), 1, s.size(), stderr);
    std::fflush(stderr);
}

}  // namespace

std::string progressDuration(double s) {
    char b[32];
    if (s < 60)
        std::snprintf(b, sizeof b, "%.1f s", s);
    else if (s < 3600)
        std::snprintf(b, sizeof b, "%d:%02d", int(s) / 60, int(s) % 60);
    else
        std::snprintf(b, sizeof b, "%d:%02d:%02d", int(s) / 3600, int(s) / 60 % 60, int(s) % 60);
    return b;
}

namespace {

/// "ETA 3.2 s" once a unit is done, from the mean time per unit so far.
std::string etaText(size_t done, size_t total, double counting) {
    if (total == 0 || done == 0 || done >= total) return "";
    return "ETA " + progressDuration(counting / double(done) * double(total - done));
}

}  // namespace

std::string Progress::barText(const std::string& what, const std::string& unit, size_t done, size_t total,
                              double elapsed, double counting, const std::string& label, int width) {
    std::string o = what + " ";
    if (total > 0) {
        const int cells = 24;
        const int full = int(double(cells) * double(std::min(done, total)) / double(total));
        o += "[" + std::string(size_t(full), '#') + std::string(size_t(cells - full), '.') + "] ";
        char pct[16];
        std::snprintf(pct, sizeof pct, "%3d%%", int(100.0 * double(std::min(done, total)) / double(total)));
        o += std::string(pct) + " " + std::to_string(done) + "/" + std::to_string(total) + " " + unit + "  ";
    }
    o += progressDuration(elapsed) + " elapsed";
    std::string eta = etaText(done, total, counting);
    if (!eta.empty()) o += ", " + eta;
    if (!label.empty()) o += "  " + label;
    if (int(o.size()) > width - 1) o.resize(size_t(std::max(0, width - 1)));
    return o;
}

std::string Progress::plainText(const std::string& what, const std::string& unit, size_t done, size_t total,
                                double elapsed, double counting, const std::string& label) {
    std::string o = what + ": ";
    if (total > 0) {
        char pct[16];
        std::snprintf(pct, sizeof pct, "%d%%", int(100.0 * double(std::min(done, total)) / double(total)));
        o += std::string(pct) + " (" + std::to_string(done) + "/" + std::to_string(total) + " " + unit + "), ";
    }
    o += progressDuration(elapsed) + " elapsed";
    std::string eta = etaText(done, total, counting);
    if (!eta.empty()) o += ", " + eta;
    if (!label.empty()) o += " - " + label;
    return o;
}

Progress::Progress(std::string what, std::string unit, bool quiet)
    : m_what(std::move(what)), m_unit(std::move(unit)), m_quiet(quiet), m_start(std::chrono::steady_clock::now()) {
    m_tty = ::isatty(STDERR_FILENO) == 1;
    m_delay = envSeconds("SPECULA_PROGRESS_DELAY", 1.0);
}

Progress::~Progress() {
    finish();
}

double Progress::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void Progress::clearBar() {
    if (m_tty && m_shown) writeErr("\r\033[K");
    m_shown = false;
}

void Progress::draw(bool force) {
    const double t = elapsed();
    // The delay counts from the start of the count, not from the load before it.
    if (!force && t - m_countStart < m_delay) return;
    // Nothing to report for a count that is complete before anything was shown (a slow load, a quick job).
    if (!force && !m_shown && !m_anyPlain && m_total > 0 && m_done >= m_total) return;
    if (m_tty) {
        if (!force && t - m_lastDraw < kTtyPeriod) return;
        writeErr("\r\033[K" + barText(m_what, m_unit, m_done, m_total, t, t - m_countStart, m_label, terminalWidth()));
        m_shown = true;
    } else {
        if (!force && t - m_lastDraw < kPlainPeriod) return;
        writeErr(plainText(m_what, m_unit, m_done, m_total, t, t - m_countStart, m_label) + "\n");
        m_anyPlain = true;
    }
    m_lastDraw = t;
}

void Progress::update(size_t done, size_t total, const std::string& label) {
    if (m_quiet) return;
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_finished) return;
    if (total != m_total) m_countStart = elapsed();  // the ETA counts from here (not the load before)
    m_done = done;
    m_total = total;
    if (!label.empty() || total == 0) m_label = label;
    draw(false);
}

void Progress::line(const std::string& text) {
    if (m_quiet) return;
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_tty) {
        clearBar();
        writeErr(text + "\n");
        m_lastDraw = -1e9;
        draw(false);
    } else {
        std::string head;
        if (m_total > 0) {
            head = "[" + std::to_string(m_done) + "/" + std::to_string(m_total) + " " + m_unit + ", " +
                   progressDuration(elapsed());
            std::string eta = etaText(m_done, m_total, elapsed() - m_countStart);
            head += (eta.empty() ? std::string() : ", " + eta) + "] ";
        }
        writeErr(head + text + "\n");
        m_lastDraw = elapsed();  // the line is the periodic line
    }
}

void Progress::finish() {
    if (m_quiet) return;
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_finished) return;
    m_finished = true;
    if (m_tty) {
        clearBar();
    } else if (m_anyPlain) {
        writeErr(m_what + ": done in " + progressDuration(elapsed()) + "\n");
    }
}

}  // namespace specula::cli
