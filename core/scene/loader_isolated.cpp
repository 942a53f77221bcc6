// The program's side of a read in a worker process: the result file and
// the message pipe handed to the loader process (loader_server.cpp), the
// wait for the worker's messages within the timeout, and what its end means.
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <osgDB/Registry>
#include <sstream>

#include "core/base/error.h"
#include "core/scene/loader_parts.h"

namespace specula::loading {

namespace {

size_t defaultBudget() {
    long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    size_t half = pages > 0 && pageSize > 0 ? size_t(pages) * size_t(pageSize) / 2 : 0;
    const size_t cap = size_t(8) << 30;
    return half ? std::min(half, cap) : cap;
}

}  // namespace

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

    std::string error = takeMessages(messages, warnings, report);
    throwUnlessRead(path, ext, o, budget, timedOut, status, maxRssKb, error);

    dataGuard.fd = -1;  // readGraphFromWorker closes it
    return readGraphFromWorker(*osgb, dataFd, path, report.scripts);
}

}  // namespace specula::loading
