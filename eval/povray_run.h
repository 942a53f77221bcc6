#pragma once
/// Running Debian's `povray` (POV-Ray 3.7) as an external renderer, for the
/// POV-Ray rows of `specula bench --vs-povray` (eval/bench.h).
///
/// The scene is the one `specula export-pov` writes (eval/povray_export.h),
/// rendered headless in a folder of its own (Debian's povray.conf restricts
/// file I/O to the working directory, /tmp and $HOME):
///
///     povray +I<file>.pov -F -D -A +W<w> +H<h> +WT<threads> File_Gamma=1.0
///
/// -F: no image file is written (the render stage of Specula writes none
/// either), -D: no display, -A: no antialiasing (one primary ray per pixel,
/// like Specula with --spp 1), +WT: render threads. max_trace_level is set by
/// the export to depth + 1 (POV-Ray counts the primary ray as level 1).
///
/// Timings are POV-Ray's own, parsed from its statistics on stderr: "Parse
/// Time", "Bounding Time" and "Trace Time" (the number in parentheses, in
/// seconds) and the trace's "using N thread(s) with X CPU-seconds total".
/// The process's wall-clock time (start to exit) and CPU time (rusage) are
/// measured from outside.
#include <cstdint>
#include <string>

namespace specula {

/// Absolute path of `povray` found on $PATH, or empty.
std::string findPovray();
/// findPovray(), or throws specula::Error naming povray and how to install it.
std::string requirePovray(const std::string& who);

struct PovrayStats {
    double parse = -1, bounding = -1, trace = -1;  // seconds as POV-Ray reports them; -1: not reported
    double traceCpu = -1;                          // CPU seconds POV-Ray reports for the trace
    int traceThreads = 0;                          // threads POV-Ray says it traced with
    uint64_t rays = 0;                             // its "Rays:" count
    uint64_t shadowTests = 0;                      // its "Shadow Ray Tests:" count
    int maxLevelReached = 0, maxTraceLevel = 0;    // its "Max Level: a/b"
};
/// Parses POV-Ray 3.7's statistics output. Throws specula::Error when the
/// output holds no "Trace Time" (the render did not finish).
PovrayStats parsePovrayStats(const std::string& log);

struct PovrayRun {
    PovrayStats stats;
    double wallSeconds = 0;        // the povray process, start to exit
    double processCpuSeconds = 0;  // user + system time of the povray process
};
/// Renders `povFile` (a name inside `dir`) with `povray` as described above.
/// Throws specula::Error with the end of POV-Ray's output when it fails.
PovrayRun runPovray(const std::string& povray, const std::string& dir, const std::string& povFile, int width,
                    int height, int threads);

/// A fresh folder under $TMPDIR (or /tmp), removed with its contents on destruction.
class ScratchDir {
public:
    explicit ScratchDir(const std::string& prefix);
    ~ScratchDir();
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::string& path() const { return m_path; }

private:
    std::string m_path;
};

}  // namespace specula
