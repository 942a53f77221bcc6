// `specula inspect SCENE --pixel X,Y [render flags] [--json]`: why one pixel has its colour.
#include <iostream>
#include <sstream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/inspect/inspect.h"
#include "core/render/renderer.h"

namespace specula::cli {

namespace {

void parsePixel(const std::string& text, int& x, int& y) {
    std::stringstream ss(text);
    std::string xs, ys, rest;
    if (!std::getline(ss, xs, ',') || !std::getline(ss, ys, ',') || std::getline(ss, rest))
        throw Error("--pixel: '" + text + "' needs two integers X,Y");
    x = parseInt("--pixel", xs, 0, kMaxImageSide - 1);
    y = parseInt("--pixel", ys, 0, kMaxImageSide - 1);
}

}  // namespace

int inspectCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("inspect");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("inspect: expected exactly one SCENE file");
    const std::string* pixel = a.get("--pixel");
    if (!pixel) throw Error("inspect: --pixel X,Y is required");
    RenderSettings s;
    applyRenderFlags(a, s);
    int x = 0, y = 0;
    parsePixel(*pixel, x, y);
    if (x >= s.width || y >= s.height)
        throw Error("--pixel: " + *pixel + " lies outside the " + std::to_string(s.width) + "x" +
                    std::to_string(s.height) + " image (X in [0," + std::to_string(s.width - 1) + "], Y in [0," +
                    std::to_string(s.height - 1) + "], Y = 0 the top row)");

    PreparedScene ps = prepareSceneFile(a.positional[0], s);
    for (const auto& w : ps.warnings) std::cerr << "warning: " << w << "\n";
    RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
    if (a.has("--json"))
        std::cout << rayTreeJson(tree).dump(2) << "\n";
    else
        std::cout << rayTreeText(tree);
    return 0;
}

}  // namespace specula::cli
