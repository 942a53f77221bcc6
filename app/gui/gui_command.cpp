// `specula gui [SCENE] [render flags] [--screenshot FILE --frames N ...] [--bench-edit]`
#include "app/gui/gui_command.h"

#include <cstdio>

#include "app/cli/args.h"
#include "app/gui/workbench.h"
#include "core/base/error.h"

namespace specula::gui {

int guiCommand(int argc, char** argv) {
    const cli::VerbSpec& verb = cli::verbFlags("gui");
    cli::Args a = cli::parseArgs(argc, argv, 2, verb);
    if (cli::printHelp(a, verb)) return 0;
    if (a.positional.size() > 1) throw Error("gui: expected at most one SCENE file");

    WorkbenchOptions o;
    o.benchEdit = a.has("--bench-edit");
    o.debugMenu = a.has("--debug-ui");
    if (o.benchEdit) {
        // The edit benchmark's defaults: 640x360; flags still override.
        o.settings.width = 640;
        o.settings.height = 360;
        o.windowWidth = 1280;  // the window its figures were measured with
        o.windowHeight = 800;
    }
    cli::applyRenderFlags(a, o.settings);
    if (a.positional.empty()) {
        o.scene = defaultScenePath();
        if (o.scene.empty())
            std::fprintf(stderr,
                         "specula gui: the bundled default scene (scenes/mirror-lights.osgt) was not found; "
                         "starting with no scene\n");
    } else {
        o.scene = a.positional[0];
    }
    if (auto v = a.get("--screenshot")) o.screenshot = *v;
    if (auto v = a.get("--save-result")) o.saveResult = *v;
    if (auto v = a.get("--save-gl")) o.saveGl = *v;
    if (auto v = a.get("--layout-json")) o.layoutJson = *v;
    if (auto v = a.get("--frames")) o.frames = cli::parseInt("--frames", *v, 1, 100000);
    if (auto v = a.get("--timeout")) o.timeout = cli::parseInt("--timeout", *v, 1, 86400);
    if (auto v = a.get("--bench-repeat")) o.benchRepeat = cli::parseInt("--bench-repeat", *v, 1, 100000);
    if (auto v = a.get("--bench-edit-mode")) {
        if (*v != "light" && *v != "transform")
            throw Error("--bench-edit-mode: '" + *v + "' is not light or transform");
        o.benchEditMode = *v;
    }
    if (auto v = a.get("--pick")) {
        size_t c = v->find(',');
        if (c == std::string::npos) throw Error("--pick: '" + *v + "' is not X,Y");
        o.pickX = cli::parseInt("--pick", v->substr(0, c), 0, kMaxImageSide - 1);
        o.pickY = cli::parseInt("--pick", v->substr(c + 1), 0, kMaxImageSide - 1);
    }
    if (auto v = a.get("--window")) {
        size_t x = v->find('x');
        if (x == std::string::npos) throw Error("--window: '" + *v + "' is not WIDTHxHEIGHT");
        o.windowWidth = cli::parseInt("--window", v->substr(0, x), 200, 16384);
        o.windowHeight = cli::parseInt("--window", v->substr(x + 1), 150, 16384);
    }
    const bool automated =
        o.benchEdit || !o.screenshot.empty() || !o.saveResult.empty() || !o.saveGl.empty() || !o.layoutJson.empty();
    // Automated runs use the built-in layout, so their screenshots do not
    // depend on how a user last arranged the windows.
    if (auto v = a.get("--ini"))
        o.iniPath = *v;
    else if (!automated && !a.has("--no-ini"))
        o.iniPath = defaultIniPath();

    Workbench wb(o);
    return wb.run();
}

}  // namespace specula::gui
