#include "app/gui/workbench.h"

#include "app/gui/widgets.h"
#include "core/error.h"
#include "core/loader.h"
#include "panels/inspector_panel.h"
#include "panels/tradeoff_panel.h"
#include "panels/light_panel.h"
#include "panels/log_panel.h"
#include "panels/material_panel.h"
#include "panels/render_settings_panel.h"
#include "panels/scene_tree_panel.h"
#include "panels/timings_panel.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#ifndef SPECULA_SOURCE_DIR
#define SPECULA_SOURCE_DIR "."
#endif

namespace specula::gui {

namespace {

constexpr double kFramePeriod = 1.0 / 60.0;  // frame pacing while something changes

void glfwError(int code, const char* text) { std::fprintf(stderr, "specula gui: GLFW error %d: %s\n", code, text); }

bool sameCamera(const CameraDef& a, const CameraDef& b) {
    return a.eye == b.eye && a.center == b.center && a.up == b.up && a.fovyDeg == b.fovyDeg;
}

bool isRendering(const RenderProgress& p) {
    return p.state == RenderState::Building || p.state == RenderState::Rendering;
}

std::vector<std::string> sceneFilesIn(const std::string& dir) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        std::string ext = e.path().extension().string();
        for (const char* known : {".osgt", ".osg", ".osgb", ".ive", ".iv", ".obj", ".3ds", ".dae", ".ply", ".stl",
                                  ".ac", ".lwo", ".x"})
            if (ext == known) out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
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
        throw Error("the workbench needs a display: GLFW could not initialise (is DISPLAY set? "
                    "without a screen, run it under xvfb-run)");
    // No profile hints: Debian's OSG draws with the fixed-function pipeline,
    // which a core profile does not have (PLATFORM.md).
    m_window = glfwCreateWindow(options.windowWidth, options.windowHeight, "Specula workbench", nullptr, nullptr);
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
    ImGui_ImplGlfw_InitForOpenGL(m_window, true);
    ImGui_ImplOpenGL3_Init("#version 130");

