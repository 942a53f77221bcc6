// What the worker reports and how a failed read is told: the messages the
// worker sends over its pipe (warnings, references, script callbacks
// removed, its error) and the one line that names the file and what
// happened to the reader (timed out, crashed, aborted, out of memory).
#include <cxxabi.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/base/error.h"
#include "core/scene/loader_parts.h"

namespace specula::loading {

namespace {

void writeAll(int fd, const std::string& s) {
    const char* p = s.data();
    size_t left = s.size();
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;
        p += n;
        left -= size_t(n);
    }
}

}  // namespace

std::string megabytes(size_t bytes) {
    return std::to_string((bytes + (1u << 19)) >> 20) + " MB";
}

std::string demangledTypeName(const std::type_info& t) {
    int status = 0;
    char* name = abi::__cxa_demangle(t.name(), nullptr, nullptr, &status);
    std::string s = status == 0 && name ? name : t.name();
    std::free(name);
    return s;
}

std::string readerName(const std::string& ext) {
    return "the OSG reader for '." + ext + "'";
}

std::string signalDescription(int sig) {
    const char* abbrev = sigabbrev_np(sig);
    return "signal " + std::to_string(sig) + (abbrev ? std::string(", SIG") + abbrev : std::string());
}

void sendMessage(int fd, char kind, const std::string& text) {
    std::string m(1, kind);
    m += text;
    m.push_back('\0');
    writeAll(fd, m);
}

std::string takeMessages(const std::string& messages, std::vector<std::string>& warnings, LoadReport& report) {
    std::string error;
    for (size_t at = 0; at < messages.size();) {
        size_t end = messages.find('\0', at);
        if (end == std::string::npos) end = messages.size();
        char kind = messages[at];
        std::string text = messages.substr(at + 1, end - at - 1);
        if (kind == 'W')
            warnings.push_back(text);
        else if (kind == 'E' && error.empty())
            error = text;
        else if (kind == 'R') {
            ExternalReference r;
            if (decodeReference(text, r)) report.references.push_back(r);
        } else if (kind == 'C') {
            ScriptCallback c;
            if (decodeScript(text, c)) report.scripts.push_back(c);
        }
        at = end + 1;
    }
    return error;
}

void throwUnlessRead(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
                     bool timedOut, int status, size_t maxRssKb, const std::string& error) {
    if (timedOut) {
        char secs[32];
        std::snprintf(secs, sizeof secs, "%g", o.timeoutSeconds);
        throw Error(path + ": " + readerName(ext) + " did not finish within " + secs +
                    " s and was stopped (the file may be corrupt; SPECULA_LOAD_TIMEOUT sets the limit)");
    }
    if (WIFSIGNALED(status)) {
        int sig = WTERMSIG(status);
        std::string what = sig == SIGABRT ? "aborted" : sig == SIGKILL ? "was killed" : "crashed";
        std::string memory;
        size_t peak = maxRssKb * 1024;
        if (sig == SIGKILL || peak > budget / 10 * 9)
            memory = "; it had used " + megabytes(peak) + " of its " + megabytes(budget) + " memory budget";
        throw Error(path + ": " + readerName(ext) + " " + what + " (" + signalDescription(sig) +
                    ") reading the file, which is probably corrupt" + memory);
    }
    if (!error.empty()) throw Error(error);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw Error(path + ": " + readerName(ext) + " stopped with exit code " +
                    std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + " and no result");
}

}  // namespace specula::loading
