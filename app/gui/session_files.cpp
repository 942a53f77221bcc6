// Session: where files go (the file dialog's actions), the benchmark of the
// timings panel, and the depth hint of the result view.
#include <ctime>
#include <filesystem>
#include <sstream>

#include "app/gui/command_line.h"
#include "app/gui/file_actions.h"
#include "app/gui/session.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/scene/graph_copy.h"
#include "eval/report.h"

namespace fs = std::filesystem;

namespace specula::gui {

namespace {

const char* const kSceneExtensions[] = {".osgt", ".osg", ".osgb", ".ive", ".iv",  ".obj", ".3ds",
                                        ".dae",  ".ply", ".stl",  ".ac",  ".lwo", ".x"};

std::string absolute(const std::string& p) {
    std::error_code ec;
    fs::path a = fs::absolute(p, ec);
    return ec ? p : a.lexically_normal().string();
}

std::string fmt3(Vec3d v) {
    char b[96];
    std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
    return b;
}

}  // namespace

void openFileDialog(AppState& app, FileAction action) {
    const std::string scene = app.doc ? app.doc->path : "";
    std::error_code ec;
    const std::string outFolder = app.outputFolder.empty() ? fs::current_path(ec).string() : app.outputFolder;
    const std::string sceneFolder = scene.empty() ? outFolder : fs::path(absolute(scene)).parent_path().string();
    const std::time_t now = std::time(nullptr);
    FileDialog& d = app.fileDialog;
    switch (action) {
        case FileAction::OpenScene:
            d.open(action, "Open scene", FileDialog::Mode::Open, sceneFolder,
                   scene.empty() ? "" : fs::path(scene).filename().string(),
                   std::vector<std::string>(std::begin(kSceneExtensions), std::end(kSceneExtensions)));
            break;
        case FileAction::SaveSceneAs:
            d.open(action, "Save scene as", FileDialog::Mode::Save, sceneFolder,
                   (scene.empty() ? std::string("untitled") : fs::path(scene).stem().string()) + "-edited.osgt",
                   {".osgt"});
            break;
        case FileAction::SaveImage: {
            const std::string what = app.view.buffer ? toString(*app.view.buffer) : "render";
            d.open(action, "Save image", FileDialog::Mode::Save, outFolder, defaultFileName(scene, what, ".png", now),
                   {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".exr", ".hdr"});
            break;
        }
        case FileAction::ExportBench:
            d.open(action, "Export benchmark table", FileDialog::Mode::Save, outFolder,
                   defaultFileName(scene, "bench", ".md", now), {".md", ".csv", ".json"});
            break;
        case FileAction::ExportJobLog:
            d.open(action, "Export job log", FileDialog::Mode::Save, outFolder,
                   defaultFileName(scene, "jobs", ".md", now), {".md", ".csv", ".json"});
            break;
        case FileAction::None:
            break;
    }
}

std::string runFileAction(Session& session, FileAction action, const std::string& path) {
    AppState& app = session.state();
    const size_t errorsBefore = app.log.errorCount();
    bool ok = false;
    switch (action) {
        case FileAction::SaveSceneAs:
            ok = session.saveScene(path);
            break;
        case FileAction::SaveImage:
            ok = session.saveImage(path);
            break;
        case FileAction::ExportBench:
            ok = session.exportBench(path);
            break;
        case FileAction::ExportJobLog:
            ok = session.exportTimings(path);
            break;
        case FileAction::OpenScene:
        case FileAction::None:
            return "not a write";
    }
    if (ok) {
        if (action != FileAction::SaveSceneAs) app.outputFolder = fs::path(path).parent_path().string();
        return "";
    }
    return app.log.errorCount() > errorsBefore ? app.log.lastError() : path + ": not written";
}

bool Session::startBench() {
    BenchPanel& b = m_state.bench;
    b.error.clear();
    if (!m_state.doc || !m_state.scene) {
        b.error = "no scene loaded";
        return false;
    }
    BenchOptions opt;
    opt.accels.clear();
    if (b.embree) opt.accels.push_back(AccelKind::Embree);
    if (b.kdtree) opt.accels.push_back(AccelKind::KdTree);
    if (b.none) opt.accels.push_back(AccelKind::None);
    opt.threads.clear();
    std::stringstream list(b.threads);
    std::string item;
    while (std::getline(list, item, ',')) {
        size_t used = 0;
        int n = -1;
        try {
            n = std::stoi(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        while (used < item.size() && item[used] == ' ') ++used;
        if (used != item.size() || n < 0 || n > 1024) {
            b.error = "threads: '" + item + "' is not a thread count (0 = every hardware thread)";
            return false;
        }
        opt.threads.push_back(n == 0 ? ThreadPool::hardwareThreads() : n);
    }
    if (opt.accels.empty()) b.error = "choose at least one accelerator";
    if (opt.threads.empty()) b.error = "give at least one thread count (e.g. 1,2)";
    if (b.repeat < 1) b.error = "repeat must be at least 1";
    if (!b.error.empty()) return false;
    opt.scenes = {m_state.doc->path};
    opt.base = m_state.live;
    opt.repeat = b.repeat;
    opt.command = gui::benchCommandLine(m_state.program, absolute(m_state.doc->path), m_state.live, opt.accels,
                                        opt.threads, opt.repeat, "");
    // What a reader needs to repeat it: the view actually rendered (the
    // home view when the camera was not moved) and every setting.
    const RenderScene& rs = *m_state.scene;
    const Vec3d o = rs.origin;
    opt.notes.clear();
    std::string cam = std::string("Camera") + (m_state.userCamera ? "" : " (the scene's home view)") + ": eye " +
                      fmt3(o + Vec3d(rs.camera.eye)) + ", center " + fmt3(o + Vec3d(rs.camera.center)) + ", up " +
                      fmt3(Vec3d(rs.camera.up)) + ", fovy " + std::to_string(rs.camera.fovyDeg) + " degrees.";
    opt.notes.push_back(cam);
    opt.notes.push_back("Settings: " + settingsJson(m_state.live, 0).dump() + " (threads: per row).");
    if (m_state.doc->dirty)
        opt.notes.push_back("The scene as edited in the workbench (unsaved edits), not the file as saved.");
    // The OSG accelerators change the graph while they build: stop them before copying it.
    const bool osgAccel = m_state.live.accel != AccelKind::Embree;
    if (osgAccel) {
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();
    }
    opt.graph = copySharedGraph(m_state.doc->root.get(), osg::CopyOp::DEEP_COPY_ALL);  // instances stay
    if (osgAccel) restart("bench");
    m_benchOptions = opt;
    m_benchOptions.graph = nullptr;
    m_bench.start(std::move(opt));
    m_state.bench.status = m_bench.status();
    m_state.log.info("benchmark started: " + m_benchOptions.command);
    return true;
}

std::string Session::benchCommandLine(const std::string& out) const {
    if (!m_state.doc) return "";
    std::vector<AccelKind> accels = m_benchOptions.accels;
    std::vector<int> threads = m_benchOptions.threads;
    int repeat = m_benchOptions.repeat;
    if (m_benchOptions.scenes.empty()) {  // none started yet: what the panel has chosen
        const BenchPanel& b = m_state.bench;
        accels.clear();
        if (b.embree) accels.push_back(AccelKind::Embree);
        if (b.kdtree) accels.push_back(AccelKind::KdTree);
        if (b.none) accels.push_back(AccelKind::None);
        repeat = b.repeat;
    }
    return gui::benchCommandLine(m_state.program, absolute(m_state.doc->path), m_state.live, accels, threads, repeat,
                                 out);
}

bool Session::exportBench(const std::string& path) {
    const BenchStatus st = m_bench.status();
    if (!st.report) {
        m_state.log.error("export benchmark: no finished benchmark yet (Run it in the Timings panel)");
        return false;
    }
    try {
        writeBenchReport(*st.report, path);
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    m_state.log.info("exported the benchmark table (" + std::to_string(st.report->rows.size()) + " rows) to " + path);
    return true;
}

void Session::updateDepthHint() {
    m_state.depthHint.reset();
    if (!m_state.scene) return;
    AccelSnapshot snap = m_controller.snapshot();
    if (!snap.accel || snap.geometryGeneration != m_state.geometryGeneration) return;
    try {
        m_state.depthHint = computeDepthHint(*m_state.scene, *snap.accel, m_state.live);
    } catch (const std::exception& e) {
        m_state.log.error(std::string("depth hint: ") + e.what());
    }
}

}  // namespace specula::gui
