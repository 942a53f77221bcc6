#include "core/scene/loader.h"

#include <OpenImageIO/imageio.h>
#include <cxxabi.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <mutex>
#include <new>
#include <osg/Image>
#include <osg/NodeVisitor>
#include <osg/StateSet>
#include <osg/Texture>
#include <osgDB/Callbacks>
#include <osgDB/FileNameUtils>
#include <osgDB/FileUtils>
#include <osgDB/ReadFile>
#include <osgDB/Registry>
#include <ostream>
#include <sstream>
#include <streambuf>
#include <typeinfo>
#include <unordered_set>

#include "core/base/error.h"
#include "core/scene/graph_checks.h"
#include "core/scene/load_policy.h"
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

namespace specula {

namespace {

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

}  // namespace

std::recursive_mutex& osgDbMutex() {
    static std::recursive_mutex m;
    return m;
}

namespace {

std::string readerName(const std::string& ext) {
    return "the OSG reader for '." + ext + "'";
}

/// The checks that need no plugin: the messages are the same whichever way
/// the file is then read. Returns the lower-case extension.
std::string checkSceneFile(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        if (errno == ENOENT || errno == ENOTDIR) throw Error(path + ": no such file");
        throw Error(path + ": cannot read: " + std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) throw Error(path + ": is a folder, not a scene file");
    // A FIFO or a device would block the reader (or never end): refuse before opening.
    if (!S_ISREG(st.st_mode)) throw Error(path + ": is not a regular file (a pipe, socket or device?)");
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": cannot open for reading: " + std::strerror(errno));
    ::close(fd);
    if (st.st_size == 0) throw Error(path + ": the file is empty");
    std::string ext = osgDB::getLowerCaseFileExtension(path);
    if (ext.empty()) throw Error(path + ": no file extension, so no OSG reader can be chosen");
    // Before any plugin is looked up (looking one up loads it).
    std::string refused = sceneFormatRefusal(path);
    if (!refused.empty()) throw Error(path + ": refused: " + refused);
    if (!osgDB::Registry::instance()->getReaderWriterForExtension(ext))
        throw Error(path + ": OSG has no reader for '." + ext + "' files");
    return ext;
}

/// Size in pixels of an image file from its header alone (OpenImageIO), or
/// false when OIIO cannot tell; nothing is decoded.
bool imageHeaderSize(const std::string& file, size_t& w, size_t& h, size_t& d) {
    auto in = OIIO::ImageInput::open(file);
    (void)OIIO::geterror();  // clear OIIO's per-thread error so it does not pile up
    if (!in) return false;
    const OIIO::ImageSpec& spec = in->spec();
    w = size_t(std::max(spec.width, 0));
    h = size_t(std::max(spec.height, 0));
    d = size_t(std::max(spec.depth, 1));
    return true;
}

/// Sits between osgDB and every file the scene refers to: the reference
/// policy (core/scene/load_policy.h) for all of them and, for images, refuses
/// those whose header says they are beyond the texel budget before any
/// plugin allocates them, and records images that could not be read.
class ImageGuard : public ReferencePolicy {
public:
    ImageGuard(size_t maxTexels, bool allowFiles, ReferenceRules rules)
        : ReferencePolicy(std::move(rules)), m_maxTexels(maxTexels), m_allowFiles(allowFiles) {}

