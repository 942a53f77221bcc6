#pragma once
/// Progress of a long CLI job, on stderr only (never stdout, never an --out
/// file). On a terminal: one line redrawn in place, at most ten times a
/// second, with a bar, the units done, the elapsed time and an ETA, erased
/// when the job ends. Otherwise (a log, a pipe): a plain line every few
/// seconds. Nothing at all for a count that ends within its first second
/// (SPECULA_PROGRESS_DELAY seconds; a scene's load before the count does not
/// count), or with --quiet.
///
/// update() may be called from any thread (render workers call it per tile).
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace specula::cli {

class Progress {
public:
    /// `what` names the job in the lines ("render", "bench"); `unit` the
    /// things counted ("tiles", "runs").
    Progress(std::string what, std::string unit, bool quiet);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    /// `done` of `total` units (total 0: not known yet, only the elapsed
    /// time is shown); `label` (optional) says what is under way.
    void update(size_t done, size_t total, const std::string& label = {});
    /// A phase without a count ("loading"): shows the elapsed time.
    void phase(const std::string& label) { update(0, 0, label); }
    /// A line the job reports anyway (bench's run lines): above the bar on
    /// a terminal, else as a plain line with the progress in front. Shown
    /// from the start, not only after the delay.
    void line(const std::string& text);
    /// Ends the display: the bar is erased; a plain log gets a closing line
    /// when it had any progress line.
    void finish();

    /// What the display would be for these figures (for the tests).
    /// `counting`: seconds since the count began (the ETA's base).
    static std::string barText(const std::string& what, const std::string& unit, size_t done, size_t total,
                               double elapsed, double counting, const std::string& label, int width);
    static std::string plainText(const std::string& what, const std::string& unit, size_t done, size_t total,
                                 double elapsed, double counting, const std::string& label);

private:
    double elapsed() const;
    void draw(bool force);
    void clearBar();

    std::string m_what, m_unit;
    bool m_quiet = false, m_tty = false, m_shown = false, m_finished = false, m_anyPlain = false;
    std::chrono::steady_clock::time_point m_start;
    double m_delay = 1.0, m_lastDraw = -1e9, m_countStart = 0;
    size_t m_done = 0, m_total = 0;
    std::string m_label;
    std::mutex m_mutex;
};

/// "1:05" or "12.3 s" style durations as the progress lines show them.
std::string progressDuration(double seconds);

}  // namespace specula::cli
