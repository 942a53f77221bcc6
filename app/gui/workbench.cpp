#include "app/gui/workbench.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/gui/file_actions.h"
#include "app/gui/widgets.h"
#include "core/base/error.h"
#include "core/scene/loader.h"
#include "panels/inspector_panel.h"
#include "panels/light_panel.h"
#include "panels/log_panel.h"
#include "panels/material_panel.h"
#include "panels/render_settings_panel.h"
#include "panels/scene_tree_panel.h"
#include "panels/timings_panel.h"
#include "panels/tradeoff_panel.h"
#include "panels/transform_panel.h"

#ifndef SPECULA_SOURCE_DIR
#define SPECULA_SOURCE_DIR "."
#endif

namespace specula::gui {

namespace {

constexpr double kFramePeriod = 1.0 / 60.0;  // frame pacing while something changes
constexpr double kIdleTimeout = 30.0;        // longest sleep while idle (a lost wake-up costs this much)
constexpr int kSettleFrames = 2;             // frames drawn after an input before sleeping again
// How long a slow GL redraw (WorkbenchOptions::slowGlRedraw) waits at most.
constexpr double kMaxGlDefer = 2.0;

void glfwError(int code, const char* text) {
    std::fprintf(stderr, "specula gui: GLFW error %d: %s\n", code, text);
}

bool sameCamera(const CameraDef& a, const CameraDef& b) {
    return a.eye == b.eye && a.center == b.center && a.up == b.up && a.fovyDeg == b.fovyDeg;
}

bool isRendering(const RenderProgress& p) {
    return p.state == RenderState::Building || p.state == RenderState::Rendering;
}

}  // namespace

std::string defaultScenePath() {
    std::vector<std::string> candidates;
    if (const char* d = std::getenv("SPECULA_SCENES_DIR")) candidates.push_back(std::string(d) + "/mirror-lights.osgt");
    std::error_code ec;
    std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        candidates.push_back((exe.parent_path() / "../scenes/mirror-lights.osgt").string());
        candidates.push_back((exe.parent_path() / "../share/specula/scenes/mirror-lights.osgt").string());
    }
    candidates.push_back(std::string(SPECULA_SOURCE_DIR) + "/scenes/mirror-lights.osgt");
    for (const auto& c : candidates)
        if (std::filesystem::exists(c, ec)) return std::filesystem::weakly_canonical(c, ec).string();
    return "";
}

std::string defaultIniPath() {
    std::string base;
    if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
        base = x;
    else if (const char* h = std::getenv("HOME"); h && *h)
        base = std::string(h) + "/.config";
    else
        return "";
    std::error_code ec;
    std::filesystem::create_directories(base + "/specula", ec);
    return base + "/specula/workbench.ini";
}

Workbench::Workbench(const WorkbenchOptions& options) : m_options(options), m_session(options.settings) {
    glfwSetErrorCallback(glfwError);
    if (!glfwInit())
        throw Error(
            "the workbench needs a display: GLFW could not initialise (is DISPLAY set? "
            "without a screen, run it under xvfb-run)");
    // No profile hints: Debian's OSG draws with the fixed-function pipeline,
    // which a core profile does not have: in one it draws nothing.
    int width = options.windowWidth, height = options.windowHeight;
    if (width <= 0 || height <= 0) {
        // Fits the screen it opens on: 90 % of the primary monitor, at most 1600x1000.
        width = 1280;
        height = 800;
        if (GLFWmonitor* m = glfwGetPrimaryMonitor())
            if (const GLFWvidmode* mode = glfwGetVideoMode(m)) {
                width = std::min(1600, std::max(320, int(mode->width * 0.9)));
                height = std::min(1000, std::max(240, int(mode->height * 0.9)));
            }
    }
    m_window = glfwCreateWindow(width, height, "Specula workbench", nullptr, nullptr);
    if (!m_window) {
        glfwTerminate();
        throw Error("the workbench could not create its OpenGL window (GLFW)");
    }
    glfwMakeContextCurrent(m_window);
    glfwSwapInterval(1);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = m_options.iniPath.empty() ? nullptr : m_options.iniPath.c_str();
    ImGui::StyleColorsDark();
    m_layout.install();  // before the first frame reads the ini file
    ImGui_ImplGlfw_InitForOpenGL(m_window, true);
    ImGui_ImplOpenGL3_Init("#version 130");

    // A finished pass wakes the frame loop from its pacing wait at once
    // (glfwPostEmptyEvent may be called from any thread).
    m_session.controller().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_session.sweep().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_session.aovRunner().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_session.benchRunner().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_glView = std::make_unique<GlViewport>(options.settings.width, options.settings.height);
    m_resultView = std::make_unique<ResultView>();
    m_startTime = nowSeconds();
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) m_session.state().program = exe.string();  // a copied command line runs this very binary
    if (!options.scene.empty()) m_session.loadScene(options.scene);
}

