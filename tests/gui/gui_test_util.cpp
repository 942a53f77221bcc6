#include "tests/gui/gui_test_util.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "app/gui/scene_edits.h"
#include "app/gui/workbench.h"
#include "core/accel/accelerator.h"
#include "core/render/renderer.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "glview/gl_reference.h"
#include "tests/test_util.h"

namespace specula::gui::test {

bool runUntilDone(Workbench& wb, double timeout) {
    double end = nowSeconds() + timeout;
    while (nowSeconds() < end) {
        wb.frame();
        const AppState& a = wb.session().state();
        if (a.progress.job == wb.session().lastJob() && a.progress.state == RenderState::Done && a.resultDirty.empty())
            return true;
    }
    return false;
}

void click(Workbench& wb, const ControlRect& r) {
    glfwFocusWindow(wb.window());
    glfwSetCursorPos(wb.window(), 0.5 * (r.min.x + r.max.x), 0.5 * (r.min.y + r.max.y));
    wb.frame();
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_PRESS, 0);
    wb.frame();
    ImGui_ImplGlfw_MouseButtonCallback(wb.window(), GLFW_MOUSE_BUTTON_LEFT, GLFW_RELEASE, 0);
    for (int i = 0; i < 3; ++i) wb.frame();
}

HeadlessImGui::HeadlessImGui(float width, float height) {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(width, height);
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the atlas; no renderer uploads it
}

HeadlessImGui::~HeadlessImGui() {
    ImGui::DestroyContext();
}

void HeadlessImGui::frame(const std::function<void()>& draw) {
    ImGuiIO& io = ImGui::GetIO();
    io.DeltaTime = 1.f / 60.f;
    ImGui::NewFrame();
    ImGuiContext& g = *ImGui::GetCurrentContext();
    const int windows = g.CurrentWindowStack.Size;  // the implicit "Debug" window
    draw();
    EXPECT_EQ(g.CurrentWindowStack.Size, windows) << "a panel left a window open (Begin without End)";
    if (g.CurrentWindow) {
        EXPECT_EQ(g.CurrentWindow->IDStack.Size, 1) << "a panel left the ID stack unbalanced";
    }
    EXPECT_EQ(g.GroupStack.Size, 0) << "a panel left a group open";
    ImGui::Render();
}

bool HeadlessImGui::windowDrawn(const char* name) const {
    ImGuiWindow* w = ImGui::FindWindowByName(name);
    return w && w->WasActive;
}

std::string defaultScene() {
    return std::string(SPECULA_SOURCE_DIR) + "/scenes/mirror-lights.osgt";
}

std::vector<std::string> bundledScenes() {
    std::vector<std::string> out;
    for (const std::string& dir : {std::string(SPECULA_SOURCE_DIR) + "/scenes", std::string(SPECULA_MODELS_DIR)}) {
        std::error_code ec;
        std::vector<std::string> here;
        for (const auto& e : std::filesystem::directory_iterator(dir, ec))
            if (e.path().extension() == ".osgt") here.push_back(e.path().string());
        std::sort(here.begin(), here.end());
        out.insert(out.end(), here.begin(), here.end());
    }
    return out;
}

void loadAndRender(Session& s, const std::string& path) {
    ASSERT_TRUE(s.loadScene(path)) << s.state().log.lastError();
    ASSERT_TRUE(s.waitForRender(120)) << "the first render did not finish";
    ASSERT_EQ(s.state().progress.state, RenderState::Done) << s.state().progress.error;
}

RenderSettings sized(int width, int height) {
    RenderSettings s;
    s.width = width;
    s.height = height;
    return s;
}

Image engineRender(osg::Node* root, const std::string& name, const RenderSettings& settings) {
    PreparedScene ps = prepareSceneGraph(root, name, settings);
    ThreadPool pool(settings.threads);
    return renderPrepared(ps, settings, pool).image;
}

bool sameImage(const Image& a, const Image& b, std::string* why) {
    if (a.width != b.width || a.height != b.height) {
        if (why) *why = "sizes differ";
        return false;
    }
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            if (a.at(x, y) != b.at(x, y)) {
                if (why)
                    *why = "pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                           "): " + std::to_string(a.at(x, y).x) + " vs " + std::to_string(b.at(x, y).x);
                return false;
            }
    return true;
}