    // A finished pass wakes the frame loop from its pacing wait at once
    // (glfwPostEmptyEvent may be called from any thread).
    m_session.controller().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_session.sweep().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_session.aovRunner().setWakeCallback([] { glfwPostEmptyEvent(); });
    m_glView = std::make_unique<GlViewport>(options.settings.width, options.settings.height);
    m_resultView = std::make_unique<ResultView>();
    m_startTime = nowSeconds();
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
    // GL objects go while the context is current.
    m_resultView.reset();
    m_glView.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(m_window);
    glfwTerminate();
}

void Workbench::defaultLayout(const char* name) {
    // The first-run layout (the ini file keeps the user's afterwards):
    // tree and material on the left, GL view and result in the middle with
    // timings and log below, lights and settings on the right.
    ImVec2 d = ImGui::GetIO().DisplaySize;
    const float top = ImGui::GetFrameHeight();
    const float h = d.y - top;
    const float left = std::floor(d.x * 0.22f), right = std::floor(d.x * 0.25f);
    const float mid = d.x - left - right;
    const float viewH = std::floor(h * 0.38f), bottom = h - 2 * viewH;
    struct Rect { float x, y, w, h; };
    Rect r{0, top, 300, 300};
    std::string n = name;
    if (n == "Scene") r = {0, top, left, std::floor(h * 0.4f)};
    else if (n == "Material") r = {0, top + std::floor(h * 0.4f), left, std::floor(h * 0.3f)};
    else if (n == "Ray inspector") r = {0, top + std::floor(h * 0.7f), left, h - std::floor(h * 0.7f)};
    else if (n == "GL View") r = {left, top, mid, viewH};
    else if (n == "Result") r = {left, top + viewH, mid, viewH};
    else if (n == "Timings") r = {left, top + 2 * viewH, std::floor(mid * 0.55f), bottom};
    else if (n == "Log") r = {left + std::floor(mid * 0.55f), top + 2 * viewH, mid - std::floor(mid * 0.55f), bottom};
    else if (n == "Lights") r = {left + mid, top, right, std::floor(h * 0.5f)};
    else if (n == "Render Settings") r = {left + mid, top + std::floor(h * 0.5f), right, h - std::floor(h * 0.5f)};
    else if (n == "Trade-off") r = {left, top + viewH, mid, h - viewH};  // over the result and the timings
    ImGui::SetNextWindowPos(ImVec2(r.x, r.y), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(r.w, r.h), ImGuiCond_FirstUseEver);
}

void Workbench::drawMenu() {
    AppState& app = m_session.state();
    ImGuiIO& io = ImGui::GetIO();
    if (!io.WantTextInput && io.KeyCtrl) {
        if (ImGui::IsKeyPressed(GLFW_KEY_O)) m_openPopup = true;
        if (ImGui::IsKeyPressed(GLFW_KEY_S) && app.doc) m_commands.save();
        if (ImGui::IsKeyPressed(GLFW_KEY_Q)) m_commands.quit();
    }
    if (!io.WantTextInput && ImGui::IsKeyPressed(GLFW_KEY_F5)) m_commands.restartRender();
    if (!ImGui::BeginMainMenuBar()) return;
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Open...", "Ctrl+O")) m_openPopup = true;
        if (ImGui::MenuItem("Save", "Ctrl+S", false, app.doc != nullptr)) m_commands.save();
        if (ImGui::BeginMenu("Save as", app.doc != nullptr)) {
            ImGui::SetNextItemWidth(360);
            ImGui::InputText("##saveas", &app.savePath);
            if (ImGui::Button("Save .osgt")) m_commands.save(app.savePath);
            ImGui::EndMenu();
        }
        ImGui::Separator();
        if (ImGui::MenuItem("Quit", "Ctrl+Q")) m_commands.quit();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        PanelVisibility& p = app.panels;
        ImGui::MenuItem("GL view", nullptr, &p.glView);
        ImGui::MenuItem("Result", nullptr, &p.result);
        ImGui::MenuItem("Scene", nullptr, &p.sceneTree);
        ImGui::MenuItem("Lights", nullptr, &p.lights);
        ImGui::MenuItem("Material", nullptr, &p.material);
        ImGui::MenuItem("Render settings", nullptr, &p.renderSettings);
        ImGui::MenuItem("Timings", nullptr, &p.timings);
        ImGui::MenuItem("Log", nullptr, &p.log);
        ImGui::MenuItem("Ray inspector", nullptr, &p.inspector);
        ImGui::MenuItem("Trade-off", nullptr, &p.tradeoff);
        ImGui::Separator();
        ImGui::MenuItem("ImGui demo", nullptr, &p.demo);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Render")) {
        if (ImGui::MenuItem("Restart", "F5", false, app.hasScene())) m_commands.restartRender();
        if (ImGui::MenuItem("Cancel", nullptr, false, isRendering(app.progress))) m_commands.cancelRender();
        if (ImGui::MenuItem("Home camera", nullptr, false, app.hasScene())) m_commands.resetCamera();
        if (ImGui::MenuItem("Trade-off sweep...", nullptr, false, app.hasScene())) app.panels.tradeoff = true;
        ImGui::EndMenu();
    }
    drawStatusLine();
    ImGui::EndMainMenuBar();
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
    ImGui::SameLine(std::max(ImGui::GetCursorPosX() + 20.f, ImGui::GetWindowWidth() - ImGui::CalcTextSize(s.c_str()).x - 12.f));
    ImGui::TextDisabled("%s", s.c_str());
}

