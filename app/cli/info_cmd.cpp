// `specula info SCENE [--json]`
#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/scene/loader.h"
#include "core/render/renderer.h"
#include "eval/report.h"

#include <iostream>

namespace specula::cli {

int infoCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("info");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("info: expected exactly one SCENE file");
    RenderSettings s;
    applyRenderFlags(a, s);
    osg::ref_ptr<osg::Node> root = loadSceneFile(a.positional[0]);
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root.get(), a.positional[0], extractOptionsFor(s), warnings);
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    if (a.has("--json")) std::cout << sceneInfoJson(scene).dump(2) << "\n";
    else std::cout << sceneInfoText(scene);
    return 0;
}

}  // namespace specula::cli
