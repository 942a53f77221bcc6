#pragma once
/// Session: the workbench without its window. Owns the AppState and the
/// background RenderController and runs the panels' Commands: loading,
/// re-extracting after edits (reusing the BVH when the triangles did not
/// change), restarting renders, saving. Everything here runs on the UI
/// thread and needs no GL context, so headless tests drive it directly.
#include <optional>
#include <string>

#include "app/gui/aov_runner.h"
#include "app/gui/app_state.h"
#include "app/gui/bench_runner.h"
#include "app/gui/commands.h"
#include "app/gui/render_controller.h"
#include "app/gui/scene_edits.h"
#include "app/gui/sweep_runner.h"

namespace specula::gui {

class Session {
public:
    /// `settings` are the starting render settings (command-line flags).
    explicit Session(const RenderSettings& settings = {});
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    AppState& state() { return m_state; }
    const AppState& state() const { return m_state; }
    RenderController& controller() { return m_controller; }
    SweepRunner& sweep() { return m_sweep; }
    AovRunner& aovRunner() { return m_aov; }
    BenchRunner& benchRunner() { return m_bench; }

    /// Loads a scene file and starts rendering it. On failure the error goes
    /// to the log, the previous scene stays, and false is returned.
    bool loadScene(const std::string& path);
    /// The same for a graph already in memory; `name` stands for its file.
    bool openGraph(osg::ref_ptr<osg::Node> root, const std::string& name, double loadSeconds = 0);

    /// Runs (and clears) the queued commands. Quit and ResetCamera's GL part
    /// are the window's business; they are left for it to read before.
    void execute(Commands& cmd);

    /// Once a frame: picks up finished tiles and pass reports, releases what
    /// the render thread is done with, and applies settings edits.
    void update();

    /// The GL view's camera moved: the trace follows it (low-resolution pass first).
    /// `camera` is in the current scene's frame (RenderScene::origin added back here).
    void setUserCamera(const CameraDef& camera);
    /// Back to the scene's own camera (the command line's, or OSG's home position).
    void resetCamera();

    /// Re-extracts after an edit of the graph and restarts the render;
    /// records the edit (named `what`) in the undo history.
    void sceneEdited(EditScope scope, const std::string& what = "");
    /// A transform edit (core/scene/graph_edits.h): validated (a refused
    /// edit changes nothing; its message goes to the log and
    /// AppState::transformError), applied to the graph, recorded for undo
    /// (`what` names the step) and re-prepared. The one place that decides
    /// what a moved transform re-prepares: when only instances lie below it,
    /// their matrices (moveInstances) and a new top level of the BVH; else
    /// the whole scene is re-extracted, with the node's subtree instanced
    /// from then on (AppState::instancedNodes). AppState::lastEdit counts it.
    bool applyTransformEdit(const TransformEdit& edit, const std::string& what = "transform");
    /// Edit > Undo / Redo / a step of the history list: restores the graph
    /// and camera of that step (the BVH is kept when the triangles are).
    /// False when there is nothing to go back or forward to.
    bool undo();
    bool redo();
    bool jumpToHistory(size_t step);
    /// Reads the document's file again, as a new (undoable) step.
    bool revertToFile();
    /// Applies a preset's settings; a camera in it (any of eye, center, up,
    /// fovy) replaces those of the current view, which the GL view then shows.
    bool applyPreset(const std::string& nameOrFile);
    /// Writes the live settings and camera as preset `name` (userPresetDir()).
    bool savePreset(const std::string& name);
    /// The current view as a `specula render` command line writing `out`
    /// (the program word: AppState::program).
    std::string commandLine(const std::string& out) const;
    void restart(const std::string& reason = "restart");
    bool saveScene(const std::string& path);
    /// Writes what the result view shows: the colour, or the selected AOV
    /// buffer in the encoding `specula render --aov` uses for that extension.
    bool saveImage(const std::string& path);
    /// The job log: every render pass (TimingHistory), as .md, .csv or JSON.
    bool exportTimings(const std::string& path);
    /// Starts the timings panel's benchmark (AppState::bench: accelerators,
    /// thread counts, repeats) with runBench on a deep copy of the graph and
    /// the live settings and camera; false (and bench.error) when the choice
    /// does not parse or no scene is loaded.
    bool startBench();
    /// Writes the last finished benchmark as `specula bench --out` does (.md, .csv, .json).
    bool exportBench(const std::string& path);
    /// The `specula bench` command line that measures what startBench measures.
    std::string benchCommandLine(const std::string& out) const;
    /// Traces the primary ray of pixel (x, y) and selects what it hits.
    void pickPixel(int x, int y);
    /// Re-traces the picked pixel for the ray inspector with the live settings.
    void inspectPicked();
    /// Recomputes AppState::depthHint for the finished render (app/gui/depth_hint.h).
    void updateDepthHint();

