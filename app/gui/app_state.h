#pragma once
/// AppState: what the workbench's panels read and edit. The scene document
/// (the OSG graph being edited and where it came from), its current
/// extraction, the live render settings and the copy the settings panel
/// edits, the selection, the traced image as displayed, the log, the timing
/// history and the render progress. UI thread only; no GL, no Embree.
#include <memory>
#include <optional>
#include <osg/Matrixd>
#include <osg/Node>
#include <osg/observer_ptr>
#include <osg/ref_ptr>
#include <string>
#include <unordered_map>
#include <vector>

#include "app/gui/bench_runner.h"
#include "app/gui/depth_hint.h"
#include "app/gui/edit_history.h"
#include "app/gui/file_dialog.h"
#include "app/gui/log.h"
#include "app/gui/render_controller.h"
#include "app/gui/timing_history.h"
#include "app/gui/tradeoff.h"
#include "core/base/image.h"
#include "core/inspect/aov.h"
#include "core/inspect/inspect.h"
#include "core/render/renderer.h"
#include "core/render/settings.h"
#include "core/scene/load_policy.h"
#include "core/scene/scene.h"
#include "core/scene/scene_graph_map.h"

namespace specula::gui {

/// The OSG graph being edited.
struct SceneDocument {
    osg::ref_ptr<osg::Node> root;
    std::string path;    // the file it was loaded from or last saved to
    bool dirty = false;  // edited since loaded or saved
};

/// The selected node, as the path from the root (holding references, so a
/// node removed from the graph stays valid until the selection changes).
struct Selection {
    std::vector<osg::ref_ptr<osg::Node>> path;

