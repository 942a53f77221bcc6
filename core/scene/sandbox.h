#pragma once
/// Confinement of the loader's worker process (Linux), entered after the
/// fork and before the scene file is opened, so that a reader bug that gets
/// code running still cannot start a program, open a connection or touch
/// files beyond what the load needs:
///   - no_new_privs (prctl): no set-uid gain through anything it could run;
///   - a seccomp filter (libseccomp) failing with EPERM: execve, execveat,
///     socket, socketpair, ptrace, process_vm_readv/writev, pidfd_getfd,
///     io_uring (which could create sockets past the filter), bpf, unshare,
///     setns, mount. Everything else stays allowed: the worker still reads
///     files, maps memory, loads OSG plugins (dlopen: openat + mmap), starts
///     threads (clone) and writes its already-open result file and pipe;
///     the sanitizers' runtimes need nothing on the list (a report's
///     symbolizer, which would be exec'd, is the exception: under the filter
///     sanitizer reports in the worker show addresses only);
///   - Landlock, where the kernel offers it (ABI probed at run time): no file
///     may be created, written, removed or renamed anywhere; files may be read
///     only beneath the scene's folders (or anywhere with
///     --allow-external-refs) and the system folders the plugins and
///     libraries live in (/usr, /lib*, /etc, /proc, /sys, /dev, the
///     OSG_LIBRARY_PATH and LD_LIBRARY_PATH folders); TCP bind/connect denied
///     too (ABI 4 on). A kernel without Landlock (or with it disabled) runs the
///     worker with no_new_privs and seccomp only: file reads are then
///     confined by the read-file policy alone (core/scene/load_policy.h).
/// The seccomp filter and no_new_privs are required: if either cannot be
/// installed the worker refuses to read the file.
#include <string>
#include <vector>

namespace specula {

struct SandboxRules {
    std::vector<std::string> readRoots;  // folders (or files) the worker may read beneath
    bool readAnywhere = false;           // --allow-external-refs
};

struct SandboxState {
    bool noNewPrivs = false;
    bool seccomp = false;
    int landlockAbi = 0;       // 0: not available
    bool landlock = false;     // rules in force
    std::string landlockNote;  // why not, when not
};

/// Installs the confinement in the calling process, for good. Returns what
/// is in force; throws specula::Error when no_new_privs or the seccomp
/// filter cannot be installed.
SandboxState enterSandbox(const SandboxRules& rules);

/// The Landlock ABI version the running kernel offers (0: none).
int landlockAbiVersion();

}  // namespace specula
