#pragma once
/// `specula gui [SCENE] [render flags] [workbench flags]` and `specula` with
/// no verb: the workbench. Returns the process exit code.
namespace specula::gui {

int guiCommand(int argc, char** argv);

}  // namespace specula::gui
