#pragma once
/// What the workbench does with a path chosen in its file dialog: open a
/// scene, save it under a new name, save the image shown, export the
/// benchmark table or the job log. Every write goes to a temporary file in
/// the same folder, checked, then renamed over the target (the engine's
/// writeImage / writeTextFileAtomic, saveSceneAtomic for the scene), so a
/// failed write leaves no partial file and keeps an existing one intact.
#include <string>

#include "app/gui/file_dialog.h"

namespace specula::gui {

class Session;
struct AppState;

/// Opens AppState::fileDialog for `action`: outputs start in the folder
/// used last (else the working folder) with defaultFileName(); Open starts
/// in the scene's folder.
void openFileDialog(AppState& app, FileAction action);
/// Runs `action` on `path`: "" when it worked, else the error (also logged).
/// OpenScene is not run here (the window asks about unsaved edits first).
std::string runFileAction(Session& session, FileAction action, const std::string& path);

}  // namespace specula::gui