    bool empty() const { return path.empty(); }
    osg::Node* node() const { return path.empty() ? nullptr : path.back().get(); }
    osg::NodePath nodePath() const;
    bool contains(const osg::Node* n) const;
    void set(const osg::NodePath& p);
    void clear() { path.clear(); }
};

/// A pixel clicked in the result view: the ray inspector's input.
/// It stays pinned across re-renders.
struct PickedPixel {
    int x = 0, y = 0;
    int width = 0, height = 0;  // the render size it refers to
    int triangle = -1;          // the primary hit, -1 for the background
    Vec3 color;                 // the traced value when it was picked
};

/// HeatMap: the GL comparison's difference heat map (eval/gl_compare.h) of the GL view against the trace.
enum class CompareMode { Result, GlView, SideBySide, Wipe, HeatMap };

struct ViewOptions {
    float exposure = 0;  // EV: shown value = traced value * 2^exposure (0 shows the bytes `render` writes)
    CompareMode compare = CompareMode::Result;
    float wipe = 0.5f;  // wipe position, 0..1 of the image width
    float zoom = 0;     // 0: fit the window; else screen pixels per image pixel
    float panX = 0, panY = 0;
    /// The buffer shown instead of colour (an AOV, core/inspect/aov.h); empty: the colour.
    std::optional<AovKind> buffer;
    /// The GL view's play / pause: while playing, the simulation time
    /// (RenderSettings::time of `edit`, then `live`) follows the wall clock.
    bool playing = false;
    float timeRange = 10.f;  // the time slider's end, seconds (grows when the time passes it)
};

/// The selected AOV buffer of the current scene and settings, computed off
/// the UI thread (AovRunner) and recomputed after every edit while a buffer
/// is selected.
struct AovView {
    std::shared_ptr<const AovBuffers> buffers;  // the last complete computation (null: none yet)
    std::shared_ptr<const RenderScene> scene;   // what `buffers` were computed for
    RenderSettings settings;
    bool computing = false;                           // a computation for the current scene is in flight
    std::shared_ptr<const RenderScene> pendingScene;  // its inputs
    RenderSettings pendingSettings;
    /// `buffers` as the picture `specula render --aov` writes to an 8-bit
    /// file (AovEncoding::Display) of kind `shownKind`; `version` changes
    /// whenever it does (the result view re-uploads then).
    Image shown;
    AovKind shownKind = AovKind::Depth;
    const AovBuffers* shownFrom = nullptr;
    uint64_t version = 0;
};

/// What the ray inspector panel hands the GL viewport each frame.
struct InspectorView {
    int hoveredRay = -1;         // out: RayNode id under the mouse this frame, -1 none
    int hoveredLight = -1;       // out: with hoveredRay, the index into RayNode::lights of a hovered shadow ray
    bool showOffLights = false;  // in/out: also list lights that are off for the hit's material
};

/// The timings panel's benchmark: which configurations, how many repeats,
/// and the background bench's status (Session::startBench).
struct BenchPanel {
    bool embree = true, kdtree = false, none = false;  // accelerators to compare
    std::string threads = "1,2";                       // thread counts, as `specula bench --threads`
    int repeat = 3;
    std::string error;   // why the last start was refused
    BenchStatus status;  // copied from the runner once a frame
};

/// What the last scene edit re-prepared (Session::sceneEdited), so tests can
/// hold an edit to what it should cost ("a transform edit rebuilds no
/// bottom-level BVH" once transforms are instances).
struct EditCost {
    std::string what;                // the edit's history label
    uint64_t job = 0;                // the render job it submitted (0: none)
    bool reextracted = false;        // the render scene was extracted again from the graph
    size_t triangles = 0;            // triangles that extraction produced
    bool geometryChanged = false;    // a new geometry generation: the BVH cannot be reused
    bool known = false;              // the job's accelerator step has run; the counts below are set
    uint32_t bvhBuilds = 0;          // acceleration structures built for the job
    uint32_t bottomLevelBuilds = 0;  // of them over triangles (today's one flat BVH over all of them counts here)
    uint32_t topLevelCommits = 0;    // re-commits of an instance level alone (none without instancing)
    double buildSeconds = 0;
    /// The render scene was not re-extracted: the instances below a moved
    /// transform got their new matrices (moveInstances, core/scene/instance_moves.h).
    bool instanceUpdate = false;
    /// Why a transform edit re-extracted everything instead ("" otherwise).
    std::string fullReason;
};

/// The transform panel's fields (kept across frames: Euler angles are not a
/// function of the matrix at +-90 degrees, and a refused value stays shown).
/// Refilled from the node whenever its matrix is not the one they were filled from.
struct TransformFields {
    const osg::Node* node = nullptr;
    osg::Matrixd filledFrom;
    bool decomposable = true;  // the matrix is scale * rotation * translation (no shear)
    double translation[3] = {0, 0, 0};
    double euler[3] = {0, 0, 0};  // degrees about X, then Y, then Z
    double axis[3] = {0, 0, 1};
    double angle = 0;  // degrees about `axis`
    double scale[3] = {1, 1, 1};
    bool axisAngle = false;  // the rotation is edited as axis and angle
};

struct PanelVisibility {
    bool sceneTree = true, lights = true, material = true, renderSettings = true, timings = true, log = true;
    bool glView = true, result = true;
    bool inspector = true;  // the ray-path inspector
    bool tradeoff = false;  // the speed/accuracy sweep; View > Trade-off
    bool demo = false;      // ImGui's demo window (debug aid)
    bool transform = true;  // the selected transform's translation, rotation, scale
};

struct AppState {
    std::unique_ptr<SceneDocument> doc;              // null: no scene loaded
    std::shared_ptr<const RenderScene> scene;        // the current extraction of doc (null when none)
    std::shared_ptr<const SceneGraphBinding> graph;  // its drawables' OSG objects and node paths
    uint64_t geometryGeneration = 0;                 // changes when the extracted triangles change
    double lastPrepareSeconds = 0;                   // the last extraction's time
    std::vector<std::string> sceneWarnings;          // of the last extraction
    /// specularModelWarnings(scene, Phong) (core/render/specular_models.h), or empty:
    /// the render settings panel's note beside the specular model while it is phong.
    std::string phongSpecularNote;
    /// glLightingNotes(scene, Pixel, Local) (core/render/gl_lighting_difference.h),
    /// each or empty: the notes beside "lighting at" while it is pixel and
    /// beside "viewer" while it is local.
    std::string perPixelLightingNote;
    std::string localViewerNote;
    /// mipFilterWarnings(scene, Off, ...) (core/render/mip_difference.h), or empty:
    /// the note beside "mip mode" while it is off.
    std::string mipFilterNote;
    /// texgenWarnings(scene, Hit, ...) (core/render/texgen_difference.h), or
    /// empty: the note beside "texgen at" while it is hit.
    std::string texgenNote;
    /// What the document's file referenced (loaded, refused, ...) and the script
    /// callbacks removed, from its last read; empty for a graph not read from a file.
    LoadReport loadReport;
    /// Triangles under each node (drawables and their ancestors), from the extraction.
    std::unordered_map<const osg::Node*, uint32_t> subtreeTriangles;

