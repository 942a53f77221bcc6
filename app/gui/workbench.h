#pragma once
/// The workbench window: GLFW + one OpenGL context (no profile hints:
/// Debian's OSG is fixed-function GL2), Dear ImGui 1.86 with its GLFW and
/// OpenGL3 back ends, the GL view, the result view and the panels, and the
/// frame loop that ties them to the Session. Also the automation used by
/// tests and benchmarks: a screenshot after the render completes, and the
/// edit-latency benchmark.
#include <memory>
#include <string>
#include <vector>

#include "app/gui/commands.h"
#include "app/gui/gl_viewport.h"
#include "app/gui/layout.h"
#include "app/gui/result_view.h"
#include "app/gui/session.h"

struct GLFWwindow;

namespace specula::gui {

struct WorkbenchOptions {
    std::string scene;  // empty: no scene
    RenderSettings settings;
    std::string iniPath;  // ImGui layout file; empty: none (automation)
    /// 0: fit the primary monitor (90 % of it, at most 1600x1000).
    int windowWidth = 0, windowHeight = 0;
    /// View > ImGui demo (a debug aid: `specula gui --debug-ui`).
    bool debugMenu = false;
    /// Sleep in glfwWaitEvents when nothing changes (interactive use); tests turn it off.
    bool waitWhenIdle = true;

    // Automation (tests): once the first render is complete and `frames`
    // more frames are drawn, write these files and exit.
    std::string screenshot;  // the whole window (PNG, via writeImage)
    std::string saveResult;  // the traced image (the engine's Image)
    std::string saveGl;      // the GL view's texture
    std::string layoutJson;  // where the two images are in the screenshot
    int frames = 3;
    int pickX = -1, pickY = -1;  // pick this pixel once the first render is done (the ray inspector)
    double timeout = 120;        // seconds before giving up (exit code 1)

    // The edit-latency benchmark (prints medians, exits).
    bool benchEdit = false;
    int benchRepeat = 20;
    /// "light": light 1's diffuse colour; "transform": the mirror's (or the first) transform moved.
    std::string benchEditMode = "light";

    /// A GL view redraw that took longer than this many seconds (software GL
    /// on millions of triangles) waits for the render in flight to reach the
    /// screen, for at most two seconds (app/gui/README.md, "A slow GL view waits").
    double slowGlRedraw = 0.1;
};

/// Frame-time and latency samples of a run (benchmark output).
struct FrameStats {
    std::vector<double> frameWork;      // seconds of work per frame while a render ran (no pacing sleep)
    std::vector<double> frameInterval;  // seconds between frame starts while a render ran
    // Where the work went, per frame while rendering:
    std::vector<double> panels;      // ImGui: building every window's draw list
    std::vector<double> session;     // commands, extraction after edits, taking finished tiles
    std::vector<double> osg;         // the GL view's OSG frame (only when it must redraw)
    std::vector<double> upload;      // glTexSubImage2D of the dirty tiles
    std::vector<double> present;     // ImGui's GL renderer and the buffer swap
    std::vector<double> editFrames;  // whole frames that applied an edit (re-extraction included)
};

class Workbench {
public:
    explicit Workbench(const WorkbenchOptions& options);
    ~Workbench();
    Workbench(const Workbench&) = delete;
    Workbench& operator=(const Workbench&) = delete;

    /// Runs until the window closes (or the automation is done). Returns the exit code.
    int run();
    /// One frame: input, panels, commands, OSG, uploads, ImGui, swap.
    void frame();

    Session& session() { return m_session; }
    GlViewport& glView() { return *m_glView; }
    ResultView& resultView() { return *m_resultView; }
    Commands& commands() { return m_commands; }
    Layout& layout() { return m_layout; }
    const FrameStats& stats() const { return m_stats; }
    bool closing() const { return m_done; }
    GLFWwindow* window() const { return m_window; }
    /// The next frame reads its back buffer (after ImGui drew, before the
    /// swap) into capture(): RGB, top row first, framebuffer size.
    void captureNextFrame() { m_wantScreenshot = true; }
    const std::vector<uint8_t>& capture() const { return m_screenshot; }
    /// The "unsaved edits" question is on screen (quit or open with a dirty scene).
    bool askingAboutUnsavedEdits() const { return m_askingUnsaved; }
    /// Frames drawn so far, and when the last one started (idle tests).
    uint64_t framesDrawn() const { return m_framesDrawn; }
    double lastDrawStart() const { return m_lastDrawStart; }
    /// The next frame() sleeps until an event (nothing to redraw).
    bool waitingForEvents() const { return m_idleWait; }
    /// Frames in which a pending GL view redraw waited for the traced image.
    uint64_t glDeferrals() const { return m_glDeferrals; }

private:
    void drawMenu();
    void drawPopups();
    void drawStatusLine();
    void drawHelp();  // the Help menu: controls and the ray colours
    void syncGlView();
    void handleQuit();
    bool automationStep();  // true when the run should end
    void writeAutomationOutputs();
    int runBenchmark();

    WorkbenchOptions m_options;
    GLFWwindow* m_window = nullptr;
    Session m_session;
    std::unique_ptr<GlViewport> m_glView;
    std::unique_ptr<ResultView> m_resultView;
    Commands m_commands;
    FrameStats m_stats;
    Layout m_layout;

    osg::Node* m_shownRoot = nullptr;
    CameraDef m_shownHome;
    bool m_haveShownHome = false;
    uint64_t m_shownCameraVersion = 0;
    bool m_done = false;
    bool m_quitPrompt = false, m_quitConfirmed = false;
    bool m_openPopup = false;
    std::string m_pendingLoad;
    bool m_discardPrompt = false;
    bool m_askingUnsaved = false;
    bool m_idleWait = false;
    int m_settleFrames = 0;
    uint64_t m_framesDrawn = 0;
    double m_lastDrawStart = 0;
    double m_lastFrameStart = 0;
    int m_exitCode = 0;
    int m_framesAfterDone = 0;
    double m_startTime = 0;
    std::vector<uint8_t> m_screenshot;  // RGB, top row first
    bool m_wantScreenshot = false;
    bool m_picked = false;
    double m_glDeferredSince = -1;  // when the pending GL redraw started waiting (-1: none waits)
    uint64_t m_glDeferrals = 0;
};

/// The bundled default scene (scenes/mirror-lights.osgt), or "" when not found.
std::string defaultScenePath();
/// The layout file: $XDG_CONFIG_HOME/specula/workbench.ini or ~/.config/specula/workbench.ini.
std::string defaultIniPath();

}  // namespace specula::gui
