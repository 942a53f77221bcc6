// `specula gui --bench-edit [--bench-edit-mode light|transform]`: the
// edit-to-image latency of a light change (or of a transform moved, as the
// transform panel moves it) and the UI frame time while rendering, measured
// in the real workbench (window, GL view, uploads and all), printed as medians.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <osg/NodeVisitor>

#include "app/gui/scene_edits.h"
#include "app/gui/workbench.h"
#include "core/base/error.h"
#include "core/scene/graph_checks.h"

namespace specula::gui {

namespace {

struct Summary {
    double median = 0, p90 = 0, min = 0, max = 0;
    size_t n = 0;
};

Summary summarize(std::vector<double> v) {
    Summary s;
    s.n = v.size();
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    s.p90 = v[std::min(v.size() - 1, size_t(0.9 * double(v.size())))];
    s.min = v.front();
    s.max = v.back();
    return s;
}

void print(const char* what, const Summary& s) {
    std::printf("  %-34s median %7.2f ms   p90 %7.2f ms   min %7.2f   max %7.2f   (n=%zu)\n", what, s.median * 1e3,
                s.p90 * 1e3, s.min * 1e3, s.max * 1e3, s.n);
}

/// The transform the transform benchmark moves: "Mirror.xform" when the scene
/// has it (a mirror moved, as the scaling aims name), else the first editable one.
osg::Transform* benchTransform(osg::Node* root, osg::NodePath& path) {
    struct Finder : osg::NodeVisitor {
        Finder() : osg::NodeVisitor(TRAVERSE_ACTIVE_CHILDREN) {}
        void apply(osg::Transform& t) override {
            if (specula::isEditableTransform(&t) && (!found || (t.getName() == "Mirror.xform" && !named))) {
                found = &t;
                path = getNodePath();
                named = t.getName() == "Mirror.xform";
            }
            traverse(t);
        }
        osg::Transform* found = nullptr;
        osg::NodePath path;
        bool named = false;
    } f;
    root->accept(f);
    path = f.path;
    return f.found;
}

}  // namespace

int Workbench::runBenchmark() {
    AppState& app = m_session.state();
    if (!app.hasScene()) throw Error("bench-edit: no scene loaded");
    // Frames until the latest job is Done; `shown`: when its image was all on
    // screen (the frame that uploaded its last tiles, which can be a frame
    // before the progress says Done).
    auto waitDone = [&](double timeout, double* shown = nullptr) {
        double t0 = nowSeconds();
        while (nowSeconds() - t0 < timeout) {
            frame();
            const RenderProgress& p = app.progress;
            if (shown && *shown == 0 && imageDelivered(p, m_session.lastJob(), !app.resultDirty.empty()))
                *shown = nowSeconds();
            if (p.job == m_session.lastJob() && p.state == RenderState::Done && app.resultDirty.empty()) return true;
            if (p.state == RenderState::Failed) throw Error("bench-edit: render failed: " + p.error);
        }
        return false;
    };
    if (!waitDone(300)) throw Error("bench-edit: the first render did not finish");
    for (int i = 0; i < 5; ++i) frame();

    const bool transformMode = m_options.benchEditMode == "transform";
    std::function<void(int)> edit;
    std::function<void()> undoEdits;
    std::string what;
    std::vector<LightNode> lights = findLights(app.doc->root.get());
    if (transformMode) {
        osg::NodePath path;
        osg::ref_ptr<osg::Transform> t = benchTransform(app.doc->root.get(), path);
        if (!t) throw Error("bench-edit: the scene has no MatrixTransform or PositionAttitudeTransform to move");
        const osg::Matrixd original = specula::localMatrix(*t);
        const double d = 0.02 * double(app.scene->boundRadius);
        edit = [this, t, original, d](int i) {
            // The transform panel's path: a new local matrix, as a command.
            m_commands.editTransform(t.get(), original * osg::Matrixd::translate((i % 2) ? d : -d, 0, 0), "transform");
        };
        undoEdits = [this, t, original] {
            TransformEdit e;
            e.node = t;
            e.matrix = original;
            m_session.applyTransformEdit(e, "bench restore");
        };
        what = "moves of " + nodePathString(path);
    } else {
        if (lights.empty()) throw Error("bench-edit: the scene has no LightSource to edit");
        const LightNode* target = &lights[0];
        for (const auto& l : lights)
            if (l.source->getLight() && l.source->getLight()->getLightNum() == 1) target = &l;
        osg::ref_ptr<osg::Light> light = target->source->getLight();
        const osg::Vec4 original = light->getDiffuse();
        edit = [this, light, original](int i) {
            // The same path as the light panel: edit the osg::Light, say so.
            float k = (i % 2) ? 1.0f : 0.6f;
            light->setDiffuse(osg::Vec4(original.r() * k + 0.1f, original.g() * k, original.b() * k, original.a()));
            m_commands.sceneEdited(EditScope::Shading);
        };
        undoEdits = [light, original] { light->setDiffuse(original); };
        what = "edits of the diffuse colour of " + target->pathString;
    }

    m_stats = {};
    std::vector<double> latency, threadLatency, prepare, build, render;
    size_t reused = 0;
    uint64_t editBuilds = 0, editBottomLevel = 0, editTopLevel = 0;  // AppState::lastEdit, summed
    uint64_t instanceUpdates = 0;
    std::string fullReason;
    const uint64_t buildsBefore = m_session.controller().buildCount();
    for (int i = 0; i < m_options.benchRepeat; ++i) {
        const double tEdit = nowSeconds();
        edit(i);
        double shown = 0;
        if (!waitDone(60, &shown)) throw Error("bench-edit: an edit's render did not finish");
        latency.push_back(shown - tEdit);  // after the frame that uploaded the last tiles and swapped
        for (const TimingRecord& r : app.history.records())
            if (r.job == m_session.lastJob() && r.completed && r.passScale == 1) {
                threadLatency.push_back(r.editToImage);
                prepare.push_back(r.times.prepare);
                build.push_back(r.times.build);
                render.push_back(r.times.render);
                reused += r.accelReused ? 1 : 0;
            }
        if (app.lastEdit.job == m_session.lastJob() && app.lastEdit.known) {
            editBuilds += app.lastEdit.bvhBuilds;
            editBottomLevel += app.lastEdit.bottomLevelBuilds;
            editTopLevel += app.lastEdit.topLevelCommits;
            instanceUpdates += app.lastEdit.instanceUpdate ? 1 : 0;
            if (!app.lastEdit.fullReason.empty()) fullReason = app.lastEdit.fullReason;
        }
        frame();  // one quiet frame between edits
    }
    undoEdits();
    if (!waitDone(60)) throw Error("bench-edit: the render after restoring the scene did not finish");
    const uint64_t builds = m_session.controller().buildCount() - buildsBefore;
    const FrameStats editStats = m_stats;

    // Camera moves: the preview pass, then the full image.
    std::vector<double> preview, full;
    CameraDef cam = app.scene->camera;
    for (int i = 0; i < m_options.benchRepeat; ++i) {
        const float a = 0.05f * float(i % 2 ? -1 : 1);
        Vec3 d = cam.eye - cam.center;
        cam.eye = cam.center + Vec3(d.x * std::cos(a) - d.y * std::sin(a), d.x * std::sin(a) + d.y * std::cos(a), d.z);
        const double t0 = nowSeconds();
        m_session.setUserCamera(cam);
        const uint64_t job = m_session.lastJob();
        bool sawPreview = false;
        double shown = 0;
        const double until = t0 + 60;
        while (nowSeconds() < until) {
            frame();
            if (!sawPreview)
                for (const TimingRecord& r : app.history.records())
                    if (r.job == job && r.passScale > 1 && r.completed) {
                        preview.push_back(nowSeconds() - t0);
                        sawPreview = true;
                    }
            const RenderProgress& p = app.progress;
            if (shown == 0 && imageDelivered(p, job, !app.resultDirty.empty())) shown = nowSeconds();
            if (p.job == job && p.state == RenderState::Done && app.resultDirty.empty()) break;
        }
        full.push_back((shown > 0 ? shown : nowSeconds()) - t0);
        frame();
    }
    m_stats = editStats;

    std::printf("bench-edit: %s at %dx%d, depth %d, %d render threads; %d %s\n", app.doc->path.c_str(), app.live.width,
                app.live.height, app.live.depth, app.history.lastComplete() ? app.history.lastComplete()->threads : 0,
                m_options.benchRepeat, what.c_str());
    print("edit -> complete image on screen", summarize(latency));
    print("edit -> last tile (render thread)", summarize(threadLatency));
    print("  prepare (re-extraction)", summarize(prepare));
    print("  BVH build", summarize(build));
    print("  render", summarize(render));
    std::printf("  BVH: reused in %zu of %zu renders, %llu builds during the benchmark\n", reused, render.size(),
                (unsigned long long)builds);
    std::printf("  per edit (AppState::lastEdit): %llu BVH builds, %llu bottom-level, %llu top-level re-commits\n",
                (unsigned long long)editBuilds, (unsigned long long)editBottomLevel, (unsigned long long)editTopLevel);
    if (transformMode)
        std::printf("  instance updates (no re-extraction): %llu of %d edits%s%s\n",
                    (unsigned long long)instanceUpdates, m_options.benchRepeat,
                    fullReason.empty() ? "" : "; last full re-extraction: ", fullReason.c_str());
    print("UI frame work while rendering", summarize(m_stats.frameWork));
    print("  input + panels (ImGui)", summarize(m_stats.panels));
    print("  session (commands, extraction)", summarize(m_stats.session));
    print("  GL view (OSG frame when needed)", summarize(m_stats.osg));
    print("  tile uploads (glTexSubImage2D)", summarize(m_stats.upload));
    print("  ImGui GL render + swap", summarize(m_stats.present));
    print("UI frame interval while rendering", summarize(m_stats.frameInterval));
    print("UI frame applying the edit", summarize(m_stats.editFrames));
    std::printf("camera moves (%d, about the centre):\n", m_options.benchRepeat);
    print("  move -> 1/4-resolution preview", summarize(preview));
    print("  move -> complete image on screen", summarize(full));
    app.doc->dirty = false;  // the benchmark's edits are not the user's
    return 0;
}

}  // namespace specula::gui
