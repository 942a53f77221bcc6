// The guarded loader's entry points (core/scene/loader.h): the checks
// every file passes before a reader is chosen, the options and their
// environment overrides, the one lock around osgDB, and the choice between
// a read in a worker process (loader_isolated.cpp) and one in this process
// (loader_read.cpp). The other parts: core/scene/loader_parts.h.
#include "core/scene/loader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <mutex>
#include <osgDB/FileNameUtils>
#include <osgDB/Registry>
#include <streambuf>

#include "core/base/error.h"
#include "core/scene/graph_checks.h"
#include "core/scene/load_policy.h"
#include "core/scene/loader_parts.h"

namespace specula {

std::recursive_mutex& osgDbMutex() {
    static std::recursive_mutex m;
    return m;
}

namespace {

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
    loading::loaderExecutable() = path;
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
        options.isolate ? loading::isolatedRead(path, ext, options, w, r) : loading::readWithOsg(path, options, w, r);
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
    options->setReadFileCallback(new loading::NoFiles);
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
    if (!node) throw Error(name + ": OSG could not read the scene: " + loading::readFailure(rr));
    checkGraphStructure(node.get(), name);
    return node;
}

}  // namespace specula
