#include "glview/gl_context.h"

#include <GLFW/glfw3.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "core/base/error.h"

namespace specula::glview {

namespace {

/// How long Xvfb may take to name its display (-displayfd: the number and a newline).
constexpr int kXvfbStartSeconds = 20;

}  // namespace

void OffscreenContext::startXvfb() {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0)
        throw Error("compare-gl: cannot create a pipe for Xvfb: " + std::string(strerror(errno)));
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        throw Error("compare-gl: cannot start Xvfb: " + std::string(strerror(errno)));
    }
    if (pid == 0) {
        // The child: the pipe's write end survives exec as the display fd.
        int fd = dup(fds[1]);
        int devnull = open("/dev/null", O_RDWR);
        if (devnull >= 0) {
            dup2(devnull, 1);
            dup2(devnull, 2);
        }
        std::string fdText = std::to_string(fd);
        execlp("Xvfb", "Xvfb", "-displayfd", fdText.c_str(), "-screen", "0", "640x480x24", "-nolisten", "tcp",
               static_cast<char*>(nullptr));
        _exit(127);
    }
    close(fds[1]);
    m_xvfb = pid;
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    for (int waited = 0; waited < kXvfbStartSeconds * 10;) {
        int r = poll(&p, 1, 100);
        if (r == 0) {
            ++waited;
            continue;
        }
        char c;
        ssize_t n = read(fds[0], &c, 1);
        if (n <= 0 || c == '\n') break;
        number += c;
    }
    close(fds[0]);
    if (number.empty()) {
        stopXvfb();
        throw Error(
            "compare-gl: no X display ($DISPLAY is unset) and Xvfb did not start (install the Debian package "
            "xvfb, as scripts/setup.sh does, or run under xvfb-run)");
    }
    m_display = ":" + number;
    setenv("DISPLAY", m_display.c_str(), 1);
}

void OffscreenContext::stopXvfb() {
    if (m_xvfb <= 0) return;
    kill(m_xvfb, SIGTERM);
    int status = 0;
    waitpid(m_xvfb, &status, 0);
    m_xvfb = -1;
    if (!m_display.empty()) unsetenv("DISPLAY");
}

OffscreenContext::OffscreenContext() {
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) startXvfb();
    if (!glfwInit()) {
        stopXvfb();
        throw Error("compare-gl: GLFW could not initialise on DISPLAY=" + std::string(std::getenv("DISPLAY")));
    }
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    m_window = glfwCreateWindow(64, 64, "specula compare-gl", nullptr, nullptr);
    glfwDefaultWindowHints();
    if (!m_window) {
        glfwTerminate();
        stopXvfb();
        throw Error("compare-gl: GLFW could not create a GL context");
    }
    glfwMakeContextCurrent(m_window);
}

OffscreenContext::~OffscreenContext() {
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(m_window);
    glfwTerminate();
    stopXvfb();
}

}  // namespace specula::glview