    RenderSettings live;        // what is rendering
    RenderSettings edit;        // the render-settings panel edits this copy
    std::string settingsError;  // why `edit` was not applied
    /// The render-time budget in ms (--budget-ms; 0: off): the panel edits
    /// budgetMs, the render uses liveBudgetMs (eval/budget.h).
    double budgetMs = 0, liveBudgetMs = 0;
    CameraOverride initialCamera;  // from the command line; "Home" returns to it
    bool userCamera = false;       // the GL view's camera was moved; live.camera follows it
    /// Changes when the session sets the camera itself (undo, a preset's
    /// camera): the GL view takes live.camera (or the home camera) then.
    uint64_t cameraVersion = 0;
    /// Undo / redo: the graph and camera after every edit of the document.
    EditHistory edits;

    Selection selection;
    bool revealSelection = false;  // the tree panel opens and scrolls to the selection once
    std::optional<PickedPixel> picked;
    /// A pick selects what it hits (and so changes the material panel) only
    /// when this is on or nothing is selected; else the inspector offers to.
    bool pickSelects = false;
    /// The ray tree of the picked pixel, re-traced after every finished
    /// render (the pin survives edits), and the one before the last edit.
    std::shared_ptr<const RayTree> inspected, inspectedBefore;
    InspectorView inspectorView;
    /// The trade-off panel: what to sweep, the background sweep's status and its plot.
    TradeoffState tradeoff;

    /// The traced image as displayed (tiles copied in as they finish), and
    /// the rectangles changed since the GL texture was last updated.
    Image result;
    std::vector<TileRect> resultDirty;
    RenderProgress progress;
    AovView aov;

    Log log;
    TimingHistory history;
    ViewOptions view;
    PanelVisibility panels;

    /// The in-app file dialog (Save image, Export, Open, Save as); the
    /// workbench draws it and runs the chosen action (app/gui/file_actions.h).
    FileDialog fileDialog;
    std::string outputFolder;  // where the last image or table went (absolute); empty: the working folder
    BenchPanel bench;
    /// "Raise the depth to see through the glass", from the last finished render (empty: no hint).
    std::optional<DepthHint> depthHint;

    // Text fields of the panels (kept here so they survive frames).
    std::string savePath;
    std::string presetName = "my-view";
    std::string program = "specula";  // the first word of a copied command line (the workbench: its own binary)
    std::string commandLine;          // the last "Copy as command line", shown under the button

    /// What the last edit re-prepared and rebuilt.
    EditCost lastEdit;
    /// Why the last transform edit was refused ("" when it was applied).
    std::string transformError;
    TransformFields transformFields;

    /// Changes when what the bottom levels of an instanced BVH are built from
    /// changes (sameBottomLevels); equal with another geometryGeneration:
    /// only instance transforms moved, and the render thread builds a new top level alone.
    uint64_t bottomLevelGeneration = 0;
    /// Transforms the user has edited: extraction instances their subtrees'
    /// geometry even where one path reaches it (ExtractOptions::instancedSubgraphs),
    /// so the next edits of them are instance moves.
    std::vector<osg::observer_ptr<osg::Node>> instancedNodes;

    bool hasScene() const { return doc && scene; }
    /// aov.buffers describe the current extraction and the live settings.
    bool aovCurrent() const;
};

/// Every setting except the camera (which follows the GL view) is equal.
bool sameSettings(const RenderSettings& a, const RenderSettings& b);

}  // namespace specula::gui
