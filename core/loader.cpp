#include "core/loader.h"

#include "core/error.h"
#include "core/extract.h"

#include <OpenImageIO/imageio.h>
#include <osg/NodeVisitor>
#include <osg/Texture>
#include <osgDB/Callbacks>
#include <osgDB/FileNameUtils>
#include <osgDB/FileUtils>
#include <osgDB/ReadFile>
#include <osgDB/Registry>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unordered_set>
#include <cxxabi.h>
#include <ext/stdio_filebuf.h>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <mutex>
#include <new>
#include <ostream>
#include <poll.h>
#include <streambuf>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <typeinfo>
#include <unistd.h>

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

std::string megabytes(size_t bytes) { return std::to_string((bytes + (1u << 19)) >> 20) + " MB"; }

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

std::string readerName(const std::string& ext) { return "the OSG reader for '." + ext + "'"; }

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

/// Sits between osgDB and every image file the scene refers to: refuses
/// images whose header says they are beyond the texel budget before any
/// plugin allocates them, and records images that could not be read.
class ImageGuard : public osgDB::ReadFileCallback {
public:
    ImageGuard(size_t maxTexels, bool allowFiles) : m_maxTexels(maxTexels), m_allowFiles(allowFiles) {}

    osgDB::ReaderWriter::ReadResult readImage(const std::string& file, const osgDB::Options* options) override {
        using RR = osgDB::ReaderWriter::ReadResult;
        if (!m_allowFiles) {
            note(m_problems, "texture image '" + file + "' not read (external files are not read here)");
            return RR(RR::FILE_NOT_HANDLED);
        }
        std::string found = osgDB::findDataFile(file, options);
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
        RR rr = osgDB::ReadFileCallback::readImage(file, options);
        if (!rr.getImage()) {
            std::string why = rr.message().empty() ? std::string() : ": " + rr.message();
            note(m_problems, "texture image '" + file + "' " +
                                 (found.empty() ? "was not found" : "could not be read" + why));
        }
        return rr;
    }
    // Nested scene files (ProxyNode, PagedLOD) go through the same budget
    // only in the sense that they are read with these options; they are
    // not refused.

    std::vector<std::string> refusals() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_refusals;
    }
    std::vector<std::string> problems() const {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_problems;
    }

private:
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
    explicit OversizeImageFinder(size_t maxTexels)
        : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_maxTexels(maxTexels) {}
    void apply(osg::Node& node) override {
        check(node.getStateSet());
        traverse(node);
    }
    void apply(osg::Drawable& d) override { check(d.getStateSet()); }
    std::string found;

private:
    void check(const osg::StateSet* ss) {
        if (!ss || !found.empty()) return;
        for (const auto& unit : ss->getTextureAttributeList())
            for (const auto& attr : unit) {
                const osg::Texture* tex = attr.second.first.valid() ? attr.second.first->asTexture() : nullptr;
                for (unsigned i = 0; tex && i < tex->getNumImages(); ++i) {
                    const osg::Image* img = tex->getImage(i);
                    if (!img) continue;
                    size_t n = size_t(std::max(img->s(), 0)) * size_t(std::max(img->t(), 0)) *
                               size_t(std::max(img->r(), 1));
                    if (n > m_maxTexels) {
                        std::string name = img->getFileName().empty() ? "<embedded>" : img->getFileName();
                        found = "texture image '" + name + "' is " + std::to_string(img->s()) + "x" +
                                std::to_string(img->t()) + ", beyond the budget of " + std::to_string(m_maxTexels) +
                                " texels";
                        return;
                    }
                }
            }
    }
    size_t m_maxTexels;
};

std::string readFailure(const osgDB::ReaderWriter::ReadResult& rr) {
    std::string why = rr.message();
    if (!why.empty()) return why;
    switch (rr.status()) {
    case osgDB::ReaderWriter::ReadResult::FILE_NOT_HANDLED: return "the reader did not handle it";
    case osgDB::ReaderWriter::ReadResult::FILE_NOT_FOUND: return "file not found";
    case osgDB::ReaderWriter::ReadResult::ERROR_IN_READING_FILE: return "error while reading";
    default: return "it holds no scene graph";
    }
}

