#pragma once
/// A GL context for rendering offscreen from a program with no window of its
/// own (`specula compare-gl`): a hidden GLFW window on the X display, and
/// where there is none ($DISPLAY unset) on a private Xvfb server that this
/// object starts (`Xvfb -displayfd`, so it picks a free display) and stops.
#include <sys/types.h>

#include <string>

struct GLFWwindow;

namespace specula::glview {

class OffscreenContext {
public:
    /// Makes the context current on this thread. Throws specula::Error
    /// saying what is missing (no display and no Xvfb, GLFW failing).
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    /// ":N" of the private Xvfb, or "" when the existing display is used.
    const std::string& privateDisplay() const { return m_display; }

private:
    void startXvfb();
    void stopXvfb();

    GLFWwindow* m_window = nullptr;
    pid_t m_xvfb = -1;
    std::string m_display;
};

}  // namespace specula::glview