void Workbench::drawPopups() {
    AppState& app = m_session.state();
    m_askingUnsaved = false;
    if (m_openPopup) {
        ImGui::OpenPopup("Open scene");
        if (m_openPath.empty()) m_openPath = app.doc ? app.doc->path : defaultScenePath();
        m_openPopup = false;
    }
    if (ImGui::BeginPopupModal("Open scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::SetNextItemWidth(480);
        bool enter = ImGui::InputText("file", &m_openPath, ImGuiInputTextFlags_EnterReturnsTrue);
        std::vector<std::string> dirs;
        if (app.doc) dirs.push_back(std::filesystem::path(app.doc->path).parent_path().string());
        std::string def = defaultScenePath();
        if (!def.empty()) dirs.push_back(std::filesystem::path(def).parent_path().string());
        ImGui::BeginChild("files", ImVec2(480, 160), true);
        std::vector<std::string> seen;
        for (const auto& d : dirs)
            for (const auto& f : sceneFilesIn(d.empty() ? "." : d)) {
                if (std::find(seen.begin(), seen.end(), f) != seen.end()) continue;
                seen.push_back(f);
                if (ImGui::Selectable(f.c_str(), f == m_openPath, ImGuiSelectableFlags_AllowDoubleClick)) {
                    m_openPath = f;
                    if (ImGui::IsMouseDoubleClicked(0)) enter = true;
                }
            }
        ImGui::EndChild();
        // The loader's default, so reloads and dropped files follow it too.
        bool allowExternal = allowExternalRefsDefault();
        if (ImGui::Checkbox("allow references outside the scene's folder", &allowExternal))
            setAllowExternalRefsDefault(allowExternal);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("ProxyNode, PagedLOD and texture files by absolute path or ../ (--allow-external-refs)");
        if (ImGui::Button("Open") || enter) {
            m_commands.load(m_openPath);
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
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
    const double start = nowSeconds();
    AppState& app = m_session.state();
    const bool rendering = isRendering(app.progress) || m_session.controller().busy();
    if (m_idleWait)
        glfwWaitEventsTimeout(0.25);
    else
        glfwPollEvents();
    if (glfwWindowShouldClose(m_window)) handleQuit();

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    drawMenu();
    PanelVisibility& p = app.panels;
    if (p.sceneTree) defaultLayout("Scene"), scene_tree_panel::draw(app, m_commands);
    if (p.material) defaultLayout("Material"), material_panel::draw(app, m_commands);
    if (p.lights) defaultLayout("Lights"), light_panel::draw(app, m_commands);
    if (p.renderSettings) defaultLayout("Render Settings"), render_settings_panel::draw(app, m_commands);
    if (p.timings) defaultLayout("Timings"), timings_panel::draw(app, m_commands);
    if (p.log) defaultLayout("Log"), log_panel::draw(app, m_commands);
    if (p.glView) defaultLayout("GL View"), m_glView->drawWindow(app, m_commands);
    if (p.result) {
        defaultLayout("Result");
        m_resultView->drawWindow(app, m_commands, m_glView->textureId(), m_glView->width(), m_glView->height());
    }
    if (p.inspector) {
        defaultLayout("Ray inspector");
        inspector_panel::draw(app.inspected.get(), app.inspectorView, &p.inspector, app.inspectedBefore.get());
    }
    if (p.tradeoff) {
        defaultLayout("Trade-off");
        tradeoff_panel::draw(app, m_commands, &p.tradeoff);
    }
    if (p.demo) ImGui::ShowDemoWindow(&p.demo);
    drawPopups();
    ImGui::Render();
    const double tPanels = nowSeconds();

    // Commands: the window's own first, then the session's.
    bool resetCamera = m_commands.has(Command::Kind::ResetCamera);
    const bool editing = m_commands.has(Command::Kind::SceneEdited);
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
    const RenderScene* before = app.scene.get();
    m_session.execute(m_commands);
    m_session.update();
    const double tSession = nowSeconds();
    if (resetCamera) m_haveShownHome = false;
    syncGlView();
    if (app.scene.get() != before) m_glView->requestRedraw();  // an edit or a load changed the graph
    m_glView->render();
    const double tOsg = nowSeconds();
    if (m_glView->takeCameraChange()) m_session.setUserCamera(m_glView->camera(app.scene->origin));
    m_resultView->upload(app);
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
    const bool busy = m_session.controller().busy() || isRendering(app.progress) || !m_commands.empty() ||
                      app.aov.computing;
    // Nothing to show: sleep until input (or a quarter second). Otherwise
    // pace to 60 Hz, as vsync does not under Xvfb.
    m_idleWait = m_options.waitWhenIdle && !busy && !automated && !m_glView->pendingRedraw() &&
                 app.resultDirty.empty();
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
        j["result"] = {{"x", m_resultView->imageX}, {"y", m_resultView->imageY}, {"scale", m_resultView->imageScale},
                       {"width", app.result.width}, {"height", app.result.height}};
        j["gl"] = {{"x", m_glView->imageX}, {"y", m_glView->imageY}, {"scale", m_glView->imageScale},
                   {"width", m_glView->width()}, {"height", m_glView->height()}};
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