    osgDB::ReaderWriter::ReadResult readImage(const std::string& file, const osgDB::Options* options) override {
        using RR = osgDB::ReaderWriter::ReadResult;
        if (!m_allowFiles) {
            note(m_problems, "texture image '" + file + "' not read (external files are not read here)");
            return RR(RR::FILE_NOT_HANDLED);
        }
        std::string found;
        RR refusal;
        if (!admit("image", file, options, found, refusal)) {
            // Refusals are reported with the other references (referenceProblems).
            if (refusal.status() == RR::FILE_NOT_FOUND) note(m_problems, "texture image '" + file + "' was not found");
            return refusal;
        }
        size_t w = 0, h = 0, d = 1;
        if (!found.empty() && !isRegularFile(found)) {
            note(m_problems, "texture image '" + file + "' is not a regular file; not read");
            return RR(RR::FILE_NOT_HANDLED);
        }
        if (!found.empty() && imageHeaderSize(found, w, h, d) && w * h * d > m_maxTexels) {
            std::string msg = "texture image '" + file + "' is " + std::to_string(w) + "x" + std::to_string(h) +
                              (d > 1 ? "x" + std::to_string(d) : std::string()) + ", beyond the budget of " +
                              std::to_string(m_maxTexels) + " texels; not loaded";
            note(m_refusals, msg);
            return RR(msg);
        }
        RR rr;
        {
            Reading reading(this, found);
            rr = osgDB::Registry::instance()->readImageImplementation(found, options);
        }
        record({"image", file, found, currentFile(), "", rr.getImage() ? "loaded" : "failed",
                rr.getImage() ? std::string() : readFailureText(rr)});
        if (!rr.getImage()) {
            std::string why = rr.message().empty() ? std::string() : ": " + rr.message();
            note(m_problems,
                 "texture image '" + file + "' " + (found.empty() ? "was not found" : "could not be read" + why));
        }
        return rr;
    }
    // Nested scene files (ProxyNode, PagedLOD) go through the reference
    // policy (ReferencePolicy::readNode) and are read with these options.

    std::vector<std::string> refusals() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_refusals;
    }
    std::vector<std::string> problems() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_problems;
    }

private:
    static std::string readFailureText(const RR& rr) {
        return rr.message().empty() ? "the reader could not read it" : rr.message();
    }
    static bool isRegularFile(const std::string& f) {
        struct stat st {};
        return ::stat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode);
    }
    void note(std::vector<std::string>& list, const std::string& msg) {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (std::find(list.begin(), list.end(), msg) == list.end()) list.push_back(msg);
    }
    size_t m_maxTexels;
    bool m_allowFiles;
    mutable std::mutex m_mutex;
    std::vector<std::string> m_refusals, m_problems;
};

/// Finds texture images beyond the budget in a graph already read (images
/// embedded in the scene file itself never pass through ImageGuard).
class OversizeImageFinder : public osg::NodeVisitor {
public:
    explicit OversizeImageFinder(size_t maxTexels) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_maxTexels(maxTexels) {}
    void apply(osg::Node& node) override {
        check(node.getStateSet());
        traverse(node);
    }
    void apply(osg::Drawable& d) override { check(d.getStateSet()); }
    std::string found;

private:
    void check(const osg::StateSet* ss) {
        if (!found.empty()) return;
        forEachTextureImage(ss, [&](const osg::Image* img) {
            size_t n = size_t(std::max(img->s(), 0)) * size_t(std::max(img->t(), 0)) * size_t(std::max(img->r(), 1));
            if (n <= m_maxTexels) return true;
            std::string name = img->getFileName().empty() ? "<embedded>" : img->getFileName();
            found = "texture image '" + name + "' is " + std::to_string(img->s()) + "x" + std::to_string(img->t()) +
                    ", beyond the budget of " + std::to_string(m_maxTexels) + " texels";
            return false;
        });
    }
    size_t m_maxTexels;
};

std::string readFailure(const osgDB::ReaderWriter::ReadResult& rr) {
    std::string why = rr.message();
    if (!why.empty()) return why;
    switch (rr.status()) {
        case osgDB::ReaderWriter::ReadResult::FILE_NOT_HANDLED:
            return "the reader did not handle it";
        case osgDB::ReaderWriter::ReadResult::FILE_NOT_FOUND:
            return "file not found";
        case osgDB::ReaderWriter::ReadResult::ERROR_IN_READING_FILE:
            return "error while reading";
        default:
            return "it holds no scene graph";
    }
}

/// Puts a callback on osgDB's registry for as long as it lives: plugins that
/// read without passing their options on meet the load's policy too.
struct RegistryCallbackScope {
    osg::ref_ptr<osgDB::ReadFileCallback> previous;
    explicit RegistryCallbackScope(osgDB::ReadFileCallback* cb)
        : previous(osgDB::Registry::instance()->getReadFileCallback()) {
        osgDB::Registry::instance()->setReadFileCallback(cb);
    }
    ~RegistryCallbackScope() { osgDB::Registry::instance()->setReadFileCallback(previous.get()); }
};

