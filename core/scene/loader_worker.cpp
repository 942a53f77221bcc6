// The worker process: one per file, forked by the loader process
// (loader_server.cpp). No core files, its address space limited to what it
// inherits plus the budget, confined (core/scene/sandbox.h) before the file
// is opened; it reads the file (loader_read.cpp), reports over its pipe
// (loader_messages.cpp), writes the graph back (loader_transfer.cpp) and exits.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <osg/Notify>
#include <typeinfo>

#include "core/base/error.h"
#include "core/scene/loader_parts.h"
#include "core/scene/sandbox.h"

// RLIMIT_AS would starve the sanitizers' shadow memory (terabytes of
// reserved address space), so sanitized builds run the child without it.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SPECULA_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SPECULA_SANITIZED 1
#endif
#endif

namespace specula::loading {

namespace {

/// Counts what OSG's readers print when they drop data a file holds (OSG 3.6
/// ignores the index arrays of old .osg files: "Geometry with vertex indices
/// no longer supported"), to pass on as load warnings: a graph left
/// inconsistent by it is then refused with its cause. Every message still
/// goes to the handler that was there, at the level that was set.
class DroppedDataNotes : public osg::NotifyHandler {
public:
    DroppedDataNotes(osg::NotifyHandler* next, osg::NotifySeverity level) : m_next(next), m_level(level) {}
    void notify(osg::NotifySeverity severity, const char* message) override {
        std::string m(message ? message : "");
        if (m.find("no longer supported") != std::string::npos) {
            while (!m.empty() && (m.back() == '\n' || m.back() == ' ' || m.back() == '.')) m.pop_back();
            ++counts[m];
        }
        if (m_next && severity <= m_level) m_next->notify(severity, message);
    }
    std::map<std::string, int> counts;

private:
    osg::ref_ptr<osg::NotifyHandler> m_next;
    osg::NotifySeverity m_level;
};

size_t currentAddressSpace() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.compare(0, 7, "VmSize:") == 0) return size_t(std::strtoull(line.c_str() + 7, nullptr, 10)) * 1024;
    return 0;
}

// Test-only: with this set to a file name, the worker tries, once confined,
// to run a shell that would create that file and to open a socket, and
// fails the load with what happened (tests/security_test.cpp).
constexpr const char* kSandboxProbeEnv = "SPECULA_TEST_SANDBOX_PROBE";

void sandboxProbe(const std::string& path, const std::string& marker) {
    std::string touch = "touch '" + marker + "'";
    const char* argv[] = {"sh", "-c", touch.c_str(), nullptr};
    const char* envp[] = {nullptr};
    ::execve("/bin/sh", const_cast<char* const*>(argv), const_cast<char* const*>(envp));
    std::string execResult = std::string("execve refused (") + std::strerror(errno) + ")";
    int s = ::socket(AF_INET, SOCK_STREAM, 0);
    std::string socketResult = s < 0 ? std::string("socket refused (") + std::strerror(errno) + ")" : "socket ALLOWED";
    if (s >= 0) ::close(s);
    int f = ::open((marker + ".direct").c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
    std::string fileResult =
        f < 0 ? std::string("file creation refused (") + std::strerror(errno) + ")" : "file creation allowed";
    if (f >= 0) ::close(f);
    throw Error(path + ": sandbox probe: " + execResult + ", " + socketResult + ", " + fileResult + " (landlock ABI " +
                std::to_string(landlockAbiVersion()) + ")");
}

}  // namespace

[[noreturn]] void workerMain(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
                             int dataFd, int msgFd) {
    struct rlimit noCore {
        0, 0
    };
    ::setrlimit(RLIMIT_CORE, &noCore);
#ifndef SPECULA_SANITIZED
    // The limit is what the worker already maps (the loader process's
    // libraries) plus the budget.
    if (size_t have = currentAddressSpace()) {
        struct rlimit as {
            rlim_t(have + budget), rlim_t(have + budget)
        };
        ::setrlimit(RLIMIT_AS, &as);
    }
#endif
    // Confinement before the file is opened (core/scene/sandbox.h).
    try {
        SandboxRules rules;
        rules.readAnywhere = o.allowExternalRefs;
        rules.readRoots = rulesForScene(path, o.allowExternalRefs).roots;
        enterSandbox(rules);
    } catch (const Error& e) {
        sendMessage(msgFd, 'E', path + ": cannot confine the loader's worker, so the file is not read: " + e.what());
        ::_exit(2);
    }
    int code = 0;
    try {
        if (const char* marker = std::getenv(kSandboxProbeEnv)) sandboxProbe(path, marker);
        std::vector<std::string> warnings;
        LoadReport report;
        // The worker runs nothing else: its notify handler and level are its own to set.
        const osg::NotifySeverity level = osg::getNotifyLevel();
        osg::ref_ptr<DroppedDataNotes> notes = new DroppedDataNotes(osg::getNotifyHandler(), level);
        osg::setNotifyHandler(notes.get());
        if (level < osg::WARN) osg::setNotifyLevel(osg::WARN);
        osg::ref_ptr<osg::Node> node = readWithOsg(path, o, warnings, report);
        for (const auto& [what, n] : notes->counts)
            warnings.push_back(path + ": OSG's reader dropped data the file holds: '" + what + "'" +
                               (n > 1 ? " (" + std::to_string(n) + " times)" : ""));
        for (const auto& w : warnings) sendMessage(msgFd, 'W', w);
        for (const auto& r : report.references) sendMessage(msgFd, 'R', encodeReference(r));
        for (const auto& c : report.scripts) sendMessage(msgFd, 'C', encodeScript(c));
        writeGraphForParent(*node, dataFd, path);
    } catch (const Error& e) {
        sendMessage(msgFd, 'E', e.what());
        code = 2;
    } catch (const std::bad_alloc&) {
        sendMessage(msgFd, 'E',
                    path + ": " + readerName(ext) + " ran out of memory (the loader's budget is " + megabytes(budget) +
                        "; raise SPECULA_LOAD_MEMORY_MB if the file is sound)");
        code = 3;
    } catch (const std::exception& e) {
        sendMessage(msgFd, 'E',
                    path + ": " + readerName(ext) + " failed with an uncaught " + demangledTypeName(typeid(e)) + ": " +
                        e.what());
        code = 2;
    } catch (...) {
        sendMessage(msgFd, 'E', path + ": " + readerName(ext) + " failed with an uncaught exception of unknown type");
        code = 2;
    }
    // _exit: the worker does nothing but this read, so it skips
    // static destructors and atexit handlers (LeakSanitizer's among them:
    // the graph it read is still referenced here by design).
    ::_exit(code);
}

}  // namespace specula::loading
