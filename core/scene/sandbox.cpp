#include "core/scene/sandbox.h"

#include <fcntl.h>
#include <linux/landlock.h>
#include <seccomp.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/base/error.h"

namespace specula {

namespace {

// Rights newer than the installed kernel headers (values fixed by the kernel ABI).
constexpr unsigned long long kFsRefer = 1ULL << 13;     // ABI 2
constexpr unsigned long long kFsTruncate = 1ULL << 14;  // ABI 3
constexpr unsigned long long kFsIoctlDev = 1ULL << 15;  // ABI 5
constexpr unsigned long long kNetBindTcp = 1ULL << 0;   // ABI 4
constexpr unsigned long long kNetConnectTcp = 1ULL << 1;
constexpr unsigned long long kScopeAbstractUnix = 1ULL << 0;  // ABI 6
constexpr unsigned long long kScopeSignal = 1ULL << 1;

/// struct landlock_ruleset_attr as of ABI 6 (the kernel takes the prefix
/// its ABI knows, by size).
struct RulesetAttr {
    unsigned long long handledAccessFs;
    unsigned long long handledAccessNet;
    unsigned long long scoped;
};

constexpr unsigned long long kFsReadFile = LANDLOCK_ACCESS_FS_READ_FILE;
constexpr unsigned long long kFsReadDir = LANDLOCK_ACCESS_FS_READ_DIR;
constexpr unsigned long long kFsExecute = LANDLOCK_ACCESS_FS_EXECUTE;
constexpr unsigned long long kFsV1 = (1ULL << 13) - 1;  // the thirteen rights of ABI 1

unsigned long long fileRights() {
    return kFsReadFile | kFsExecute | LANDLOCK_ACCESS_FS_WRITE_FILE | kFsTruncate | kFsIoctlDev;
}

std::vector<std::string> splitPathList(const char* v) {
    std::vector<std::string> out;
    if (!v) return out;
    std::stringstream ss(v);
    for (std::string p; std::getline(ss, p, ':');)
        if (!p.empty()) out.push_back(p);
    return out;
}

void installSeccomp() {
    scmp_filter_ctx ctx = seccomp_init(SCMP_ACT_ALLOW);
    if (!ctx) throw Error("seccomp_init failed");
    struct Freer {
        scmp_filter_ctx c;
        ~Freer() { seccomp_release(c); }
    } freer{ctx};
    const int denied[] = {SCMP_SYS(execve),
                          SCMP_SYS(execveat),
                          SCMP_SYS(socket),
                          SCMP_SYS(socketpair),
                          SCMP_SYS(ptrace),
                          SCMP_SYS(process_vm_readv),
                          SCMP_SYS(process_vm_writev),
                          SCMP_SYS(pidfd_getfd),
                          SCMP_SYS(io_uring_setup),
                          SCMP_SYS(io_uring_enter),
                          SCMP_SYS(io_uring_register),
                          SCMP_SYS(bpf),
                          SCMP_SYS(unshare),
                          SCMP_SYS(setns),
                          SCMP_SYS(mount)};
    for (int sys : denied) {
        int rc = seccomp_rule_add(ctx, SCMP_ACT_ERRNO(EPERM), sys, 0);
        if (rc != 0) throw Error(std::string("seccomp_rule_add failed: ") + std::strerror(-rc));
    }
    // Other architectures' system call numbers (a 32-bit int 0x80) are killed
    // (libseccomp's default for a foreign architecture).
    int rc = seccomp_load(ctx);
    if (rc != 0) throw Error(std::string("seccomp_load failed: ") + std::strerror(-rc));
}

long landlockCreate(const RulesetAttr* attr, size_t size, unsigned flags) {
    return ::syscall(SYS_landlock_create_ruleset, attr, size, flags);
}

}  // namespace

int landlockAbiVersion() {
    long v = landlockCreate(nullptr, 0, LANDLOCK_CREATE_RULESET_VERSION);
    return v < 0 ? 0 : int(v);
}

SandboxState enterSandbox(const SandboxRules& rules) {
    SandboxState st;
    if (::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0)
        throw Error(std::string("cannot set no_new_privs: ") + std::strerror(errno));
    st.noNewPrivs = true;

    st.landlockAbi = landlockAbiVersion();
    if (st.landlockAbi <= 0) {
        st.landlockNote = errno == EOPNOTSUPP ? "Landlock is disabled in this kernel" : "this kernel has no Landlock";
    } else {
        RulesetAttr attr{};
        attr.handledAccessFs = kFsV1;
        if (st.landlockAbi >= 2) attr.handledAccessFs |= kFsRefer;
        if (st.landlockAbi >= 3) attr.handledAccessFs |= kFsTruncate;
        if (st.landlockAbi >= 5) attr.handledAccessFs |= kFsIoctlDev;
        size_t size = sizeof(unsigned long long);
        if (st.landlockAbi >= 4) {
            attr.handledAccessNet = kNetBindTcp | kNetConnectTcp;
            size = 2 * sizeof(unsigned long long);
        }
        if (st.landlockAbi >= 6) {
            attr.scoped = kScopeAbstractUnix | kScopeSignal;
            size = sizeof attr;
        }
        int rs = int(landlockCreate(&attr, size, 0));
        if (rs < 0) {
            st.landlockNote = std::string("landlock_create_ruleset failed: ") + std::strerror(errno);
        } else {
            auto allow = [&](const std::string& path, unsigned long long rights) {
                int fd = ::open(path.c_str(), O_PATH | O_CLOEXEC);
                if (fd < 0) return;  // absent folders need no rule
                struct stat s {};
                if (::fstat(fd, &s) == 0 && !S_ISDIR(s.st_mode)) rights &= fileRights();
                landlock_path_beneath_attr pb{};
                pb.allowed_access = rights & attr.handledAccessFs;
                pb.parent_fd = fd;
                ::syscall(SYS_landlock_add_rule, rs, LANDLOCK_RULE_PATH_BENEATH, &pb, 0);
                ::close(fd);
            };
            const unsigned long long read = kFsReadFile | kFsReadDir;
            if (rules.readAnywhere) allow("/", read);
            for (const auto& r : rules.readRoots) allow(r, read);
            // Libraries and plugins are mapped executable; the rest is read-only data.
            for (const char* sys : {"/usr", "/lib", "/lib64", "/lib32", "/libx32"}) allow(sys, read | kFsExecute);
            // Only what the dynamic linker, the C library and the sanitizer
            // runtimes read: not the rest of /etc, nor other processes' /proc.
            for (const char* sys : {"/etc/ld.so.cache", "/etc/ld.so.conf", "/etc/ld.so.conf.d", "/etc/localtime",
                                    "/etc/fonts", "/proc/self", "/sys/devices/system/cpu", "/sys/fs/cgroup",
                                    "/dev/null", "/dev/zero", "/dev/urandom", "/dev/random"})
                allow(sys, read);
            for (const char* var : {"OSG_LIBRARY_PATH", "LD_LIBRARY_PATH"})
                for (const auto& p : splitPathList(std::getenv(var))) allow(p, read | kFsExecute);
            if (::syscall(SYS_landlock_restrict_self, rs, 0) == 0)
                st.landlock = true;
            else
                st.landlockNote = std::string("landlock_restrict_self failed: ") + std::strerror(errno);
            ::close(rs);
        }
    }

    installSeccomp();
    st.seccomp = true;
    return st;
}

}  // namespace specula