/// The osgDB read itself, shared by the child process and the in-process
/// path. Throws specula::Error; lets std::bad_alloc through.
osg::ref_ptr<osg::Node> readWithOsg(const std::string& path, const LoadOptions& o, std::vector<std::string>& warnings,
                                    LoadReport& report) {
    osg::ref_ptr<ImageGuard> guard = new ImageGuard(o.maxImageTexels, true, rulesForScene(path, o.allowExternalRefs));
    osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
    options->setReadFileCallback(guard.get());
    RegistryCallbackScope registryPolicy(guard.get());
    osgDB::ReaderWriter::ReadResult rr = osgDB::Registry::instance()->readNode(path, options.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    std::vector<std::string> refused = guard->refusals();
    if (!refused.empty()) throw Error(path + ": " + refused.front());
    if (!node) throw Error(path + ": OSG could not read the scene: " + readFailure(rr));
    checkGraphStructure(node.get(), path);  // before any recursive traversal
    // ProxyNode and PagedLOD children read now, with the policy: nothing
    // downstream (the .osgb stream back, extraction, the viewer) reads files.
    node = resolveExternalChildren(node.get(), *guard, options.get(), path, report.scripts);
    checkGraphStructure(node.get(), path);
    OversizeImageFinder finder(o.maxImageTexels);
    node->accept(finder);
    refused = guard->refusals();
    if (!refused.empty()) throw Error(path + ": " + refused.front());
    if (!finder.found.empty()) throw Error(path + ": " + finder.found);
    for (const auto& p : guard->problems()) warnings.push_back(path + ": " + p);
    report.references = guard->references();
    for (const auto& p : referenceProblems(path, report.references)) warnings.push_back(p);
    return node;
}

// ---- the child process -----------------------------------------------------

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

/// One message to the parent: a kind letter ('W' warning, 'E' error), the
/// text, a NUL.
void sendMessage(int fd, char kind, const std::string& text) {
    std::string m(1, kind);
    m += text;
    m.push_back('\0');
    writeAll(fd, m);
}

size_t currentAddressSpace() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.compare(0, 7, "VmSize:") == 0) return size_t(std::strtoull(line.c_str() + 7, nullptr, 10)) * 1024;
    return 0;
}

// ---- the loader process -----------------------------------------------------
//
// Each file is read in a worker process forked from the loader process: a
// helper started once per program and kept (a fork server). A fork copies
// only the calling thread, so a forked copy of a busy multi-threaded process
// may inherit locks held by threads that do not exist in it (the
// allocator's, the sanitizers', OSG's registry mutexes, TBB's) and may only
// make async-signal-safe calls; reading a file with osgDB is far from that.
// The loader process runs nothing on other threads (its only other threads
// are the idle pool that log4cplus, linked in through OpenImageIO, starts in
// every process at load time), so its forks are safe. It is this program
// started afresh: a fork and an immediate exec of /proc/self/exe in loader
// mode, recognised by an environment marker and an argument before main()
// runs. That costs one program start (~0.4 s here, mostly dynamic linking
// of OpenImageIO's dependencies), once per process.
//
// Protocol over a SOCK_SEQPACKET socket pair: a request is one message
// "cwd\0path\0ext\0budget\0texels\0allow-external" carrying the result file's and the
// message pipe's descriptors (SCM_RIGHTS); the loader process answers
// "P<pid>" once the worker runs (or "F<errno>" if it could not fork) and
// "S<wait status> <max RSS in kB>" when the worker has ended.
constexpr const char* kServerMarkerEnv = "SPECULA_LOADER_CHILD";
constexpr const char* kServerMarkerArg = "--specula-loader-server";
// How long the parent waits for each of the loader process's answers (it
// answers at once; the read itself has its own timeout).
constexpr int kLoaderReplyMs = 60000;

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

