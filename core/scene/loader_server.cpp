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
//
// This file: the loader process's side (serverMain, started before main()
// by loaderProcessEntry) and the program's connection to it (LoaderServer).
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/base/error.h"
#include "core/scene/loader_parts.h"

namespace specula::loading {

namespace {

constexpr const char* kServerMarkerEnv = "SPECULA_LOADER_CHILD";
constexpr const char* kServerMarkerArg = "--specula-loader-server";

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
            workerMain(f[1], f[2], o, budget, fds[0], fds[1]);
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

}  // namespace

bool parseSize(const char* s, size_t& out) {
    if (!s || !*s) return false;
    char* end = nullptr;
    errno = 0;
    unsigned long long v = std::strtoull(s, &end, 10);
    if (errno || *end) return false;
    out = size_t(v);
    return true;
}

bool sendPacket(int sock, const std::string& m, const int* fds, int nfds) {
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

}  // namespace specula::loading
