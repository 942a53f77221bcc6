#pragma once
/// The workbench's view as a `specula render` command line: the scene file,
/// every setting that changes the image and the camera (eye, center, up,
/// fovy) with digits enough to give back the same doubles and floats, so
/// the command writes exactly the image the workbench shows.
#include <string>
#include <vector>

#include "core/render/settings.h"

namespace specula::gui {

/// `specula render SCENE --width .. --out OUT`, each word quoted for a
/// POSIX shell where needed. `program` is the first word. `budgetMs` > 0
/// adds `--budget-ms` (which then chooses the depth, sampling, mip, culling
/// threshold and min weight afresh, as the workbench did) and, when the
/// settings name a thread count, `--threads` (the choice depends on it).
std::string renderCommandLine(const std::string& program, const std::string& scene, const RenderSettings& s,
                              const std::string& out, double budgetMs = 0);

/// `specula bench SCENE --accel A,B --threads 1,2 --repeat N <settings> [--out OUT]`:
/// the same settings and camera as renderCommandLine.
std::string benchCommandLine(const std::string& program, const std::string& scene, const RenderSettings& s,
                             const std::vector<AccelKind>& accels, const std::vector<int>& threads, int repeat,
                             const std::string& out);

struct AppState;
/// The workbench's current view (AppState::program, the document's file as
/// an absolute path, the live settings, camera and budget); "" with no scene.
std::string viewCommandLine(const AppState& app, const std::string& out);

/// A word as a POSIX shell reads it back unchanged ('…' when needed).
std::string shellQuote(const std::string& word);

}  // namespace specula::gui
