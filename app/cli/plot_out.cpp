#include "app/cli/plot_out.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/base/error.h"
#include "core/base/image.h"

extern char** environ;

namespace specula::cli {

namespace {

std::string interpreter() {
    const char* v = std::getenv("SPECULA_PYTHON");
    return v && *v ? v : SPECULA_PYTHON;
}

/// Runs the interpreter with `args`; stdout goes to stderr (the plot is
/// never on stdout), stderr stays; `silent` sends both to /dev/null.
int runPython(const std::vector<std::string>& args, bool silent) {
    std::vector<std::string> all{interpreter()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (silent) {
        posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    } else {
        posix_spawn_file_actions_adddup2(&fa, STDERR_FILENO, STDOUT_FILENO);
    }
    std::fflush(nullptr);
    pid_t pid = -1;
    int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

void checkPlotOutput(const std::string& path) {
    auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    if (ext != ".svg" && ext != ".png") throw Error("--plot " + path + ": the plot is written as .svg or .png");
    checkTextOutputPath(path);
    if (interpreter().empty() || runPython({"-c", "import matplotlib"}, true) != 0)
        throw Error("--plot " + path + ": needs " + (interpreter().empty() ? "python3" : interpreter()) +
                    " with matplotlib (Debian: python3-matplotlib; SPECULA_PYTHON names another interpreter)");
}

void writePlot(const std::string& kind, const std::string& report, const std::string& path) {
    char tmpl[] = "/tmp/specula-plot-XXXXXX";
    int fd = ::mkstemp(tmpl);
    if (fd < 0) throw Error("--plot " + path + ": cannot make a temporary file for the report");
    ::close(fd);
    const std::string input = std::string(tmpl) + (kind == "scaling" ? ".csv" : ".json");
    std::rename(tmpl, input.c_str());
    try {
        writeTextFileAtomic(input, report);
    } catch (...) {
        std::remove(input.c_str());
        throw;
    }
    int rc = runPython({SPECULA_PLOT_SCRIPT, kind, input, path}, false);
    std::remove(input.c_str());
    if (rc != 0)
        throw Error("--plot " + path + ": the plot helper (" + std::string(SPECULA_PLOT_SCRIPT) + ") failed" +
                    (rc > 0 ? " with exit code " + std::to_string(rc) : std::string()));
}

}  // namespace specula::cli