[[noreturn]] void childMain(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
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
        osg::ref_ptr<osg::Node> node = readWithOsg(path, o, warnings, report);
        for (const auto& w : warnings) sendMessage(msgFd, 'W', w);
        for (const auto& r : report.references) sendMessage(msgFd, 'R', encodeReference(r));
        for (const auto& c : report.scripts) sendMessage(msgFd, 'C', encodeScript(c));
        osgDB::ReaderWriter* rw = osgDB::Registry::instance()->getReaderWriterForExtension("osgb");
        if (!rw) throw Error(path + ": OSG has no .osgb writer to pass the scene back from the loader process");
        osg::ref_ptr<osgDB::Options> wo = new osgDB::Options("WriteImageHint=IncludeData");
        // The binary writer seeks back to fill in block sizes, so it writes
        // to a file (unlinked, shared with the parent), not to a pipe.
        __gnu_cxx::stdio_filebuf<char> buf(dataFd, std::ios::out | std::ios::binary);
        std::ostream os(&buf);
        errno = 0;
        osgDB::ReaderWriter::WriteResult wr = rw->writeNode(*node, os, wo.get());
        os.flush();
        if (!wr.success() || !os.good())
            throw Error(path + ": could not pass the scene back from the loader process: " +
                        (errno                  ? std::string(std::strerror(errno))
                         : wr.message().empty() ? std::string("the .osgb writer failed")
                                                : wr.message()));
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

bool parseSize(const char* s, size_t& out) {
    if (!s || !*s) return false;
    char* end = nullptr;
    errno = 0;
    unsigned long long v = std::strtoull(s, &end, 10);
    if (errno || *end) return false;
    out = size_t(v);
    return true;
}

bool sendPacket(int sock, const std::string& m, const int* fds = nullptr, int nfds = 0) {
    iovec iov{const_cast<char*>(m.data()), m.size()};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    alignas(cmsghdr) char control[CMSG_SPACE(2 * sizeof(int))] = {};
    if (nfds > 0) {
        msg.msg_control = control;
        msg.msg_controllen = CMSG_SPACE(size_t(nfds) * sizeof(int));
        cmsghdr* c = CMSG_FIRSTHDR(&msg);
        c->cmsg_level = SOL_SOCKET;
        c->cmsg_type = SCM_RIGHTS;
        c->cmsg_len = CMSG_LEN(size_t(nfds) * sizeof(int));
        std::memcpy(CMSG_DATA(c), fds, size_t(nfds) * sizeof(int));
    }
    for (;;) {
        ssize_t n = ::sendmsg(sock, &msg, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        return n == ssize_t(m.size());
    }
}

/// One message (and up to two descriptors). Returns its length, 0 at end of
/// stream, -1 on error.
ssize_t recvPacket(int sock, std::string& m, int* fds = nullptr, int* nfds = nullptr) {
    char buf[16384];
    iovec iov{buf, sizeof buf};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    alignas(cmsghdr) char control[CMSG_SPACE(2 * sizeof(int))] = {};
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    ssize_t n;
    do n = ::recvmsg(sock, &msg, MSG_CMSG_CLOEXEC);
    while (n < 0 && errno == EINTR);
    if (nfds) *nfds = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_RIGHTS) {
            int k = int((c->cmsg_len - CMSG_LEN(0)) / sizeof(int));
            for (int i = 0; i < k; ++i) {
                int fd;
                std::memcpy(&fd, CMSG_DATA(c) + size_t(i) * sizeof(int), sizeof fd);
                if (fds && nfds && *nfds < 2)
                    fds[(*nfds)++] = fd;
                else
                    ::close(fd);
            }
        }
    if (n > 0) m.assign(buf, size_t(n));
    return n;
}

/// stdin from /dev/null, stdout onto stderr (OSG's notices go to stdout, and
/// verbs print JSON there), and no other inherited descriptor but `keep`: an
/// inherited pipe end would keep its reader waiting for an end of file for
/// as long as this process lives. Async-signal-safe.
void detachDescriptors(int keep) {
    int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull >= 0) {
        ::dup2(devnull, 0);
        if (devnull != 0) ::close(devnull);
    }
    ::dup2(2, 1);
    if (keep > 3) ::close_range(3, unsigned(keep - 1), 0);
    ::close_range(unsigned(keep + 1), ~0u, 0);
}