/// The osgDB read itself, shared by the child process and the in-process
/// path. Throws specula::Error; lets std::bad_alloc through.
osg::ref_ptr<osg::Node> readWithOsg(const std::string& path, const LoadOptions& o, std::vector<std::string>& warnings) {
    osg::ref_ptr<ImageGuard> guard = new ImageGuard(o.maxImageTexels, true);
    osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
    options->setReadFileCallback(guard.get());
    osgDB::ReaderWriter::ReadResult rr = osgDB::Registry::instance()->readNode(path, options.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    std::vector<std::string> refused = guard->refusals();
    if (!refused.empty()) throw Error(path + ": " + refused.front());
    if (!node) throw Error(path + ": OSG could not read the scene: " + readFailure(rr));
    checkGraphStructure(node.get(), path);  // before any recursive traversal
    OversizeImageFinder finder(o.maxImageTexels);
    node->accept(finder);
    if (!finder.found.empty()) throw Error(path + ": " + finder.found);
    for (const auto& p : guard->problems()) warnings.push_back(path + ": " + p);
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

[[noreturn]] void childMain(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
                            int dataFd, int msgFd) {
    // Nothing of the reader's may reach our stdout (verbs print JSON there):
    // OSG's notices go to stdout by default.
    ::dup2(2, 1);
    struct rlimit noCore {0, 0};
    ::setrlimit(RLIMIT_CORE, &noCore);
#ifndef SPECULA_SANITIZED
    // The child inherits the parent's address space, so the limit is what
    // it has plus the budget.
    if (size_t have = currentAddressSpace()) {
        struct rlimit as {rlim_t(have + budget), rlim_t(have + budget)};
        ::setrlimit(RLIMIT_AS, &as);
    }
#endif
    int code = 0;
    try {
        std::vector<std::string> warnings;
        osg::ref_ptr<osg::Node> node = readWithOsg(path, o, warnings);
        for (const auto& w : warnings) sendMessage(msgFd, 'W', w);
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
                        (errno ? std::string(std::strerror(errno))
                               : wr.message().empty() ? std::string("the .osgb writer failed") : wr.message()));
    } catch (const Error& e) {
        sendMessage(msgFd, 'E', e.what());
        code = 2;
    } catch (const std::bad_alloc&) {
        sendMessage(msgFd, 'E', path + ": " + readerName(ext) + " ran out of memory (the loader's budget is " +
                                    megabytes(budget) + "; raise SPECULA_LOAD_MEMORY_MB if the file is sound)");
        code = 3;
    } catch (const std::exception& e) {
        sendMessage(msgFd, 'E', path + ": " + readerName(ext) + " failed with an uncaught " +
                                    demangledTypeName(typeid(e)) + ": " + e.what());
        code = 2;
    } catch (...) {
        sendMessage(msgFd, 'E', path + ": " + readerName(ext) + " failed with an uncaught exception of unknown type");
        code = 2;
    }
    // _exit: no atexit handlers, static destructors or stdio flushes of the
    // parent's state copied into this process.
    ::_exit(code);
}

// ---- the parent ------------------------------------------------------------

/// Refuses every file osgDB would open while the parent reads the child's
/// stream: all it needs is in that stream (images embedded).
class NoFiles : public osgDB::ReadFileCallback {
public:
    using RR = osgDB::ReaderWriter::ReadResult;
    RR openArchive(const std::string&, osgDB::ReaderWriter::ArchiveStatus, unsigned int, const osgDB::Options*) override {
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
        char* target = dir == std::ios_base::beg ? eback() + off : dir == std::ios_base::cur ? gptr() + off : egptr() + off;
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
                                     std::vector<std::string>& warnings) {
    // Load the .osgb plugin here, before forking, so the child does not
    // dlopen after a fork and the parent can read what it sends.
    osgDB::ReaderWriter* osgb = osgDB::Registry::instance()->getReaderWriterForExtension("osgb");
    if (!osgb) throw Error(path + ": OSG has no .osgb plugin, which the guarded loader needs");
    const size_t budget = o.memoryBudgetBytes ? o.memoryBudgetBytes : defaultBudget();
    // One guarded load at a time, and no other osgDB use in this process
    // while it forks: a fork copies only the calling thread, so another thread
    // inside osgDB (holding the registry's plugin or wrapper mutexes) at the
    // moment of the fork would leave the child deadlocked on them. The caller
    // (loadSceneFile) already holds osgDbMutex(); taken again here for any
    // other caller.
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
    int msgPipe[2];
    if (::pipe2(msgPipe, O_CLOEXEC) != 0) throw Error(path + ": cannot start the loader: " + std::strerror(errno));
    std::fflush(nullptr);  // so the child's copy of stdio buffers is empty
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(msgPipe[0]);
        childMain(path, ext, o, budget, dataFd, msgPipe[1]);
    }
    int forkErrno = errno;
    ::close(msgPipe[1]);
    if (pid < 0) {
        ::close(msgPipe[0]);
        throw Error(path + ": cannot start the loader process: " + std::strerror(forkErrno));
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
    int status = 0;
    struct rusage ru {};
    while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }

    std::string error;
    for (size_t at = 0; at < messages.size();) {
        size_t end = messages.find('\0', at);
        if (end == std::string::npos) end = messages.size();
        char kind = messages[at];
        std::string text = messages.substr(at + 1, end - at - 1);
        if (kind == 'W') warnings.push_back(text);
        else if (kind == 'E' && error.empty()) error = text;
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
        size_t peak = size_t(ru.ru_maxrss) * 1024;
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
    if (!node)
        throw Error(path + ": could not take over the scene from the loader process: " + readFailure(rr));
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
    o.timeoutSeconds = envNumber("SPECULA_LOAD_TIMEOUT", o.timeoutSeconds);
    o.memoryBudgetBytes = size_t(envNumber("SPECULA_LOAD_MEMORY_MB", 0) * 1024 * 1024);
    return o;
}

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path) { return loadSceneFile(path, defaultLoadOptions()); }

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path, const LoadOptions& options,
                                      std::vector<std::string>* warnings) {
    // Every osgDB use of a load (the reader lookup, the fork, reading the
    // child's result) under one lock: see osgDbMutex().
    std::lock_guard<std::recursive_mutex> osgDb(osgDbMutex());
    std::string ext = checkSceneFile(path);
    std::vector<std::string> w;
    osg::ref_ptr<osg::Node> node = options.isolate ? isolatedRead(path, ext, options, w) : readWithOsg(path, options, w);
    if (warnings) warnings->insert(warnings->end(), w.begin(), w.end());
    return node;
}

