#pragma once
/// Helpers for the workbench's tests: a headless ImGui context, the bundled
/// scenes, a hidden GLFW window for GL tests.
#include <functional>
#include <osg/MatrixTransform>
#include <string>
#include <vector>

#include "app/gui/layout.h"
#include "app/gui/session.h"
#include "core/base/image.h"

struct GLFWwindow;

namespace specula::gui {
class Workbench;
}

namespace specula::gui::test {

/// Runs workbench frames until the last render job is done and its tiles are
/// shown, or `timeout` seconds pass (then false).
bool runUntilDone(Workbench& wb, double timeout = 60);
/// A left click in the middle of `r` (a control noted by noteControl) through
/// ImGui's GLFW back end, as a pointer does, with the frames around it.
void click(Workbench& wb, const ControlRect& r);

/// An ImGui context with no window and no renderer: frames are built
/// (NewFrame ... Render) but never drawn.
class HeadlessImGui {
public:
    HeadlessImGui(float width = 1280, float height = 800);
    ~HeadlessImGui();
    /// One frame around `draw`. Fails the test when `draw` leaves a window
    /// open (Begin without End) or the ID stack unbalanced.
    void frame(const std::function<void()>& draw);
    /// True when a window of that name was drawn in the last frame.
    bool windowDrawn(const char* name) const;
};

/// The bundled default scene.
std::string defaultScene();
/// Every bundled scene: scenes/*.osgt and the models in SPECULA_MODELS_DIR.
std::vector<std::string> bundledScenes();

/// Loads a scene and waits for its first render; fails the test otherwise.
void loadAndRender(Session& s, const std::string& path);

/// Default settings at a small image size (tests keep images small).
RenderSettings sized(int width, int height);

/// The same render through the engine alone (prepareSceneGraph + renderPrepared).
Image engineRender(osg::Node* root, const std::string& name, const RenderSettings& settings);

/// Exactly equal floats, pixel by pixel; the first difference in `why`.
bool sameImage(const Image& a, const Image& b, std::string* why = nullptr);

/// A hidden GLFW window with a current GL context (no profile hints).
/// `ok()` is false, with `error()` saying why, when there is no display.
class GlContext {
public:
    GlContext(int width = 640, int height = 480, bool visible = false);
    ~GlContext();
    bool ok() const { return m_window != nullptr; }
    const std::string& error() const { return m_error; }
    GLFWwindow* window() const { return m_window; }

private:
    GLFWwindow* m_window = nullptr;
    std::string m_error;
};

/// `root` traced pixel by pixel (Embree) against OSG's GL rendering of it
/// (glview::renderGlReference), both with `settings`; needs a current GL
/// context (GlContext).
struct TracedAgainstGl {
    RenderScene scene;           // as extracted for the trace
    std::vector<uint8_t> glRgb;  // GL's framebuffer, 8-bit RGB, row 0 at the top
    double meanDiff = 0;         // mean |traced - GL| per channel, 8-bit steps, over the pixels GL covers
    int pixels = 0;              // how many GL covers
};
TracedAgainstGl traceAgainstGl(osg::Node* root, const RenderSettings& settings);

/// A fresh temporary directory under the build tree's /tmp.
std::string tempDir(const std::string& tag);

/// How many warnings in the workbench's log contain both `kind` and `path`.
int loggedWarnings(const AppState& app, const std::string& kind, const std::string& path);

/// Light number `n` of the scene being edited, or null.
osg::Light* lightNumber(AppState& app, int n);
/// The first drawable whose node path contains `part`, or null.
const DrawableRecord* drawableNamed(const AppState& app, const std::string& part);
/// The OSG drawable and node path of `d`, a drawable of app.scene.
const DrawableLink& linkOf(const AppState& app, const DrawableRecord* d);
/// The first MatrixTransform named `name` under `root` (its node path in `path`), or null.
osg::MatrixTransform* transformNamed(osg::Node* root, const std::string& name, osg::NodePath* path = nullptr);
/// Per pixel of the live settings: 1 where the primary ray, through the accelerator the render
/// thread built for the current scene, hits anything (`under` null) or a drawable under `under`.
std::vector<uint8_t> traceMask(Session& s, const osg::Node* under = nullptr);

}  // namespace specula::gui::test