[[noreturn]] void serverMain(int sock) {
    for (;;) {
        std::string rq;
        int fds[2] = {-1, -1}, nfds = 0;
        ssize_t n = recvPacket(sock, rq, fds, &nfds);
        if (n <= 0) ::_exit(0);  // the program closed its end (or ended)
        std::vector<std::string> f;
        for (size_t at = 0; at <= rq.size();) {
            size_t end = rq.find('\0', at);
            if (end == std::string::npos) end = rq.size();
            f.push_back(rq.substr(at, end - at));
            at = end + 1;
        }
        size_t budget = 0, texels = 0;
        if (nfds != 2 || f.size() != 6 || !parseSize(f[3].c_str(), budget) || !parseSize(f[4].c_str(), texels)) {
            for (int i = 0; i < nfds; ++i) ::close(fds[i]);
            sendPacket(sock, "F" + std::to_string(EINVAL));
            continue;
        }
        pid_t pid = ::fork();
        if (pid == 0) {
            ::close(sock);
            if (::chdir(f[0].c_str()) != 0) {
                sendMessage(fds[1], 'E',
                            f[1] + ": cannot start the loader: cannot enter the working folder " + f[0] + ": " +
                                std::strerror(errno));
                ::_exit(2);
            }
            LoadOptions o;
            o.maxImageTexels = texels;
            o.allowExternalRefs = f[5] == "1";
            childMain(f[1], f[2], o, budget, fds[0], fds[1]);
        }
        const int forkErrno = errno;
        ::close(fds[0]);
        ::close(fds[1]);  // the worker holds the pipe: its exit ends the parent's read
        if (pid < 0) {
            sendPacket(sock, "F" + std::to_string(forkErrno));
            continue;
        }
        sendPacket(sock, "P" + std::to_string(pid));
        int status = 0;
        struct rusage ru {};
        while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
        }
        sendPacket(sock, "S" + std::to_string(status) + " " + std::to_string(ru.ru_maxrss));
    }
}

/// The loader process's entry when started by exec, run by the C runtime
/// before main() (glibc passes argc, argv and envp to constructors). In any
/// other process the marker is absent and it returns at once.
__attribute__((constructor)) void loaderProcessEntry(int argc, char** argv, char**) {
    const char* marker = std::getenv(kServerMarkerEnv);
    if (!marker || std::strcmp(marker, "1") != 0 || argc < 2 || std::strcmp(argv[1], kServerMarkerArg) != 0) return;
    ::unsetenv(kServerMarkerEnv);
    size_t sock = 0;
    struct stat st {};
    if (argc != 3 || !parseSize(argv[2], sock) || sock > 1u << 20 || ::fstat(int(sock), &st) != 0 ||
        !S_ISSOCK(st.st_mode)) {
        std::fprintf(stderr, "specula loader process: malformed arguments (it is started by the program itself)\n");
        ::_exit(5);
    }
    ::fcntl(int(sock), F_SETFD, FD_CLOEXEC);
    serverMain(int(sock));
}

/// This program's connection to its loader process.
struct LoaderServer {
    pid_t pid = -1;
    int sock = -1;
    pid_t owner = -1;  // the process that started it (a forked copy of us must start its own)
};

LoaderServer& loaderServer() {
    static LoaderServer s;
    return s;
}

void stopServer(LoaderServer& s, bool kill) {
    if (s.owner != ::getpid()) {  // inherited through a fork: not ours to stop
        if (s.sock >= 0) ::close(s.sock);
        s = LoaderServer{};
        return;
    }
    if (s.sock >= 0) ::close(s.sock);  // a live loader process ends on this
    if (s.pid > 0) {
        if (kill) ::kill(s.pid, SIGKILL);
        while (::waitpid(s.pid, nullptr, 0) < 0 && errno == EINTR) {
        }
    }
    s = LoaderServer{};
}

std::string& loaderExecutable() {
    static std::string exe;
    return exe;
}