    /// Starts the trade-off sweep (AppState::tradeoff's axes, repeat) on a
    /// deep copy of the graph with the live settings as the base and
    /// defaultReference(live) as the reference; false (and tradeoff.error)
    /// when the axes do not parse or no scene is loaded.
    bool startSweep();

    /// The id of the last job submitted (0: none).
    uint64_t lastJob() const { return m_lastJob; }
    /// Waits for the render thread to finish everything queued, then update()s.
    bool waitForRender(double timeoutSeconds);
    /// Waits for the render, then for the selected AOV buffer of the current
    /// scene and settings (update()s meanwhile); false on timeout.
    bool waitForAov(double timeoutSeconds);

private:
    /// extractOptionsFor the live settings, with AppState::instancedNodes.
    ExtractOptions extractOptions();
    /// The live graph's nodes in AppState::instancedNodes, for the undo history.
    std::vector<const osg::Node*> instancedLive() const;
    /// The instance-move way of applyTransformEdit (the graph already
    /// edited); false, with `why`, when only a re-extraction will do.
    /// `record`: an edit (recorded for undo); else an undo or redo step.
    bool moveTransform(const osg::Transform& node, const std::string& what, std::string& why, bool record);
    /// Undo or redo of a step that only changed one transform: `state` set
    /// back on the live graph's node and the scene re-prepared as an edit of
    /// it is. False (nothing done) when the step cannot be replayed that way.
    bool replayTransform(const HistoryEntry& target, const TransformStep& step, const TransformState& state,
                         const std::string& why);
    bool extract(std::shared_ptr<const RenderScene>& out, std::shared_ptr<const SceneGraphBinding>& graph,
                 double& seconds);
    void adopt(std::shared_ptr<const RenderScene> scene, std::shared_ptr<const SceneGraphBinding> graph,
               double prepareSeconds);
    void submit(const std::string& reason, bool lowResFirst, double editTime, StageTimes times);
    void applySettingsEdit();
    /// Puts a history step's graph (a copy of it) and camera in place and re-renders.
    void restore(const HistoryEntry& e, const osg::Node* currentGraph, const std::string& why);
    /// Replaces the document's graph, keeping the selection where the same
    /// child indices lead in the new one.
    void replaceRoot(osg::ref_ptr<osg::Node> root);
    /// Once a frame: takes a finished AOV computation, starts one when the
    /// selected buffer is out of date and the render is done, rebuilds the shown picture.
    void updateAov();
    /// Cancels and joins the AOV computation in flight.
    void stopAov();

    AppState m_state;
    RenderController m_controller;
    SweepRunner m_sweep;
    AovRunner m_aov;
    BenchRunner m_bench;
    uint64_t m_lastJob = 0;
    BenchOptions m_benchOptions;          // of the last startBench, without the graph (for the command line)
    std::optional<TransformStep> m_step;  // the transform edit being recorded (applyTransformEdit)
};

}  // namespace specula::gui