GlContext::GlContext(int width, int height, bool visible) {
    if (!std::getenv("DISPLAY")) {
        m_error = "no X display: run the GUI tests under xvfb-run (ctest -L gui)";
        return;
    }
    if (!glfwInit()) {
        m_error = "GLFW could not initialise on DISPLAY=" + std::string(std::getenv("DISPLAY"));
        return;
    }
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    m_window = glfwCreateWindow(width, height, "specula test", nullptr, nullptr);
    glfwDefaultWindowHints();
    if (!m_window) {
        m_error = "GLFW could not create a GL window";
        glfwTerminate();
        return;
    }
    glfwMakeContextCurrent(m_window);
}

GlContext::~GlContext() {
    if (m_window) {
        glfwDestroyWindow(m_window);
        glfwTerminate();
    }
}

TracedAgainstGl traceAgainstGl(osg::Node* root, const RenderSettings& settings) {
    TracedAgainstGl out;
    std::vector<std::string> warnings;
    out.scene = extractScene(root, "t", extractOptionsFor(settings), warnings);
    std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, out.scene);
    Tracer tracer(out.scene, *accel, settings);
    const glview::GlReference ref = glview::renderGlReference(root, out.scene, settings, 0.0);
    double sum = 0;
    for (int y = 0; y < settings.height; ++y)
        for (int x = 0; x < settings.width; ++x) {
            const size_t i = size_t(y * settings.width + x);
            if (!ref.coverage[i]) continue;
            RayCounts rc;
            const Vec3 t = tracer.tracePixel(x, y, rc);
            const float c[3] = {t.x, t.y, t.z};
            for (int k = 0; k < 3; ++k) sum += std::abs(::specula::test::byteOf(c[k]) - int(ref.rgb[3 * i + k]));
            ++out.pixels;
        }
    out.meanDiff = out.pixels ? sum / (3.0 * out.pixels) : 0;
    out.glRgb = ref.rgb;
    return out;
}

int loggedWarnings(const AppState& app, const std::string& kind, const std::string& path) {
    int n = 0;
    for (const LogEntry& e : app.log.entries())
        n += e.level == LogLevel::Warning && e.text.find(kind) != std::string::npos &&
             e.text.find(path) != std::string::npos;
    return n;
}

std::string tempDir(const std::string& tag) {
    std::string d =
        std::filesystem::temp_directory_path().string() + "/specula-gui-" + tag + "-" + std::to_string(getpid());
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

osg::Light* lightNumber(AppState& app, int n) {
    for (const LightNode& l : findLights(app.doc->root.get()))
        if (l.source->getLight() && l.source->getLight()->getLightNum() == n) return l.source->getLight();
    return nullptr;
}

const DrawableRecord* drawableNamed(const AppState& app, const std::string& part) {
    for (const DrawableRecord& d : app.scene->drawables)
        if (d.pathString().find(part) != std::string::npos) return &d;
    return nullptr;
}

const DrawableLink& linkOf(const AppState& app, const DrawableRecord* d) {
    return app.graph->drawables.at(size_t(d - app.scene->drawables.data()));
}

osg::MatrixTransform* transformNamed(osg::Node* root, const std::string& name, osg::NodePath* path) {
    struct Finder : osg::NodeVisitor {
        Finder() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
        void apply(osg::MatrixTransform& t) override {
            if (!found && t.getName() == want) {
                found = &t;
                path = getNodePath();
            }
            traverse(t);
        }
        std::string want;
        osg::MatrixTransform* found = nullptr;
        osg::NodePath path;
    } f;
    f.want = name;
    root->accept(f);
    if (path) *path = f.path;
    return f.found;
}

std::vector<uint8_t> traceMask(Session& s, const osg::Node* under) {
    const AppState& app = s.state();
    AccelSnapshot snap = s.controller().snapshot();
    EXPECT_TRUE(snap.accel && snap.geometryGeneration == app.geometryGeneration);
    std::vector<uint8_t> mask(size_t(app.live.width * app.live.height), 0);
    if (!snap.accel) return mask;
    Tracer tracer(*app.scene, *snap.accel, app.live);
    for (int y = 0; y < app.live.height; ++y)
        for (int x = 0; x < app.live.width; ++x) {
            Hit hit;
            if (!snap.accel->intersect(tracer.primaryRay(x, y), hit)) continue;
            const osg::NodePath& p = app.graph->forHit(*app.scene, hit.prim, hit.instance).nodePath;
            if (!under || std::find(p.begin(), p.end(), under) != p.end()) mask[size_t(y * app.live.width + x)] = 1;
        }
    return mask;
}

}  // namespace specula::gui::test