void startServer(LoaderServer& s, const std::string& path) {
    const std::string exe = loaderExecutable().empty() ? std::string("/proc/self/exe") : loaderExecutable();
    if (exe != "/proc/self/exe" && ::access(exe.c_str(), X_OK) != 0)
        throw Error(path + ": cannot start the loader process: " + exe + " is not an executable");
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0)
        throw Error(path + ": cannot start the loader process: " + std::strerror(errno));
    // Everything the exec needs is made before the fork: the copy calls only
    // async-signal-safe functions.
    const std::string sockArg = std::to_string(sv[1]);
    const char* argv[] = {"specula-loader", kServerMarkerArg, sockArg.c_str(), nullptr};
    const std::string markerEntry = std::string(kServerMarkerEnv) + "=1";
    std::vector<const char*> env;
    for (char** e = environ; e && *e; ++e)
        if (std::strncmp(*e, kServerMarkerEnv, std::strlen(kServerMarkerEnv)) != 0) env.push_back(*e);
    env.push_back(markerEntry.c_str());
    env.push_back(nullptr);

    std::fflush(nullptr);  // nothing buffered is written twice
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(sv[0]);
        detachDescriptors(sv[1]);
        ::fcntl(sv[1], F_SETFD, 0);  // survives the exec
        ::execve(exe.c_str(), const_cast<char* const*>(argv), const_cast<char* const*>(env.data()));
        ::_exit(127);  // the parent sees the socket close
    }
    const int forkErrno = errno;
    ::close(sv[1]);
    if (pid < 0) {
        ::close(sv[0]);
        throw Error(path + ": cannot start the loader process: " + std::strerror(forkErrno));
    }
    s.pid = pid;
    s.sock = sv[0];
    s.owner = ::getpid();
}

/// Waits up to `ms` for one message from the loader process: 1 got it, 0
/// timed out, -1 the loader process is gone.
int awaitReply(int sock, std::string& m, int ms) {
    pollfd pfd{sock, POLLIN, 0};
    for (;;) {
        int r = ::poll(&pfd, 1, ms);
        if (r < 0 && errno == EINTR) continue;
        if (r == 0) return 0;
        if (r < 0) return -1;
        return recvPacket(sock, m) > 0 ? 1 : -1;
    }
}

// ---- the parent ------------------------------------------------------------

/// Refuses every file osgDB would open while the parent reads the child's
/// stream: all it needs is in that stream (images embedded).
class NoFiles : public osgDB::ReadFileCallback {
public:
    using RR = osgDB::ReaderWriter::ReadResult;
    RR openArchive(const std::string&, osgDB::ReaderWriter::ArchiveStatus, unsigned int,
                   const osgDB::Options*) override {
        return RR(RR::FILE_NOT_HANDLED);
    }
    RR readObject(const std::string&, const osgDB::Options*) override { return RR(RR::FILE_NOT_HANDLED); }
    RR readImage(const std::string&, const osgDB::Options*) override { return RR(RR::FILE_NOT_HANDLED); }
    RR readHeightField(const std::string&, const osgDB::Options*) override { return RR(RR::FILE_NOT_HANDLED); }
    RR readNode(const std::string&, const osgDB::Options*) override { return RR(RR::FILE_NOT_HANDLED); }
    RR readShader(const std::string&, const osgDB::Options*) override { return RR(RR::FILE_NOT_HANDLED); }
};

