#include "app/gui/session.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <osg/Node>
#include <osgDB/FileNameUtils>
#include <sstream>
#include <thread>

#include "app/gui/scene_edits.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/gl_lighting_difference.h"
#include "core/render/mip_difference.h"
#include "core/render/specular_models.h"
#include "core/render/texgen_difference.h"
#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "core/scene/graph_copy.h"
#include "core/scene/instance_moves.h"
#include "core/scene/loader.h"

namespace specula::gui {

namespace {

std::string seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof b, s < 1 ? "%.1f ms" : "%.2f s", s < 1 ? s * 1e3 : s);
    return b;
}

constexpr size_t kMaxWarningsLogged = 50;

}  // namespace

Session::Session(const RenderSettings& settings) {
    m_state.live = settings;
    m_state.edit = settings;
    m_state.initialCamera = settings.camera;
}

Session::~Session() {
    // The controller joins its thread in its destructor; what it retired is
    // released here, on the UI thread, before the scene goes.
    m_sweep.cancel();
    m_bench.cancel();
    m_aov.reset();
    m_controller.cancel();
    m_controller.waitIdle(60.0);
    m_controller.releaseRetired();
}

bool Session::loadScene(const std::string& path) {
    double t0 = nowSeconds();
    osg::ref_ptr<osg::Node> root;
    std::vector<std::string> imageWarnings;
    LoadReport report;
    try {
        root = loadSceneFile(path, defaultLoadOptions(), &imageWarnings, &report);
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    for (const auto& w : imageWarnings) m_state.log.warning(w);
    if (!openGraph(root, path, nowSeconds() - t0)) return false;
    m_state.loadReport = std::move(report);
    return true;
}

bool Session::openGraph(osg::ref_ptr<osg::Node> root, const std::string& path, double loadSeconds) {
    const double t1 = nowSeconds();
    // A new scene starts from the command line's camera, not the last scene's view.
    RenderSettings settings = m_state.live;
    settings.camera = m_state.initialCamera;
    std::vector<std::string> warnings;
    std::shared_ptr<const RenderScene> scene;
    auto graph = std::make_shared<SceneGraphBinding>();
    m_state.instancedNodes.clear();  // the last document's transforms
    try {
        if (!root) throw Error(path + ": no scene graph");
        scene = std::make_shared<const RenderScene>(
            extractScene(root.get(), path, extractOptionsFor(settings), warnings, graph.get()));
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    const double t2 = nowSeconds();

    m_controller.cancel();
    m_sweep.reset();  // a sweep of the old scene must not offer its rows for the new one
    m_state.depthHint.reset();
    m_aov.reset();
    m_state.aov = AovView{};
    m_state.doc = std::make_unique<SceneDocument>();
    m_state.doc->root = root;
    m_state.doc->path = path;
    m_state.savePath =
        osgDB::getLowerCaseFileExtension(path) == "osgt" ? path : osgDB::getNameLessExtension(path) + ".osgt";
    m_state.live.camera = m_state.initialCamera;
    m_state.edit.camera = m_state.initialCamera;
    m_state.userCamera = false;
    m_state.selection.clear();
    m_state.picked.reset();
    m_state.inspected.reset();
    m_state.inspectedBefore.reset();
    m_state.sceneWarnings = warnings;
    m_state.loadReport = LoadReport{};  // loadScene fills it for a file read
    m_state.scene.reset();              // a new document: never the same geometry generation as the old one
    m_state.edits.reset(root.get(), m_state.live.camera, false);
    ++m_state.cameraVersion;
    adopt(scene, graph, t2 - t1);
    for (size_t i = 0; i < warnings.size() && i < kMaxWarningsLogged; ++i) m_state.log.warning(warnings[i]);
    if (warnings.size() > kMaxWarningsLogged)
        m_state.log.warning(std::to_string(warnings.size() - kMaxWarningsLogged) + " more warnings not shown");
    if (m_state.live.specular == SpecularModel::Phong && !m_state.phongSpecularNote.empty())
        m_state.log.warning(m_state.phongSpecularNote);
    if (m_state.live.lighting == LightingAt::Pixel && !m_state.perPixelLightingNote.empty())
        m_state.log.warning(m_state.perPixelLightingNote);
    if (m_state.live.viewer == ViewerModel::Local && !m_state.localViewerNote.empty())
        m_state.log.warning(m_state.localViewerNote);
    if (m_state.live.mip == MipMode::Off && !m_state.mipFilterNote.empty()) m_state.log.warning(m_state.mipFilterNote);
    if (m_state.live.texgen == TexgenAt::Hit && !m_state.texgenNote.empty()) m_state.log.warning(m_state.texgenNote);
    m_state.log.info("loaded " + path + ": " + std::to_string(scene->triangleCount()) + " triangles, " +
                     std::to_string(scene->lights.size()) + " lights, " + std::to_string(scene->textures.size()) +
                     " textures (load " + seconds(loadSeconds) + ", prepare " + seconds(t2 - t1) + ")");
    StageTimes times;
    times.load = loadSeconds;
    times.prepare = t2 - t1;
    submit("load", false, t1 - loadSeconds, times);
    return true;
}

bool Session::extract(std::shared_ptr<const RenderScene>& out, std::shared_ptr<const SceneGraphBinding>& graph,
                      double& secondsTaken) {
    if (!m_state.doc) return false;
    std::vector<std::string> warnings;
    double t0 = nowSeconds();
    try {
        auto g = std::make_shared<SceneGraphBinding>();
        out = std::make_shared<const RenderScene>(
            extractScene(m_state.doc->root.get(), m_state.doc->path, extractOptions(), warnings, g.get()));
        graph = std::move(g);
    } catch (const std::exception& e) {
        // The edit made the graph unrenderable (e.g. every triangle removed):
        // keep tracing the last good extraction and say why.
        m_state.log.error(e.what());
        return false;
    }
    secondsTaken = nowSeconds() - t0;
    m_state.sceneWarnings = warnings;
    return true;
}

ExtractOptions Session::extractOptions() {
    ExtractOptions o = extractOptionsFor(m_state.live);
    auto& nodes = m_state.instancedNodes;
    nodes.erase(std::remove_if(nodes.begin(), nodes.end(), [](const auto& n) { return !n.valid(); }), nodes.end());
    for (const auto& n : nodes) o.instancedSubgraphs.push_back(n.get());
    return o;
}

std::vector<const osg::Node*> Session::instancedLive() const {
    std::vector<const osg::Node*> nodes;
    for (const auto& n : m_state.instancedNodes)
        if (n.valid()) nodes.push_back(n.get());
    return nodes;
}

void Session::adopt(std::shared_ptr<const RenderScene> scene, std::shared_ptr<const SceneGraphBinding> graph,
                    double prepareSeconds) {
    if (!m_state.scene || !sameBottomLevels(*m_state.scene, *scene)) {
        ++m_state.bottomLevelGeneration;
        ++m_state.geometryGeneration;
    } else if (!sameGeometry(*m_state.scene, *scene)) {
        ++m_state.geometryGeneration;  // instance transforms alone
    }
    m_state.scene = std::move(scene);
    m_state.graph = std::move(graph);
    m_state.lastPrepareSeconds = prepareSeconds;
    const std::vector<std::string> phong = specularModelWarnings(*m_state.scene, SpecularModel::Phong);
    m_state.phongSpecularNote = phong.empty() ? std::string() : phong.front();
    GlLightingNotes lighting = glLightingNotes(*m_state.scene, LightingAt::Pixel, ViewerModel::Local);
    m_state.perPixelLightingNote = std::move(lighting.perPixelLighting);
    m_state.localViewerNote = std::move(lighting.localViewer);
    const std::vector<std::string> mip =
        mipFilterWarnings(*m_state.scene, MipMode::Off, m_state.live.width, m_state.live.height);
    m_state.mipFilterNote = mip.empty() ? std::string() : mip.front();
    const std::vector<std::string> texgen =
        texgenWarnings(*m_state.scene, TexgenAt::Hit, m_state.live.mip, m_state.live.width, m_state.live.height);
    m_state.texgenNote = texgen.empty() ? std::string() : texgen.front();
    m_state.subtreeTriangles.clear();
    for (size_t i = 0; i < m_state.graph->drawables.size(); ++i)
        for (const osg::Node* n : m_state.graph->drawables[i].nodePath)
            m_state.subtreeTriangles[n] += m_state.scene->drawables[i].triangleCount;
}

void Session::submit(const std::string& reason, bool lowResFirst, double editTime, StageTimes times) {
    if (!m_state.scene) return;
    if (m_state.live.accel != AccelKind::Embree && m_aov.running()) {
        // The OSG accelerators trace (and the new job rebuilds on) the graph
        // itself: the AOV pass over the old one stops first.
        stopAov();
    }
    RenderJob job;
    job.scene = m_state.scene;
    job.graph = m_state.graph;
    job.settings = m_state.live;
    job.geometryGeneration = m_state.geometryGeneration;
    job.lowResFirst = lowResFirst;
    job.reason = reason;
    job.sceneName = m_state.doc ? m_state.doc->path : "";
    job.editTime = editTime;
    job.times = times;
    job.budgetMs = m_state.liveBudgetMs;
    job.bottomLevelGeneration = m_state.bottomLevelGeneration;
    m_lastJob = m_controller.submit(std::move(job));
}

void Session::sceneEdited(EditScope scope, const std::string& what) {
    if (!m_state.doc) return;
    double t0 = nowSeconds();
    const char* fallback = scope == EditScope::Camera ? "camera" : scope == EditScope::Geometry ? "geometry" : "edit";
    m_state.edits.record(what.empty() ? fallback : what, m_state.doc->root.get(), scope != EditScope::Camera,
                         m_state.live.camera, m_state.userCamera, t0, 0.75, m_step ? &*m_step : nullptr,
                         instancedLive());
    if (scope != EditScope::Camera) m_state.doc->dirty = true;
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const SceneGraphBinding> graph;
    double prep = 0;
    if (!extract(scene, graph, prep)) return;
    const uint64_t generation = m_state.geometryGeneration;
    adopt(scene, graph, prep);
    StageTimes times;
    times.prepare = prep;
    submit(scope == EditScope::Camera ? "camera" : "edit", scope == EditScope::Camera, t0, times);
    EditCost& cost = m_state.lastEdit;
    cost = EditCost{};
    cost.what = m_state.edits.entries().empty() ? what : m_state.edits.entries()[m_state.edits.current()].label;
    cost.job = m_lastJob;
    cost.reextracted = true;
    cost.triangles = m_state.scene->triangleCount();
    cost.geometryChanged = m_state.geometryGeneration != generation;
}

bool Session::applyTransformEdit(const TransformEdit& edit, const std::string& what) {
    if (!m_state.doc) return false;
    try {
        validateTransformEdit(edit);
    } catch (const std::exception& e) {
        m_state.transformError = e.what();
        m_state.log.error(e.what());
        return false;
    }
    m_state.transformError.clear();
    if (m_state.live.accel != AccelKind::Embree) {
        // The OSG accelerators walk the graph's matrices while they trace.
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();
    }
    TransformStep step;
    step.node = edit.node.get();
    step.before = captureTransform(*edit.node);
    specula::applyTransformEdit(edit);
    step.after = captureTransform(*edit.node);
    m_step = step;  // for the undo step recorded below
    struct Clear {
        std::optional<TransformStep>& s;
        ~Clear() { s.reset(); }
    } clear{m_step};
    // What a moved transform re-prepares: when everything below it is traced
    // through instances, their matrices alone (and the render thread builds
    // a new top level over the same bottom levels); else the whole graph is
    // re-extracted, with the node's subtree instanced from now on so that
    // its next moves (a drag) take the first way.
    std::string why;
    if (moveTransform(*edit.node, what, why, true)) return true;
    const bool instancing = extractOptionsFor(m_state.live).instancing;
    auto& nodes = m_state.instancedNodes;
    if (instancing &&
        std::none_of(nodes.begin(), nodes.end(), [&](const auto& n) { return n.get() == edit.node.get(); }))
        nodes.emplace_back(edit.node.get());
    sceneEdited(EditScope::Geometry, what);
    m_state.lastEdit.fullReason = why;
    return true;
}

bool Session::moveTransform(const osg::Transform& node, const std::string& what, std::string& why, bool record) {
    if (!m_state.hasScene() || !m_state.graph) {
        why = "no scene";
        return false;
    }
    if (m_state.live.accel != AccelKind::Embree) {
        why = std::string("the ") + toString(m_state.live.accel) + " accelerator traces the graph itself";
        return false;
    }
    const double t0 = nowSeconds();
    auto moved = std::make_shared<RenderScene>();
    if (!moveInstances(*m_state.scene, *m_state.graph, node, extractOptions(), *moved, why)) return false;
    if (record) {
        m_state.edits.record(what.empty() ? "geometry" : what, m_state.doc->root.get(), true, m_state.live.camera,
                             m_state.userCamera, t0, 0.75, m_step ? &*m_step : nullptr, instancedLive());
        m_state.doc->dirty = true;
    }
    const uint64_t generation = m_state.geometryGeneration;
    const double prep = nowSeconds() - t0;
    adopt(moved, m_state.graph, prep);
    StageTimes times;
    times.prepare = prep;
    submit(record ? "edit" : what, false, t0, times);
    EditCost& cost = m_state.lastEdit;
    cost = EditCost{};
    cost.what =
        !record || m_state.edits.entries().empty() ? what : m_state.edits.entries()[m_state.edits.current()].label;
    cost.job = m_lastJob;
    cost.reextracted = false;
    cost.instanceUpdate = true;
    cost.triangles = m_state.scene->triangleCount();
    cost.geometryChanged = m_state.geometryGeneration != generation;
    return true;
}

void Session::restart(const std::string& reason) {
    submit(reason, false, nowSeconds(), StageTimes{});
}

void Session::setUserCamera(const CameraDef& c) {
    m_state.userCamera = true;
    const Vec3d origin = m_state.scene ? m_state.scene->origin : Vec3d();  // c is in the scene frame
    m_state.live.camera.eye = Vec3d(c.eye) + origin;
    m_state.live.camera.center = Vec3d(c.center) + origin;
    m_state.live.camera.up = c.up;
    m_state.live.camera.fovyDeg = c.fovyDeg;
    m_state.edit.camera = m_state.live.camera;
    sceneEdited(EditScope::Camera, "camera");
}

void Session::resetCamera() {
    m_state.userCamera = false;
    m_state.live.camera = m_state.initialCamera;
    m_state.edit.camera = m_state.initialCamera;
    ++m_state.cameraVersion;
    sceneEdited(EditScope::Camera, "home camera");
}

bool Session::saveScene(const std::string& pathIn) {
    if (!m_state.doc) {
        m_state.log.error("save: no scene loaded");
        return false;
    }
    std::string path = pathIn.empty() ? m_state.savePath : pathIn;
    if (m_state.live.accel != AccelKind::Embree) {
        // Saving takes the kdtree accelerator's kd-trees off the graph for a moment.
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();  // it traces the graph too (the OSG accelerators)
    }
    try {
        saveSceneAtomic(m_state.doc->root.get(), path);
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    m_state.doc->path = path;
    m_state.doc->dirty = false;
    m_state.edits.markSaved();
    m_state.savePath = path;
    m_state.log.info("saved " + path);
    return true;
}

bool Session::saveImage(const std::string& path) {
    const std::optional<AovKind> buffer = m_state.view.buffer;
    if (buffer && !m_state.aov.buffers) {
        m_state.log.error(std::string("save image: the ") + toString(*buffer) + " buffer is not computed yet");
        return false;
    }
    if (!buffer && m_state.result.width == 0) {
        m_state.log.error("save image: nothing rendered yet");
        return false;
    }
    try {
        if (buffer)
            writeImage(aovImage(*m_state.aov.buffers, *buffer, aovEncodingForPath(path)), path);
        else
            writeImage(m_state.result, path);
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    std::string what =
        buffer ? std::string(" (") + toString(*buffer) + (m_state.aovCurrent() ? ")" : ", before the last edit)") : "";
    if (!buffer &&
        (m_state.progress.state == RenderState::Building || m_state.progress.state == RenderState::Rendering))
        what = " (the render was still in progress)";
    m_state.log.info("saved image " + path + what);
    return true;
}

bool Session::exportTimings(const std::string& path) {
    ExportFormat f = exportFormatFor(path);
    try {
        writeTextFileAtomic(path, m_state.history.format(f));
    } catch (const std::exception& e) {
        m_state.log.error(e.what());
        return false;
    }
    m_state.log.info(std::string("exported ") + std::to_string(m_state.history.records().size()) + " timings as " +
                     toString(f) + " to " + path);
    return true;
}

void Session::pickPixel(int x, int y) {
    if (!m_state.scene) return;
    const RenderSettings& s = m_state.live;
    if (x < 0 || y < 0 || x >= s.width || y >= s.height) return;
    PickedPixel p;
    p.x = x;
    p.y = y;
    p.width = s.width;
    p.height = s.height;
    if (m_state.result.width == s.width && m_state.result.height == s.height) p.color = m_state.result.at(x, y);
    AccelSnapshot snap = m_controller.snapshot();
    if (snap.accel && snap.geometryGeneration == m_state.geometryGeneration) {
        // Built for the same triangles as the current scene, whose camera
        // is the one the result view shows.
        Tracer tracer(*m_state.scene, *snap.accel, s);
        Hit hit;
        if (snap.accel->intersect(tracer.primaryRay(x, y), hit)) {
            p.triangle = int(hit.prim);
            const DrawableLink& d = m_state.graph->forHit(*m_state.scene, hit.prim, hit.instance);
            if (m_state.pickSelects || m_state.selection.empty()) {
                m_state.selection.set(d.nodePath);
                m_state.revealSelection = true;
            }
        }
    }
    m_state.picked = p;
    m_state.inspectedBefore.reset();
    m_state.inspected.reset();
    inspectPicked();
}

void Session::inspectPicked() {
    if (!m_state.scene || !m_state.picked) return;
    const PickedPixel& p = *m_state.picked;
    const RenderSettings& s = m_state.live;
    if (p.width != s.width || p.height != s.height) return;  // picked at another resolution
    AccelSnapshot snap = m_controller.snapshot();
    if (!snap.accel || snap.geometryGeneration != m_state.geometryGeneration) return;
    // The same code path as the render (core/inspect/inspect.h), on the UI thread:
    // one pixel is microseconds. Accelerators may be traced by many threads.
    try {
        auto tree = std::make_shared<const RayTree>(inspectPixel(*m_state.scene, *snap.accel, s, p.x, p.y));
        if (m_state.inspected) m_state.inspectedBefore = m_state.inspected;
        m_state.inspected = std::move(tree);
    } catch (const std::exception& e) {
        m_state.log.error(std::string("inspector: ") + e.what());
    }
}

void Session::applySettingsEdit() {
    if (sameSettings(m_state.edit, m_state.live) && m_state.budgetMs == m_state.liveBudgetMs) return;
    RenderSettings candidate = m_state.edit;
    candidate.camera = m_state.live.camera;
    try {
        candidate.validate();
        if (!(m_state.budgetMs >= 0 && m_state.budgetMs < 1e9))
            throw Error("budget: " + std::to_string(m_state.budgetMs) + " ms is not a time (0: off)");
    } catch (const std::exception& e) {
        m_state.settingsError = e.what();
        return;
    }
    m_state.settingsError.clear();
    m_state.liveBudgetMs = m_state.budgetMs;
    m_state.live = candidate;
    m_state.edit.camera = candidate.camera;
    if (!m_state.doc) return;
    // Resolution and headlight change the extraction (home camera aspect,
    // the headlight); re-extracting is cheap next to the render and keeps
    // one path. The BVH stays when the triangles do.
    double t0 = nowSeconds();
    std::shared_ptr<const RenderScene> scene;
    std::shared_ptr<const SceneGraphBinding> graph;
    double prep = 0;
    if (!extract(scene, graph, prep)) return;
    adopt(scene, graph, prep);
    StageTimes times;
    times.prepare = prep;
    submit("settings", false, t0, times);
}

void Session::execute(Commands& cmd) {
    bool edited = false;
    EditScope scope = EditScope::Shading;
    std::string what;
    for (const Command& c : cmd.take()) {
        switch (c.kind) {
            case Command::Kind::Load:
                loadScene(c.path);
                break;
            case Command::Kind::Save:
                saveScene(c.path);
                break;
            case Command::Kind::SceneEdited:
                // Several edits in one frame: one extraction, the widest scope.
                if (!edited || c.scope == EditScope::Geometry) scope = c.scope;
                if (!c.path.empty()) what = c.path;
                edited = true;
                break;
            case Command::Kind::Undo:
                undo();
                break;
            case Command::Kind::Redo:
                redo();
                break;
            case Command::Kind::HistoryJump:
                jumpToHistory(size_t(std::max(c.x, 0)));
                break;
            case Command::Kind::RevertToFile:
                revertToFile();
                break;
            case Command::Kind::ApplyPreset:
                applyPreset(c.path);
                break;
            case Command::Kind::SavePreset:
                savePreset(c.path);
                break;
            case Command::Kind::Restart:
                restart();
                break;
            case Command::Kind::Cancel:
                m_controller.cancel();
                break;
            case Command::Kind::SaveImage:
                saveImage(c.path);
                break;
            case Command::Kind::ExportTimings:
                exportTimings(c.path);
                break;
            case Command::Kind::PickPixel:
                pickPixel(c.x, c.y);
                break;
            case Command::Kind::ResetCamera:
                resetCamera();
                break;
            case Command::Kind::Quit:
                break;  // the window's business
            case Command::Kind::StartSweep:
                startSweep();
                break;
            case Command::Kind::CancelSweep:
                m_sweep.cancel();
                break;
            case Command::Kind::StartBench:
                startBench();
                break;
            case Command::Kind::CancelBench:
                m_bench.cancel();
                break;
            case Command::Kind::EditTransform: {
                TransformEdit e;
                e.node = c.node ? c.node->asTransform() : nullptr;
                e.matrix = c.matrix;
                applyTransformEdit(e, c.path);
                break;
            }
            case Command::Kind::AddLight:
            case Command::Kind::RemoveLight: {
                if (!m_state.doc) break;
                // The OSG accelerators walk the graph while they trace: stop
                // them before its structure changes. Embree traces its own copy.
                if (m_state.live.accel != AccelKind::Embree) {
                    m_controller.cancel();
                    m_controller.waitIdle(600.0);
                    stopAov();  // it traces the graph too (the OSG accelerators)
                }
                try {
                    if (c.kind == Command::Kind::AddLight) {
                        const RenderScene* s = m_state.scene.get();
                        Vec3 p = s ? s->boundCenter + Vec3(0, 0, 0.6f * s->boundRadius) : Vec3(0, 0, 1);
                        osg::LightSource* ls = addLight(m_state.doc->root.get(), osg::Vec4(p.x, p.y, p.z, 1.f));
                        m_state.log.info("added " + ls->getName() + " (GL_LIGHT" +
                                         std::to_string(ls->getLight()->getLightNum()) + ")");
                    } else if (auto* ls = dynamic_cast<osg::LightSource*>(c.node.get())) {
                        if (m_state.selection.contains(ls)) m_state.selection.clear();
                        removeLight(m_state.doc->root.get(), ls);
                        m_state.log.info("removed " + ls->getName());
                    }
                } catch (const std::exception& e) {
                    m_state.log.error(e.what());
                    break;
                }
                if (!edited) scope = EditScope::Shading;
                what = c.kind == Command::Kind::AddLight ? "add light" : "remove light";
                edited = true;
                break;
            }
        }
    }
    if (edited) sceneEdited(scope, what);
}

void Session::update() {
    m_controller.releaseRetired();
    for (const PassReport& r : m_controller.takeReports()) {
        if (!r.error.empty()) {
            m_state.log.error("render failed: " + r.error);
            continue;
        }
        TimingRecord t;
        t.job = r.job;
        t.scene = r.sceneName;
        t.reason = r.reason;
        t.settings = r.settings;
        t.threads = r.threads;
        t.passScale = r.passScale;
        t.completed = r.completed;
        t.accelReused = r.accelReused;
        t.times = r.times;
        t.rays = r.rays;
        if (r.completed && r.editTime > 0) t.editToImage = r.finishTime - r.editTime;
        t.memory = r.memory;
        EditCost& cost = m_state.lastEdit;
        if (r.job == cost.job && !cost.known) {
            // The job's first pass report carries its accelerator step.
            // The accelerator's own count of what it built (0 when reused).
            cost.known = true;
            cost.bvhBuilds = r.built.bottomLevel + r.built.topLevel;
            cost.bottomLevelBuilds = r.built.bottomLevel;
            cost.topLevelCommits = r.built.topLevel;
            cost.buildSeconds = r.times.build;
        }
        m_state.history.add(t);
        if (r.completed && r.passScale == 1 && r.job == m_lastJob) {
            inspectPicked();
            updateDepthHint();
        }
    }
    // One read of both: a job that finishes between two reads would show
    // Done before its last tiles are taken (the image "complete" a frame early)
    // or its last tiles taken while the progress still says Rendering.
    m_controller.takeDirty(m_state.result, m_state.resultDirty, &m_state.progress);
    setStatus(m_state.tradeoff, m_sweep.status());
    m_state.bench.status = m_bench.status();
    updateAov();
    // With no window taking them (headless use), keep the list bounded.
    if (m_state.resultDirty.size() > 8192) {
        m_state.resultDirty.clear();
        m_state.resultDirty.push_back({0, 0, m_state.result.width, m_state.result.height});
    }
    applySettingsEdit();
}

void Session::stopAov() {
    m_aov.reset();
    m_state.aov.computing = false;
    m_state.aov.pendingScene.reset();
}

void Session::updateAov() {
    AovView& a = m_state.aov;
    if (std::shared_ptr<const AovBuffers> done = m_aov.take()) {
        a.buffers = std::move(done);
        a.scene = std::move(a.pendingScene);
        a.settings = a.pendingSettings;
        a.computing = false;
    } else if (a.computing && !m_aov.running()) {
        a.computing = false;  // cancelled or failed
        a.pendingScene.reset();
        if (std::string e = m_aov.error(); !e.empty()) m_state.log.error("AOV buffers: " + e);
    }
    const std::shared_ptr<const RenderScene>& scene = m_state.scene;
    if (!m_state.view.buffer || !scene) {
        if (m_aov.running()) m_aov.reset();  // nobody looks at it: leave the CPU to the render
        a.computing = false;
        a.pendingScene.reset();
    } else if (!m_state.aovCurrent()) {
        const bool inFlight = a.computing && a.pendingScene == scene && sameSettings(a.pendingSettings, m_state.live);
        if (!inFlight) {
            if (a.computing) {
                m_aov.reset();
                a.computing = false;
                a.pendingScene.reset();
            }
            // After the colour render (the two would share two cores), with
            // the accelerator it built for these triangles.
            AccelSnapshot snap = m_controller.snapshot();
            if (!m_controller.busy() && snap.accel && snap.geometryGeneration == m_state.geometryGeneration) {
                AovJob job;
                job.scene = scene;
                job.accel = snap.accel;
                job.settings = m_state.live;
                a.pendingScene = scene;
                a.pendingSettings = m_state.live;
                a.computing = true;
                m_aov.start(std::move(job));
            }
        }
    }
    if (m_state.view.buffer && a.buffers && (a.shownFrom != a.buffers.get() || a.shownKind != *m_state.view.buffer)) {
        a.shown = aovImage(*a.buffers, *m_state.view.buffer, AovEncoding::Display);
        a.shownFrom = a.buffers.get();
        a.shownKind = *m_state.view.buffer;
        ++a.version;
    }
}

bool Session::startSweep() {
    TradeoffState& t = m_state.tradeoff;
    t.error.clear();
    if (!m_state.doc || !m_state.scene) {
        t.error = "no scene loaded";
        return false;
    }
    SweepOptions opt;
    try {
        std::stringstream lines(t.axes);
        std::string line;
        while (std::getline(lines, line)) {
            size_t a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
            if (a == std::string::npos) continue;
            opt.axes.push_back(parseSweepAxis(line.substr(a, b - a + 1)));
        }
        if (opt.axes.empty()) throw Error("sweep: give at least one KEY=V1,V2,... line");
        if (t.repeat < 1) throw Error("sweep: repeat must be at least 1");
    } catch (const std::exception& e) {
        t.error = e.what();
        return false;
    }
    // The OSG accelerators change the graph while they build: stop them
    // before copying it (Embree traces its own copy of the triangles).
    const bool osgAccel = m_state.live.accel != AccelKind::Embree;
    if (osgAccel) {
        m_controller.cancel();
        m_controller.waitIdle(600.0);
        stopAov();  // it traces the graph too (the OSG accelerators)
    }
    opt.scene = m_state.doc->path;
    opt.graph = copySharedGraph(m_state.doc->root.get(), osg::CopyOp::DEEP_COPY_ALL);  // instances stay
    opt.base = m_state.live;
    opt.reference = defaultReference(m_state.live);
    opt.referenceLabel = "the live settings with 16 spp, depth " + std::to_string(opt.reference.depth) +
                         ", anisotropic filtering, embree";
    opt.repeat = t.repeat;
    opt.metric = t.metric;
    if (osgAccel) restart("sweep");
    m_sweep.start(std::move(opt));
    m_state.log.info("trade-off sweep started (" + std::to_string(t.repeat) + " repeats)");
    return true;
}

bool Session::waitForRender(double timeoutSeconds) {
    bool ok = m_controller.waitIdle(timeoutSeconds);
    update();
    return ok;
}

bool Session::waitForAov(double timeoutSeconds) {
    const double end = nowSeconds() + timeoutSeconds;
    while (nowSeconds() < end) {
        if (!waitForRender(std::max(0.0, end - nowSeconds()))) return false;
        if (m_state.aovCurrent()) return true;
        if (!m_state.aov.computing && !m_state.view.buffer) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
}

}  // namespace specula::gui
