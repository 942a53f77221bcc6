#include "eval/povray_run.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "core/base/error.h"

namespace specula {

namespace fs = std::filesystem;

std::string findPovray() {
    const char* path = std::getenv("PATH");
    if (!path) return {};
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        if (dir.empty()) dir = ".";
        std::string candidate = dir + "/povray";
        struct stat st {};
        if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
            return candidate;
    }
    return {};
}

std::string requirePovray(const std::string& who) {
    std::string p = findPovray();
    if (p.empty())
        throw Error(who +
                    ": povray (POV-Ray 3.7) was not found on PATH; install it with `apt-get install povray` "
                    "(Debian) and run again");
    return p;
}

namespace {

// "Parse Time:       0 hours  0 minutes  0 seconds (0.004 seconds)\n   using 1 thread(s) with 0.000 CPU-seconds total"
bool timeLine(const std::string& log, const std::string& name, double& seconds, int* threads, double* cpu) {
    const std::regex re(
        name +
        R"(:\s+\d+ hours\s+\d+ minutes\s+\d+ seconds \(([0-9.]+) seconds\)\s*\n\s*using (\d+) thread\(s\) with ([0-9.]+) CPU-seconds total)");
    std::smatch m;
    if (!std::regex_search(log, m, re)) return false;
    seconds = std::stod(m[1].str());
    if (threads) *threads = std::stoi(m[2].str());
    if (cpu) *cpu = std::stod(m[3].str());
    return true;
}

std::string tail(const std::string& s, size_t lines) {
    size_t pos = s.size();
    for (size_t n = 0; n <= lines && pos > 0; ++n) {
        size_t p = s.rfind('\n', pos - 1);
        if (p == std::string::npos) return s;
        pos = p;
    }
    return s.substr(pos + 1);
}

std::string readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream o;
    o << in.rdbuf();
    return o.str();
}

}  // namespace

PovrayStats parsePovrayStats(const std::string& log) {
    PovrayStats s;
    if (!timeLine(log, "Trace Time", s.trace, &s.traceThreads, &s.traceCpu))
        throw Error("povray reported no \"Trace Time\" (the render did not finish)");
    timeLine(log, "Parse Time", s.parse, nullptr, nullptr);
    timeLine(log, "Bounding Time", s.bounding, nullptr, nullptr);
    std::smatch m;
    if (std::regex_search(log, m, std::regex(R"(\nRays:\s+(\d+)\s+Saved:\s+\d+\s+Max Level:\s+(\d+)/(\d+))"))) {
        s.rays = std::stoull(m[1].str());
        s.maxLevelReached = std::stoi(m[2].str());
        s.maxTraceLevel = std::stoi(m[3].str());
    }
    if (std::regex_search(log, m, std::regex(R"(Shadow Ray Tests:\s+(\d+))"))) s.shadowTests = std::stoull(m[1].str());
    return s;
}

PovrayRun runPovray(const std::string& povray, const std::string& dir, const std::string& povFile, int width,
                    int height, int threads) {
    const std::string logPath = dir + "/povray.log";
    std::vector<std::string> args{povray,
                                  "+I" + povFile,
                                  "-F",
                                  "-D",
                                  "-A",
                                  "+W" + std::to_string(width),
                                  "+H" + std::to_string(height),
                                  "+WT" + std::to_string(threads),
                                  "File_Gamma=1.0"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    const int logFd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (logFd < 0) throw Error("povray: cannot create " + logPath + ": " + std::strerror(errno));
    const int nullFd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    std::fflush(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec.
        if (::chdir(dir.c_str()) != 0) ::_exit(126);
        if (nullFd >= 0) ::dup2(nullFd, 0);
        ::dup2(logFd, 1);
        ::dup2(logFd, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    const int forkErrno = errno;
    ::close(logFd);
    if (nullFd >= 0) ::close(nullFd);
    if (pid < 0) throw Error(std::string("povray: cannot start it: ") + std::strerror(forkErrno));
    int status = 0;
    rusage ru{};
    pid_t w;
    do {
        w = ::wait4(pid, &status, 0, &ru);
    } while (w < 0 && errno == EINTR);
    const auto t1 = std::chrono::steady_clock::now();
    const std::string log = readAll(logPath);
    if (w < 0) throw Error(std::string("povray: lost the process: ") + std::strerror(errno));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::string how = WIFEXITED(status) ? "exited with code " + std::to_string(WEXITSTATUS(status))
                                            : "was killed by signal " + std::to_string(WTERMSIG(status));
        throw Error("povray " + how + " rendering " + povFile + "; its last output:\n" + tail(log, 8));
    }
    PovrayRun r;
    try {
        r.stats = parsePovrayStats(log);
    } catch (const Error& e) {
        throw Error(std::string(e.what()) + " rendering " + povFile + "; its last output:\n" + tail(log, 8));
    }
    r.wallSeconds = std::chrono::duration<double>(t1 - t0).count();
    r.processCpuSeconds = double(ru.ru_utime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec) + double(ru.ru_stime.tv_sec) +
                          1e-6 * double(ru.ru_stime.tv_usec);
    return r;
}

ScratchDir::ScratchDir(const std::string& prefix) {
    const char* tmp = std::getenv("TMPDIR");
    std::string base = tmp && *tmp ? tmp : "/tmp";
    std::string tmpl = base + "/" + prefix + "-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
        throw Error("cannot create a temporary folder in " + base + ": " + std::strerror(errno));
    m_path = buf.data();
}

ScratchDir::~ScratchDir() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
}

}  // namespace specula