/// An istream buffer over bytes already in memory (no copy).
class MemInBuf : public std::streambuf {
public:
    MemInBuf(const char* data, size_t size) {
        char* p = const_cast<char*>(data);
        setg(p, p, p + size);
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        char* target = dir == std::ios_base::beg   ? eback() + off
                       : dir == std::ios_base::cur ? gptr() + off
                                                   : egptr() + off;
        if (target < eback() || target > egptr()) return pos_type(off_type(-1));
        setg(eback(), target, egptr());
        return pos_type(target - eback());
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

std::string signalDescription(int sig) {
    const char* abbrev = sigabbrev_np(sig);
    return "signal " + std::to_string(sig) + (abbrev ? std::string(", SIG") + abbrev : std::string());
}

size_t defaultBudget() {
    long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    size_t half = pages > 0 && pageSize > 0 ? size_t(pages) * size_t(pageSize) / 2 : 0;
    const size_t cap = size_t(8) << 30;
    return half ? std::min(half, cap) : cap;
}

osg::ref_ptr<osg::Node> isolatedRead(const std::string& path, const std::string& ext, const LoadOptions& o,
                                     std::vector<std::string>& warnings, LoadReport& report) {
    // The parent reads what the child sends with the .osgb plugin: fail
    // before starting a child if there is none.
    osgDB::ReaderWriter* osgb = osgDB::Registry::instance()->getReaderWriterForExtension("osgb");
    if (!osgb) throw Error(path + ": OSG has no .osgb plugin, which the guarded loader needs");
    const size_t budget = o.memoryBudgetBytes ? o.memoryBudgetBytes : defaultBudget();
    // One guarded load at a time (the caller, loadSceneFile, already holds
    // osgDbMutex(); taken again here for any other caller).
    std::lock_guard<std::recursive_mutex> oneAtATime(osgDbMutex());

    // The child's result goes to an unlinked temporary file: nothing is left
    // behind whatever happens to either process.
    std::string tmpDir = std::getenv("TMPDIR") && *std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
    std::string tmpl = tmpDir + "/specula-load-XXXXXX";
    int dataFd = ::mkostemp(&tmpl[0], O_CLOEXEC);
    if (dataFd < 0)
        throw Error(path + ": cannot start the loader: no temporary file in " + tmpDir + ": " + std::strerror(errno));
    ::unlink(tmpl.c_str());
    struct FdCloser {
        int fd;
        ~FdCloser() {
            if (fd >= 0) ::close(fd);
        }
    } dataGuard{dataFd};
    char cwdBuf[4096];
    if (!::getcwd(cwdBuf, sizeof cwdBuf))
        throw Error(path + ": cannot start the loader: the working folder is unknown: " + std::strerror(errno));
    std::string request = std::string(cwdBuf) + '\0' + path + '\0' + ext + '\0' + std::to_string(budget) + '\0' +
                          std::to_string(o.maxImageTexels) + '\0' + (o.allowExternalRefs ? "1" : "0");

    // Hand the request to the loader process; start it (again) if there is
    // none or it has gone (killed from outside, say), once.
    LoaderServer& server = loaderServer();
    int msgPipe[2] = {-1, -1};
    pid_t pid = -1;
    std::string reply;
    for (int attempt = 0; attempt < 2 && pid < 0; ++attempt) {
        if (server.sock >= 0 && server.owner != ::getpid()) stopServer(server, false);
        if (server.sock < 0) startServer(server, path);
        if (::pipe2(msgPipe, O_CLOEXEC) != 0) throw Error(path + ": cannot start the loader: " + std::strerror(errno));
        const int fds[2] = {dataFd, msgPipe[1]};
        bool sent = sendPacket(server.sock, request, fds, 2);
        ::close(msgPipe[1]);  // the worker's copy is the one that counts
        int got = sent ? awaitReply(server.sock, reply, kLoaderReplyMs) : -1;
        if (got == 1 && reply[0] == 'P') {
            size_t v = 0;
            if (parseSize(reply.c_str() + 1, v)) pid = pid_t(v);
        }
        if (pid < 0) {
            ::close(msgPipe[0]);
            if (got == 1 && reply[0] == 'F') {
                size_t e = 0;
                parseSize(reply.c_str() + 1, e);
                throw Error(path + ": cannot start the loader process: " + std::strerror(int(e)));
            }
            // Gone, or not answering: replace it.
            stopServer(server, true);
            if (attempt == 1)
                throw Error(path +
                            ": cannot start the loader process: this program (/proc/self/exe) did not "
                            "start in loader mode");
        }
    }

    // Read the messages until the child closes its end (it exits) or the
    // time is up.
    std::string messages;
    bool timedOut = false;
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(std::max(o.timeoutSeconds, 0.001)));
    pollfd pfd{msgPipe[0], POLLIN, 0};
    char chunk[4096];
    for (;;) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        if (left <= 0) {
            timedOut = true;
            break;
        }
        int r = ::poll(&pfd, 1, int(std::min<long long>(left, 1000)));
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) break;
        if (r == 0) continue;
        ssize_t n = ::read(msgPipe[0], chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        messages.append(chunk, size_t(n));
    }
    if (timedOut) ::kill(pid, SIGKILL);
    ::close(msgPipe[0]);
    // The worker's end, as its parent (the loader process) saw it.
    int status = 0;
    size_t maxRssKb = 0;
    {
        int got = awaitReply(server.sock, reply, kLoaderReplyMs);
        std::istringstream in(got == 1 && reply[0] == 'S' ? reply.substr(1) : std::string());
        if (!(in >> status >> maxRssKb)) {
            stopServer(server, true);
            throw Error(path + ": the loader process ended before it reported how the read went");
        }
    }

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

