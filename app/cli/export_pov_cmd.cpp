// `specula export-pov SCENE [--preset ...] [render flags] --out FILE.pov`
// Writes the scene as POV-Ray 3.7 input (eval/povray_export.h), with its texture images
// beside FILE.pov; the render flags decide the camera, resolution, depth and specular model.
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress.h"
#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "eval/povray_export.h"

namespace specula::cli {

int exportPovCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("export-pov");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("export-pov: expected exactly one SCENE file");
    const std::string* out = a.get("--out");
    if (!out) throw Error("export-pov: --out FILE.pov is required");
    RenderSettings s;
    applyRenderFlags(a, s);
    checkTextOutputPath(*out);  // refuse a bad path before loading the scene

    Progress progress("export-pov", "triangles", a.has("--quiet"));  // from the load on
    std::vector<std::string> warnings;
    osg::ref_ptr<osg::Node> root = loadSceneFile(a.positional[0], defaultLoadOptions(), &warnings);
    ExtractOptions eo = extractOptionsFor(s);
    eo.instancing = false;  // POV-Ray gets every path's triangles
    RenderScene scene = extractScene(root.get(), a.positional[0], eo, warnings);
    exportPov(scene, s, *out, warnings, [&](size_t done, size_t total) { progress.update(done, total); });
    progress.finish();
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    std::cout << a.positional[0] << " -> " << *out << "  (" << scene.triangleCount() << " triangles, "
              << scene.lights.size() << " lights, " << s.width << "x" << s.height << ", max_trace_level " << s.depth + 1
              << ")\n";
    return 0;
}

}  // namespace specula::cli
