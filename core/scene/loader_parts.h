#pragma once
/// The parts of the guarded loader (core/scene/loader.h), one file a role,
/// for the loader's own files only:
///   loader.cpp           the public entry points: the checks before any read, the options, the lock
///   loader_read.cpp      the osgDB read itself, with the reference policy and the image budget
///   loader_worker.cpp    the worker process: limits, confinement, the read, the result sent back
///   loader_transfer.cpp  the graph across the process boundary (.osgb with images embedded)
///   loader_server.cpp    the loader process (a fork server) and its socket protocol
///   loader_isolated.cpp  the program's side of a read in a worker: request, wait, timeout
///   loader_messages.cpp  what the worker reports (warnings, references, errors) and how a failed read is told
#include <sys/types.h>

#include <cstddef>
#include <osg/Node>
#include <osg/ref_ptr>
#include <osgDB/Callbacks>
#include <osgDB/ReaderWriter>
#include <string>
#include <typeinfo>
#include <vector>

#include "core/scene/load_policy.h"
#include "core/scene/loader.h"

namespace specula::loading {

// ---- loader_read.cpp --------------------------------------------------------

/// The osgDB read itself, shared by the worker process and the in-process
/// path. Throws specula::Error; lets std::bad_alloc through.
osg::ref_ptr<osg::Node> readWithOsg(const std::string& path, const LoadOptions& o, std::vector<std::string>& warnings,
                                    LoadReport& report);
/// Why osgDB returned no node, in words.
std::string readFailure(const osgDB::ReaderWriter::ReadResult& rr);

/// Refuses every file osgDB would open while a stream is read that holds all
/// the scene needs (the worker's result, images embedded; a scene in memory).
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

// ---- loader_worker.cpp ------------------------------------------------------

/// The worker: reads `path` under its limits and confinement, reports over
/// `msgFd` and writes the graph to `dataFd`, then exits.
[[noreturn]] void workerMain(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
                             int dataFd, int msgFd);

// ---- loader_transfer.cpp ----------------------------------------------------

/// Writes `node` to `dataFd` as .osgb with the image data embedded (the
/// worker's side). Throws specula::Error naming `path`.
void writeGraphForParent(const osg::Node& node, int dataFd, const std::string& path);
/// Reads the worker's result from `dataFd` (rewound here; closed when done)
/// with the .osgb reader `osgb`, reading no other file, and strips any
/// script callback (appended to `scripts`; the program's side). Throws
/// specula::Error.
osg::ref_ptr<osg::Node> readGraphFromWorker(osgDB::ReaderWriter& osgb, int dataFd, const std::string& path,
                                            std::vector<ScriptCallback>& scripts);

// ---- loader_server.cpp ------------------------------------------------------

/// How long the program waits for each of the loader process's answers (it
/// answers at once; the read itself has its own timeout).
constexpr int kLoaderReplyMs = 60000;

bool parseSize(const char* s, size_t& out);
/// One message (and up to two descriptors) over the SOCK_SEQPACKET socket.
bool sendPacket(int sock, const std::string& m, const int* fds = nullptr, int nfds = 0);

/// This program's connection to its loader process.
struct LoaderServer {
    pid_t pid = -1;
    int sock = -1;
    pid_t owner = -1;  // the process that started it (a forked copy of us must start its own)
};
LoaderServer& loaderServer();
void stopServer(LoaderServer& s, bool kill);
/// The program the loader process runs: /proc/self/exe unless an embedding
/// program (the Python module) names the specula executable.
std::string& loaderExecutable();
void startServer(LoaderServer& s, const std::string& path);
/// Waits up to `ms` for one message from the loader process: 1 got it, 0
/// timed out, -1 the loader process is gone.
int awaitReply(int sock, std::string& m, int ms);

// ---- loader_isolated.cpp ----------------------------------------------------

/// Reads `path` in a worker process of the loader process.
osg::ref_ptr<osg::Node> isolatedRead(const std::string& path, const std::string& ext, const LoadOptions& o,
                                     std::vector<std::string>& warnings, LoadReport& report);

// ---- loader_messages.cpp ----------------------------------------------------

std::string megabytes(size_t bytes);
std::string demangledTypeName(const std::type_info& t);
std::string readerName(const std::string& ext);
std::string signalDescription(int sig);

/// One message to the program: a kind letter ('W' warning, 'E' error, 'R' a
/// reference, 'C' a script callback removed), the text, a NUL.
void sendMessage(int fd, char kind, const std::string& text);
/// The worker's messages, as sendMessage wrote them, into `warnings` and
/// `report`. Returns the first error ("" when none).
std::string takeMessages(const std::string& messages, std::vector<std::string>& warnings, LoadReport& report);
/// Throws the specula::Error that says how the worker's read ended when it
/// did not succeed: timed out, killed by a signal, an error it reported, a
/// non-zero exit. Returns when the read succeeded.
void throwUnlessRead(const std::string& path, const std::string& ext, const LoadOptions& o, size_t budget,
                     bool timedOut, int status, size_t maxRssKb, const std::string& error);

}  // namespace specula::loading