Workbench::~Workbench() {
    // The render thread must be quiet before the callback that pokes GLFW goes.
    m_session.controller().cancel();
    m_session.controller().waitIdle(600.0);
    m_session.controller().setWakeCallback(nullptr);
    m_session.sweep().cancel();
    m_session.sweep().wait(600.0);
    m_session.sweep().setWakeCallback(nullptr);
    m_session.aovRunner().reset();
    m_session.aovRunner().setWakeCallback(nullptr);
    m_session.benchRunner().cancel();
    m_session.benchRunner().wait(600.0);
    m_session.benchRunner().setWakeCallback(nullptr);
    // GL objects go while the context is current.
    m_resultView.reset();
    m_glView.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(m_window);
    glfwTerminate();
}

void Workbench::drawMenu() {
    AppState& app = m_session.state();
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantTextInput && io.KeyCtrl) {
        if (ImGui::IsKeyPressed(GLFW_KEY_Z)) io.KeyShift ? m_commands.redo() : m_commands.undo();
        if (ImGui::IsKeyPressed(GLFW_KEY_Y)) m_commands.redo();
        if (ImGui::IsKeyPressed(GLFW_KEY_O)) m_openPopup = true;
        if (ImGui::IsKeyPressed(GLFW_KEY_S) && app.doc) m_commands.save();
        if (ImGui::IsKeyPressed(GLFW_KEY_Q)) m_commands.quit();
    }
    if (!io.WantTextInput && ImGui::IsKeyPressed(GLFW_KEY_F5)) m_commands.restartRender();
    if (!ImGui::BeginMainMenuBar()) return;
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Open...", "Ctrl+O")) m_openPopup = true;
        if (ImGui::MenuItem("Save", "Ctrl+S", false, app.doc != nullptr)) m_commands.save();
        if (ImGui::MenuItem("Save as...", nullptr, false, app.doc != nullptr))
            openFileDialog(app, FileAction::SaveSceneAs);
        if (ImGui::MenuItem("Save image...", nullptr, false, app.result.width > 0 || app.view.buffer.has_value()))
            openFileDialog(app, FileAction::SaveImage);
        if (ImGui::MenuItem("Export benchmark table...", nullptr, false, app.bench.status.report != nullptr))
            openFileDialog(app, FileAction::ExportBench);
        if (ImGui::MenuItem("Export job log...")) openFileDialog(app, FileAction::ExportJobLog);
        ImGui::Separator();
        if (ImGui::MenuItem("Quit", "Ctrl+Q")) m_commands.quit();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
        const EditHistory& h = app.edits;
        const std::string undoLabel = h.canUndo() ? "Undo " + h.entries()[h.current()].label : "Undo";
        const std::string redoLabel = h.canRedo() ? "Redo " + h.entries()[h.current() + 1].label : "Redo";
        if (ImGui::MenuItem(undoLabel.c_str(), "Ctrl+Z", false, h.canUndo())) m_commands.undo();
        if (ImGui::MenuItem(redoLabel.c_str(), "Ctrl+Shift+Z", false, h.canRedo())) m_commands.redo();
        if (ImGui::BeginMenu("History", app.doc != nullptr)) {
            // Newest first; clicking a step restores it (later steps stay, for redo).
            for (size_t i = h.entries().size(); i-- > 0;) {
                std::string item = std::to_string(i) + "  " + h.entries()[i].label;
                if (ImGui::MenuItem(item.c_str(), nullptr, i == h.current())) m_commands.historyJump(int(i));
            }
            ImGui::EndMenu();
        }
        ImGui::Separator();
        if (ImGui::MenuItem("Revert to file", nullptr, false, app.doc != nullptr)) m_commands.revertToFile();
        if (ImGui::IsItemHovered() && app.doc) ImGui::SetTooltip("Read %s again (undoable)", app.doc->path.c_str());
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        PanelVisibility& p = app.panels;
        ImGui::MenuItem("GL view", nullptr, &p.glView);
        ImGui::MenuItem("Result", nullptr, &p.result);
        ImGui::MenuItem("Scene", nullptr, &p.sceneTree);
        ImGui::MenuItem("Lights", nullptr, &p.lights);
        ImGui::MenuItem("Material", nullptr, &p.material);
        ImGui::MenuItem("Transform", nullptr, &p.transform);
        ImGui::MenuItem("Render settings", nullptr, &p.renderSettings);
        ImGui::MenuItem("Timings", nullptr, &p.timings);
        ImGui::MenuItem("Log", nullptr, &p.log);
        ImGui::MenuItem("Ray inspector", nullptr, &p.inspector);
        ImGui::MenuItem("Trade-off", nullptr, &p.tradeoff);
        ImGui::Separator();
        if (ImGui::MenuItem("Reset layout")) m_layout.reset();
        if (m_options.debugMenu) ImGui::MenuItem("ImGui demo", nullptr, &p.demo);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Render")) {
        if (ImGui::MenuItem("Restart", "F5", false, app.hasScene())) m_commands.restartRender();
        if (ImGui::MenuItem("Cancel", nullptr, false, isRendering(app.progress))) m_commands.cancelRender();
        if (ImGui::MenuItem("Home camera", nullptr, false, app.hasScene())) m_commands.resetCamera();
        if (ImGui::MenuItem("Trade-off sweep...", nullptr, false, app.hasScene())) app.panels.tradeoff = true;
        ImGui::EndMenu();
    }
    const bool help = ImGui::BeginMenu("Help");
    noteControl("Help menu");
    if (help) {
        drawHelp();
        ImGui::EndMenu();
    }
    drawStatusLine();
    ImGui::EndMainMenuBar();
}