osg::ref_ptr<osg::Node> readSceneFromMemory(const std::string& bytes, const std::string& extension,
                                            const std::string& name) {
    std::lock_guard<std::recursive_mutex> osgDb(osgDbMutex());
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

void checkGraphStructure(osg::Node* root, const std::string& file) {
    if (!root) return;
    struct Frame {
        osg::Group* group;
        unsigned next;
    };
    std::vector<Frame> stack;
    std::unordered_set<const osg::Node*> onPath;
    size_t instances = 1;
    std::string cycle;  // the first cycle found
    auto where = [&](osg::Node* last) {
        osg::NodePath p;
        for (const Frame& f : stack) p.push_back(f.group);
        p.push_back(last);
        return file + ": " + nodePathString(p);
    };
    auto enter = [&](osg::Node* n) {
        if (osg::Group* g = n->asGroup()) {
            stack.push_back({g, 0});
            onPath.insert(g);
        }
    };
    enter(root);
    while (!stack.empty()) {
        Frame& f = stack.back();
        if (f.next >= f.group->getNumChildren()) {
            onPath.erase(f.group);
            stack.pop_back();
            continue;
        }
        osg::Node* child = f.group->getChild(f.next++);
        if (!child) continue;
        if (onPath.count(child)) {
            // Reference counts never free a cycle: cut every back edge, so
            // the refused graph is released, then say where the first was.
            if (cycle.empty())
                cycle = where(child) + ": this " + std::string(child->className()) +
                        " contains itself (the file's object references form a cycle)";
            f.group->removeChild(--f.next);
            continue;
        }
        if (stack.size() >= kMaxGraphDepth)
            throw Error(where(child) + ": nodes are nested more than " + std::to_string(kMaxGraphDepth) + " deep");
        if (++instances > kMaxGraphInstances)
            throw Error(file + ": the graph's shared subgraphs expand to more than " +
                        std::to_string(kMaxGraphInstances) + " node instances");
        enter(child);
    }
    if (!cycle.empty()) throw Error(cycle);
}

}  // namespace specula