    osg::ref_ptr<osgDB::Options> ro = new osgDB::Options;
    ro->setReadFileCallback(new NoFiles);
    ::lseek(dataFd, 0, SEEK_SET);
    dataGuard.fd = -1;
    __gnu_cxx::stdio_filebuf<char> buf(dataFd, std::ios::in | std::ios::binary);  // closes dataFd
    std::istream in(&buf);
    osgDB::ReaderWriter::ReadResult rr = osgb->readNode(in, ro.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    if (!node) throw Error(path + ": could not take over the scene from the loader process: " + readFailure(rr));
    // The worker removed them; whatever it sent, none stays to be run here.
    stripScriptCallbacks(node.get(), report.scripts);
    return node;
}

double envNumber(const char* name, double fallback) {
    const char* v = std::getenv(name);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    double x = std::strtod(v, &end);
    return (end && *end == '\0' && x > 0) ? x : fallback;
}

}  // namespace

LoadOptions defaultLoadOptions() {
    LoadOptions o;
    if (const char* v = std::getenv("SPECULA_LOAD_IN_PROCESS")) o.isolate = !(v[0] == '1' && v[1] == '\0');
    o.allowExternalRefs = allowExternalRefsDefault();
    o.timeoutSeconds = envNumber("SPECULA_LOAD_TIMEOUT", o.timeoutSeconds);
    o.memoryBudgetBytes = size_t(envNumber("SPECULA_LOAD_MEMORY_MB", 0) * 1024 * 1024);
    return o;
}

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path) {
    return loadSceneFile(path, defaultLoadOptions());
}

std::atomic<bool>& allowExternalRefsFlag() {
    static std::atomic<bool> allow{false};
    return allow;
}

void setAllowExternalRefsDefault(bool allow) {
    allowExternalRefsFlag() = allow;
}
bool allowExternalRefsDefault() {
    return allowExternalRefsFlag();
}
void setLoaderExecutable(const std::string& path) {
    loaderExecutable() = path;
}

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path, const LoadOptions& options,
                                      std::vector<std::string>* warnings, LoadReport* report) {
    // Every osgDB use of a load (the reader lookup, the child's start, reading the
    // child's result) under one lock: see osgDbMutex().
    std::lock_guard<std::recursive_mutex> osgDb(osgDbMutex());
    installRegistryPolicy();
    std::string ext = checkSceneFile(path);
    std::vector<std::string> w;
    LoadReport r;
    osg::ref_ptr<osg::Node> node =
        options.isolate ? isolatedRead(path, ext, options, w, r) : readWithOsg(path, options, w, r);
    if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
    if (report) *report = std::move(r);
    return node;
}

osg::ref_ptr<osg::Node> readSceneFromMemory(const std::string& bytes, const std::string& extension,
                                            const std::string& name) {
    std::lock_guard<std::recursive_mutex> osgDb(osgDbMutex());
    installRegistryPolicy();
    std::string refused = sceneFormatRefusal("x." + extension);
    if (!refused.empty()) throw Error(name + ": refused: " + refused);
    osgDB::ReaderWriter* rw = osgDB::Registry::instance()->getReaderWriterForExtension(extension);
    if (!rw) throw Error(name + ": OSG has no reader for '." + extension + "' files");
    osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
    // A mutated file may name /dev/stdin or a FIFO as a texture: read nothing external.
    options->setReadFileCallback(new NoFiles);
    MemInBuf buf(bytes.data(), bytes.size());
    std::istream in(&buf);
    osgDB::ReaderWriter::ReadResult rr;
    try {
        rr = rw->readNode(in, options.get());
    } catch (const std::exception& e) {
        // OSG's serializers index vectors with at() on corrupt input.
        throw Error(name + ": the OSG reader for '." + extension + "' failed with an uncaught exception: " + e.what());
    }
    osg::ref_ptr<osg::Node> node = rr.getNode();
    if (!node) throw Error(name + ": OSG could not read the scene: " + readFailure(rr));
    checkGraphStructure(node.get(), name);
    return node;
}

}  // namespace specula