void Workbench::drawHelp() {
    ImGui::TextDisabled("Controls");
    static const char* const kControls[][2] = {
        {"GL view: left drag", "orbit (the trace follows)"},
        {"GL view: middle drag", "pan"},
        {"GL view: right drag, wheel", "zoom"},
        {"GL view: Ctrl + left drag",
         "move the selected transform in the view plane, at the depth of the point grabbed"},
        {"Result: click", "pick a pixel: its ray tree in the Ray inspector"},
        {"Result: wheel / right or middle drag", "zoom about the cursor / pan"},
        {"Result: compare", "side by side, wipe (drag the line) or the difference heat map against the GL view"},
        {"Result: second combo", "buffers: depth, normal, albedo, object id, rays, recursion, mip"},
        {"Ctrl+Z / Ctrl+Shift+Z", "undo / redo an edit (Edit > History)"},
        {"F5", "restart the render"},
        {"Ctrl+O / Ctrl+S / Ctrl+Q", "open / save / quit"},
    };
    std::string shown;
    for (const auto& c : kControls) shown += std::string(c[0]) + ": " + c[1] + "\n";
    noteText("Help.controls", shown);
    if (ImGui::BeginTable("controls", 2, ImGuiTableFlags_SizingFixedFit)) {
        for (const auto& c : kControls) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(c[0]);
            ImGui::TableNextColumn();
            ImGui::TextDisabled("%s", c[1]);
        }
        ImGui::EndTable();
    }
    ImGui::Separator();
    ImGui::TextDisabled("Rays drawn over the GL view (the picked pixel)");
    static const std::pair<RaySegment::Type, const char*> kRays[] = {
        {RaySegment::Type::Primary, "primary ray"},
        {RaySegment::Type::Reflection, "reflection"},
        {RaySegment::Type::Refraction, "refraction (glass)"},
        {RaySegment::Type::ShadowLit, "shadow ray, light reached"},
        {RaySegment::Type::ShadowBlocked, "shadow ray, blocked"},
        {RaySegment::Type::Normal, "surface normal"},
    };
    std::string legend;
    for (const auto& [type, name] : kRays) {
        const osg::Vec4 c = rayColour(type);
        char rgb[48];
        std::snprintf(rgb, sizeof rgb, " %.2f %.2f %.2f\n", c.r(), c.g(), c.b());
        legend += name + std::string(rgb);
        ImGui::ColorButton(name, ImVec4(c.r(), c.g(), c.b(), 1.f), ImGuiColorEditFlags_NoTooltip);
        ImGui::SameLine();
        ImGui::TextUnformatted(name);
    }
    {
        const osg::Vec4 c = cutRayColour();
        const char* name = "ray not traced (--min-weight), a short stub";
        char rgb[48];
        std::snprintf(rgb, sizeof rgb, " %.2f %.2f %.2f\n", c.r(), c.g(), c.b());
        legend += name + std::string(rgb);
        ImGui::ColorButton(name, ImVec4(c.r(), c.g(), c.b(), 1.f), ImGuiColorEditFlags_NoTooltip);
        ImGui::SameLine();
        ImGui::TextUnformatted(name);
    }
    noteText("Help.legend", legend);
}

