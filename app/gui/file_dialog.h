#pragma once
/// The workbench's file dialog, drawn with ImGui inside the window (no
/// native dialog: the workbench runs under Xvfb and over SSH as well). One
/// modal popup with the folder as an absolute path (typed, or reached with
/// Up and by double-clicking folders), the folder's entries (folders first,
/// files filtered by extension), a file-name field and the absolute target.
/// Saving over an existing file asks first. A failed write keeps the dialog
/// open with the error (setError), so the user can pick another place.
///
/// The dialog's state and actions (navigate, accept, confirm) are plain
/// methods so tests drive exactly what the buttons do; draw() only lays
/// them out.
#include <ctime>
#include <functional>
#include <string>
#include <vector>

namespace specula::gui {

/// What a chosen path is for; the workbench runs the matching action.
enum class FileAction { None, OpenScene, SaveSceneAs, SaveImage, ExportBench, ExportJobLog };

/// "<scene>-<what>-YYYYMMDD-HHMMSS<ext>" from the scene file's stem and the
/// local time `t` ("glass-render-20261218-171502.png"); "untitled" without a scene.
std::string defaultFileName(const std::string& scenePath, const std::string& what, const std::string& ext,
                            std::time_t t);

class FileDialog {
public:
    enum class Mode { Open, Save };
    struct Entry {
        std::string name;
        bool folder = false;
    };

    /// Opens the dialog (a popup titled `title`) in `folder` (made absolute;
    /// the current folder when it does not exist) with `name` in the name
    /// field. `extensions` (".png", ...) filter the files listed; empty lists all.
    void open(FileAction action, const std::string& title, Mode mode, const std::string& folder,
              const std::string& name, std::vector<std::string> extensions = {});
    /// Draws the popup while open. True in the frame a path was chosen
    /// (after the overwrite question, when there was one); then action()
    /// and chosen() say what and where. The dialog stays open until close().
    bool draw();

    bool isOpen() const { return m_open; }
    FileAction action() const { return m_action; }
    Mode mode() const { return m_mode; }
    const std::string& title() const { return m_title; }
    /// The folder shown, absolute and normalised.
    const std::string& folder() const { return m_folder; }
    std::string& name() { return m_name; }
    /// folder()/name(), absolute; a name that is itself an absolute path wins.
    std::string target() const;
    /// The current folder's entries: "..", when there is a parent, is not listed (Up does that).
    const std::vector<Entry>& entries() const { return m_entries; }

    /// Navigation: false (and error()) when `path` is not a readable folder.
    bool setFolder(const std::string& path);
    void up();
    bool enter(const std::string& childFolder);
    /// Re-reads the folder (after a write, say).
    void refresh();

    /// The OK button (or Enter): in Save mode an existing target asks
    /// first (confirmingOverwrite()); otherwise the path is chosen. A name
    /// that is a folder navigates into it instead. True when chosen.
    bool accept();
    bool confirmingOverwrite() const { return m_confirm; }
    /// The overwrite question's answers.
    void confirmOverwrite();
    void declineOverwrite() { m_confirm = false; }
    /// The chosen path (absolute), valid after accept()/confirmOverwrite() returned or draw() said so.
    const std::string& chosen() const { return m_chosen; }
    /// Shown in red under the name field (a write that failed, a bad folder); cleared by the next action.
    void setError(const std::string& e) { m_error = e; }
    const std::string& error() const { return m_error; }
    void close();
    /// Drawn under the name field while open (the Open dialog's reference toggle); reset by open().
    void setExtras(std::function<void()> extras) { m_extras = std::move(extras); }

private:
    void choose(const std::string& path);

    bool m_open = false, m_popupPending = false;
    FileAction m_action = FileAction::None;
    Mode m_mode = Mode::Save;
    std::string m_title;
    std::string m_folder, m_folderField, m_name;
    std::vector<std::string> m_extensions;
    std::vector<Entry> m_entries;
    bool m_confirm = false;
    bool m_justChosen = false;
    std::string m_chosen, m_error;
    std::function<void()> m_extras;
};

}  // namespace specula::gui
