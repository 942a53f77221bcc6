#pragma once
/// Commands: the few requests panels make of the application (panels
/// reach the engine only through these): load, save, "the scene was
/// edited", restart, cancel, save the image, export the timings, pick a
/// pixel, reset the camera, quit.
/// Panels queue them while drawing; the application runs them once a frame,
/// after all panels have drawn. Panels may edit the OSG graph directly (on
/// the UI thread) and then say so with sceneEdited().
#include <osg/Matrixd>
#include <osg/Node>
#include <osg/ref_ptr>
#include <string>
#include <vector>

namespace specula::gui {

/// What an edit touched, which decides what is redone.
enum class EditScope {
    Shading,   // lights, materials, Photorealism flags: re-extract, keep the BVH when the triangles are the same
    Geometry,  // anything else in the graph: re-extract, the BVH is rebuilt when the triangles changed
    Camera,    // the GL view's camera moved: a low-resolution pass first
};

struct Command {
    enum class Kind {
        Load,
        Save,
        SceneEdited,
        Restart,
        Cancel,
        SaveImage,
        ExportTimings,
        PickPixel,
        ResetCamera,
        Quit,
        AddLight,
        RemoveLight,
        StartSweep,
        CancelSweep,
        StartBench,
        CancelBench,
        Undo,
        Redo,
        HistoryJump,
        RevertToFile,
        ApplyPreset,
        SavePreset,
        EditTransform,
    };
    Kind kind = Kind::Restart;
    std::string path;  // Load, Save, ...; SceneEdited: what was edited, for the undo history
    EditScope scope = EditScope::Shading;
    int x = 0, y = 0;
    osg::ref_ptr<osg::Node> node;  // RemoveLight: the LightSource; EditTransform: the transform
    osg::Matrixd matrix;           // EditTransform: its new local matrix

    static Command of(Kind k, const std::string& path = "") {
        Command c;
        c.kind = k;
        c.path = path;
        return c;
    }
};

class Commands {
public:
    void load(const std::string& path) { push(Command::of(Command::Kind::Load, path)); }
    /// Saves as .osgt; an empty path saves to the document's own path.
    void save(const std::string& path = "") { push(Command::of(Command::Kind::Save, path)); }
    /// `what` names the edit in the undo history ("light", "material", ...).
    void sceneEdited(EditScope scope = EditScope::Shading, const std::string& what = "") {
        Command c = Command::of(Command::Kind::SceneEdited, what);
        c.scope = scope;
        push(c);
    }
    /// Edit > Undo / Redo, a step of the history list, Revert to file.
    void undo() { push(Command::of(Command::Kind::Undo)); }
    void redo() { push(Command::of(Command::Kind::Redo)); }
    void historyJump(int step) {
        Command c = Command::of(Command::Kind::HistoryJump);
        c.x = step;
        push(c);
    }
    void revertToFile() { push(Command::of(Command::Kind::RevertToFile)); }
    /// A preset (name or file): its settings, and its camera when it has one.
    void applyPreset(const std::string& nameOrFile) { push(Command::of(Command::Kind::ApplyPreset, nameOrFile)); }
    /// The live settings and camera as a preset NAME in the user's preset folder.
    void savePreset(const std::string& name) { push(Command::of(Command::Kind::SavePreset, name)); }
    void restartRender() { push(Command::of(Command::Kind::Restart)); }
    void cancelRender() { push(Command::of(Command::Kind::Cancel)); }
    void saveImage(const std::string& path) { push(Command::of(Command::Kind::SaveImage, path)); }
    /// The format follows the extension: .md, .csv, else JSON.
    void exportTimings(const std::string& path) { push(Command::of(Command::Kind::ExportTimings, path)); }
    void pickPixel(int x, int y) {
        Command c = Command::of(Command::Kind::PickPixel);
        c.x = x;
        c.y = y;
        push(c);
    }
    void resetCamera() { push(Command::of(Command::Kind::ResetCamera)); }
    void quit() { push(Command::of(Command::Kind::Quit)); }
    /// Structural edits go through the application, which first stops a
    /// render that traces the graph itself (the OSG accelerators).
    void addLight() { push(Command::of(Command::Kind::AddLight)); }
    void removeLight(osg::Node* lightSource) {
        Command c = Command::of(Command::Kind::RemoveLight);
        c.node = lightSource;
        push(c);
    }
    /// A transform node gets a new local matrix (Session::applyTransformEdit:
    /// refused with a message when the matrix is not a valid transform).
    void editTransform(osg::Node* transform, const osg::Matrixd& matrix, const std::string& what = "transform") {
        Command c = Command::of(Command::Kind::EditTransform, what);
        c.node = transform;
        c.matrix = matrix;
        push(c);
    }

    /// The trade-off panel's sweep (AppState::tradeoff's axes and repeat), in the background.
    void startSweep() { push(Command::of(Command::Kind::StartSweep)); }
    void cancelSweep() { push(Command::of(Command::Kind::CancelSweep)); }
    /// The timings panel's benchmark (AppState::bench), in the background.
    void startBench() { push(Command::of(Command::Kind::StartBench)); }
    void cancelBench() { push(Command::of(Command::Kind::CancelBench)); }

    void push(const Command& c) { m_list.push_back(c); }
    bool empty() const { return m_list.empty(); }
    bool has(Command::Kind k) const {
        for (const auto& c : m_list)
            if (c.kind == k) return true;
        return false;
    }
    const std::vector<Command>& list() const { return m_list; }
    std::vector<Command> take() {
        std::vector<Command> l;
        l.swap(m_list);
        return l;
    }

private:
    std::vector<Command> m_list;
};

}  // namespace specula::gui