void Workbench::drawStatusLine() {
    const AppState& app = m_session.state();
    std::string s;
    if (app.doc) s = baseName(app.doc->path) + (app.doc->dirty ? " (edited)" : "");
    const RenderProgress& p = app.progress;
    if (p.job) {
        s += "   ";
        s += toString(p.state);
        if (isRendering(p) && p.tilesTotal)
            s += " " + std::to_string(int(100.0 * double(p.tilesDone) / double(p.tilesTotal))) + "%";
        if (p.passScale > 1) s += " (preview)";
        s += p.accelReused ? "   BVH reused" : "   BVH built";
    }
    if (const TimingRecord* r = app.history.lastComplete()) s += "   last " + formatSeconds(r->times.render);
    char fps[32];
    std::snprintf(fps, sizeof fps, "   %.0f fps", ImGui::GetIO().Framerate);
    s += fps;
    if (app.log.errorCount()) s += "   " + std::to_string(app.log.errorCount()) + " errors";
    ImGui::SameLine(
        std::max(ImGui::GetCursorPosX() + 20.f, ImGui::GetWindowWidth() - ImGui::CalcTextSize(s.c_str()).x - 12.f));
    ImGui::TextDisabled("%s", s.c_str());
}

void Workbench::drawPopups() {
    AppState& app = m_session.state();
    m_askingUnsaved = false;
    if (m_openPopup) {
        openFileDialog(app, FileAction::OpenScene);
        // The loader's default, so reloads and dropped files follow it too.
        app.fileDialog.setExtras([] {
            bool allowExternal = allowExternalRefsDefault();
            if (ImGui::Checkbox("allow references outside the scene's folder", &allowExternal))
                setAllowExternalRefsDefault(allowExternal);
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip(
                    "ProxyNode, PagedLOD and texture files by absolute path or ../ (--allow-external-refs)");
        });
        m_openPopup = false;
    }
    FileDialog& dialog = app.fileDialog;
    if (dialog.draw()) {
        if (dialog.action() == FileAction::OpenScene) {
            m_commands.load(dialog.chosen());  // asks first when the scene has unsaved edits
            dialog.close();
        } else if (std::string error = runFileAction(m_session, dialog.action(), dialog.chosen()); error.empty()) {
            dialog.close();
        } else {
            dialog.setError(error);  // stays open: pick another place
        }
    }
    if (m_discardPrompt) {
        ImGui::OpenPopup("Discard edits?");
        m_discardPrompt = false;
    }
    if (ImGui::BeginPopupModal("Discard edits?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        m_askingUnsaved = true;
        ImGui::Text("%s has unsaved edits.", app.doc ? app.doc->path.c_str() : "The scene");
        if (ImGui::Button("Save, then open")) {
            if (m_session.saveScene("")) m_commands.load(m_pendingLoad);
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Discard and open")) {
            if (app.doc) app.doc->dirty = false;
            m_commands.load(m_pendingLoad);
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
    if (m_quitPrompt) {
        ImGui::OpenPopup("Unsaved edits");
        m_quitPrompt = false;
    }
    if (ImGui::BeginPopupModal("Unsaved edits", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        m_askingUnsaved = true;
        ImGui::Text("%s has unsaved edits.", app.doc ? app.doc->path.c_str() : "The scene");
        ImGui::SetNextItemWidth(420);
        ImGui::InputText("save as", &app.savePath);
        if (ImGui::Button("Save and quit")) {
            if (m_session.saveScene(app.savePath)) m_done = true;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Quit without saving")) {
            m_quitConfirmed = true;
            m_done = true;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
}

void Workbench::handleQuit() {
    const AppState& app = m_session.state();
    // Unsaved edits are not lost without asking (automation never edits).
    if (app.doc && app.doc->dirty && !m_quitConfirmed) {
        glfwSetWindowShouldClose(m_window, GLFW_FALSE);
        m_quitPrompt = true;
    } else {
        m_done = true;
    }
}

void Workbench::syncGlView() {
    AppState& app = m_session.state();
    osg::Node* root = app.doc ? app.doc->root.get() : nullptr;
    Vec3 bg = app.scene ? app.scene->background : Vec3(0.2f, 0.2f, 0.4f);
    if (root != m_shownRoot) {
        m_glView->setScene(root, bg);
        m_shownRoot = root;
        m_haveShownHome = false;
    }
    if (!app.scene) return;
    m_glView->setSize(app.live.width, app.live.height);
    m_glView->setHeadlight(app.live.headlight);
    m_glView->setSimulationTime(app.live.time);
    if (app.cameraVersion != m_shownCameraVersion) {
        // The session set the camera (undo, a preset): the GL view follows.
        m_shownCameraVersion = app.cameraVersion;
        const CameraOverride& c = app.live.camera;
        if (app.userCamera && c.eye && c.center && c.up && c.fovyDeg) {
            const Vec3d o = app.scene->origin;
            CameraDef d;
            d.eye = (*c.eye - o).toFloat();
            d.center = (*c.center - o).toFloat();
            d.up = *c.up;
            d.fovyDeg = *c.fovyDeg;
            m_glView->setCamera(d, o);
        } else {
            m_haveShownHome = false;
        }
    }
    if (!app.userCamera && (!m_haveShownHome || !sameCamera(app.scene->camera, m_shownHome))) {
        m_glView->setCamera(app.scene->camera, app.scene->origin);
        m_shownHome = app.scene->camera;
        m_haveShownHome = true;
    }
    m_glView->setHighlight(app);
    m_glView->setRays(app.inspected.get(), app.inspectorView.hoveredRay, app.inspectorView.hoveredLight,
                      app.scene->boundRadius);
}

void Workbench::frame() {
    AppState& app = m_session.state();
    if (m_idleWait) {
        // Nothing changes and nothing runs: sleep until input, or until a
        // background job (render pass, AOV buffers, sweep) posts an empty
        // event. The timeout only guards against a lost wake-up.
        glfwWaitEventsTimeout(kIdleTimeout);
        m_settleFrames = kSettleFrames;  // ImGui reacts to input over a frame or two
    } else {
        glfwPollEvents();
    }
    const double start = nowSeconds();
    ++m_framesDrawn;
    m_lastDrawStart = start;
    const bool rendering = isRendering(app.progress) || m_session.controller().busy();
    if (glfwWindowShouldClose(m_window)) handleQuit();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    clearNotedControls();
    drawMenu();
    PanelVisibility& p = app.panels;
    if (p.sceneTree) m_layout.before("Scene"), scene_tree_panel::draw(app, m_commands);
    if (p.material) m_layout.before("Material"), material_panel::draw(app, m_commands);
    if (p.lights) m_layout.before("Lights"), light_panel::draw(app, m_commands);
    if (p.transform) m_layout.before("Transform"), transform_panel::draw(app, m_commands);
    if (p.renderSettings) m_layout.before("Render Settings"), render_settings_panel::draw(app, m_commands);
    if (p.timings) m_layout.before("Timings"), timings_panel::draw(app, m_commands);
    if (p.log) m_layout.before("Log"), log_panel::draw(app, m_commands);
    if (p.glView) m_layout.before("GL View"), m_glView->drawWindow(app, m_commands);
    if (p.result) {
        m_layout.before("Result");
        m_resultView->drawWindow(app, m_commands, m_glView->textureId(), m_glView->width(), m_glView->height());
    }
    if (p.inspector) {
        m_layout.before("Ray inspector");
        inspector_panel::draw(app, m_commands);
    }
    if (p.tradeoff) {
        m_layout.before("Trade-off");
        tradeoff_panel::draw(app, m_commands);
    }
    if (p.demo && m_options.debugMenu) ImGui::ShowDemoWindow(&p.demo);
    m_layout.after();
    drawPopups();
    ImGui::Render();
    const double tPanels = nowSeconds();

    // Commands: the window's own first, then the session's.
    bool resetCamera = m_commands.has(Command::Kind::ResetCamera);
    const bool editing = m_commands.has(Command::Kind::SceneEdited) || m_commands.has(Command::Kind::EditTransform);
    std::vector<Command> cmds = m_commands.take();
    for (Command& c : cmds) {
        if (c.kind == Command::Kind::Quit) {
            glfwSetWindowShouldClose(m_window, GLFW_TRUE);
        } else if (c.kind == Command::Kind::Load && app.doc && app.doc->dirty) {
            m_pendingLoad = c.path;
            m_discardPrompt = true;
        } else {
            m_commands.push(c);
        }
    }
    if (app.view.playing) {
        // The wall clock drives the simulation; each step re-poses, re-extracts and restarts the trace.
        app.edit.time = std::min(kMaxSimulationTime, app.edit.time + double(ImGui::GetIO().DeltaTime));
        if (app.edit.time >= kMaxSimulationTime) app.view.playing = false;
    }
    const RenderScene* before = app.scene.get();
    m_session.execute(m_commands);
    m_session.update();
    const double tSession = nowSeconds();
    if (resetCamera) m_haveShownHome = false;
    syncGlView();
    if (app.scene.get() != before) m_glView->requestRedraw();  // an edit or a load changed the graph
    bool deferGl = false;
    const bool imagePending =
        m_session.lastJob() != 0 && !imageDelivered(app.progress, m_session.lastJob(), !app.resultDirty.empty());
    if (m_glView->pendingRedraw() && m_glView->lastDrawSeconds() > m_options.slowGlRedraw && imagePending) {
        if (m_glDeferredSince < 0) m_glDeferredSince = tSession;
        deferGl = tSession - m_glDeferredSince < kMaxGlDefer;
    }
    if (!deferGl) m_glDeferredSince = -1;
    if (deferGl) ++m_glDeferrals;
    const bool glDrew = !deferGl && m_glView->render();
    const double tOsg = nowSeconds();
    if (m_glView->takeCameraChange()) m_session.setUserCamera(m_glView->camera(app.scene->origin));
    m_resultView->upload(app);
    m_resultView->uploadHeatMap(app, *m_glView, glDrew);
    const double tUpload = nowSeconds();

    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(m_window, &fbw, &fbh);
    glViewport(0, 0, fbw, fbh);
    glClearColor(0.08f, 0.08f, 0.1f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    m_glView->dirtyOsgState();
    if (m_wantScreenshot && fbw > 0 && fbh > 0) {
        std::vector<uint8_t> buf(size_t(fbw) * size_t(fbh) * 3);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, fbw, fbh, GL_RGB, GL_UNSIGNED_BYTE, buf.data());
        m_screenshot.assign(buf.size(), 0);
        for (int y = 0; y < fbh; ++y)
            std::copy(&buf[size_t(fbh - 1 - y) * size_t(fbw) * 3], &buf[size_t(fbh - y) * size_t(fbw) * 3],
                      &m_screenshot[size_t(y) * size_t(fbw) * 3]);
        m_wantScreenshot = false;
    }
    glfwSwapBuffers(m_window);

    const double workEnd = nowSeconds();
    if (rendering) {
        m_stats.panels.push_back(tPanels - start);
        m_stats.session.push_back(tSession - tPanels);
        m_stats.osg.push_back(tOsg - tSession);
        m_stats.upload.push_back(tUpload - tOsg);
        m_stats.present.push_back(workEnd - tUpload);
        m_stats.frameWork.push_back(workEnd - start);
        if (m_lastFrameStart > 0) m_stats.frameInterval.push_back(start - m_lastFrameStart);
    }
    if (editing) m_stats.editFrames.push_back(workEnd - start);
    m_lastFrameStart = start;
    const bool automated = !m_options.screenshot.empty() || !m_options.saveResult.empty() ||
                           !m_options.saveGl.empty() || !m_options.layoutJson.empty() || m_options.benchEdit;
    const bool busy =
        m_session.controller().busy() || isRendering(app.progress) || !m_commands.empty() || app.aov.computing;
    // Nothing to show: sleep until input (or a quarter second). Otherwise
    // pace to 60 Hz, as vsync does not under Xvfb.
    if (m_settleFrames > 0) --m_settleFrames;
    m_idleWait = m_options.waitWhenIdle && !busy && !automated && !m_glView->pendingRedraw() && !app.view.playing &&
                 app.resultDirty.empty() && m_settleFrames == 0 && !ImGui::IsAnyMouseDown();
    if (!m_idleWait) {
        // Waiting for events rather than sleeping: input, or the end of a
        // render pass, starts the next frame without waiting out the period.
        double left = kFramePeriod - (nowSeconds() - start);
        if (left > 0.0005) glfwWaitEventsTimeout(left);
    }
}

void Workbench::writeAutomationOutputs() {
    AppState& app = m_session.state();
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(m_window, &fbw, &fbh);
    if (!m_options.screenshot.empty()) {
        Image shot(fbw, fbh);
        for (int y = 0; y < fbh; ++y)
            for (int x = 0; x < fbw; ++x) {
                const uint8_t* px = &m_screenshot[(size_t(y) * size_t(fbw) + size_t(x)) * 3];
                shot.at(x, y) = Vec3(px[0] / 255.f, px[1] / 255.f, px[2] / 255.f);
            }
        writeImage(shot, m_options.screenshot);
    }
    if (!m_options.saveResult.empty()) writeImage(app.result, m_options.saveResult);
    if (!m_options.saveGl.empty()) {
        Image gl;
        if (!m_glView->readColor(gl)) throw Error("the GL view has no image to save");
        m_glView->dirtyOsgState();
        writeImage(gl, m_options.saveGl);
    }
    if (!m_options.layoutJson.empty()) {
        nlohmann::json j;
        j["window"] = {fbw, fbh};
        j["result"] = {{"x", m_resultView->imageX},
                       {"y", m_resultView->imageY},
                       {"scale", m_resultView->imageScale},
                       {"width", app.result.width},
                       {"height", app.result.height}};
        j["gl"] = {{"x", m_glView->imageX},
                   {"y", m_glView->imageY},
                   {"scale", m_glView->imageScale},
                   {"width", m_glView->width()},
                   {"height", m_glView->height()}};
        j["job"] = m_session.lastJob();
        j["render_state"] = toString(app.progress.state);
        writeTextFileAtomic(m_options.layoutJson, j.dump(2) + "\n");
    }
}

bool Workbench::automationStep() {
    AppState& app = m_session.state();
    if (nowSeconds() - m_startTime > m_options.timeout) {
        std::fprintf(stderr, "specula gui: timed out after %.0f s waiting for the render\n", m_options.timeout);
        m_exitCode = 1;
        return true;
    }
    if (!app.hasScene()) {
        std::fprintf(stderr, "specula gui: no scene to render (see the errors above)\n");
        m_exitCode = 1;
        return true;
    }
    const RenderProgress& p = app.progress;
    if (p.job != m_session.lastJob()) return false;
    if (p.state == RenderState::Failed) {
        std::fprintf(stderr, "specula gui: render failed: %s\n", p.error.c_str());
        m_exitCode = 1;
        return true;
    }
    if (p.state != RenderState::Done) return false;
    if (m_glView->pendingRedraw()) return false;  // a slow GL view draws after the traced image
    if (m_options.pickX >= 0 && !m_picked) {
        // Picks as a click in the result view does; the frames after it
        // show the inspector (its re-trace needs no new render).
        m_commands.pickPixel(m_options.pickX, m_options.pickY);
        m_picked = true;
        return false;
    }
    ++m_framesAfterDone;
    // Frame N reads the screen back (before its swap); the files go after it.
    if (m_framesAfterDone == std::max(m_options.frames, 1)) {
        m_wantScreenshot = true;
        return false;
    }
    if (m_framesAfterDone > std::max(m_options.frames, 1)) {
        try {
            writeAutomationOutputs();
        } catch (const std::exception& e) {
            std::fprintf(stderr, "specula gui: %s\n", e.what());
            m_exitCode = 1;
        }
        return true;
    }
    return false;
}

int Workbench::run() {
    if (m_options.benchEdit) return runBenchmark();
    const bool automated = !m_options.screenshot.empty() || !m_options.saveResult.empty() ||
                           !m_options.saveGl.empty() || !m_options.layoutJson.empty();
    while (!m_done) {
        frame();
        if (automated && automationStep()) break;
    }
    return m_exitCode;
}

}  // namespace specula::gui
