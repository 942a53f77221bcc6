// `specula info SCENE [--json] [--allow-external-refs]`
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/graph_counts.h"
#include "core/scene/loader.h"
#include "eval/report.h"

namespace specula::cli {

namespace {

std::string referencesText(const LoadReport& report) {
    std::string o = "external references\n";
    for (const auto& r : report.references) {
        o += "  " + r.status + "  " + r.kind + " '" + r.name + "'";
        if (!r.resolved.empty()) o += " -> " + r.resolved;
        if (!r.node.empty()) o += "  at " + r.node;
        if (!r.reason.empty()) o += "  (" + r.reason + ")";
        o += "\n";
    }
    if (!report.scripts.empty()) {
        o += "script callbacks (removed, never run)\n";
        for (const auto& s : report.scripts) o += "  " + s.slot + "  " + s.script + "  at " + s.node + "\n";
    }
    return o;
}

std::string sharingText(const GraphCounts& c) {
    return "sharing    " + std::to_string(c.trianglesUnique) + " unique / " + std::to_string(c.trianglesDrawn) +
           " drawn triangles, " + std::to_string(c.drawablesUnique) + " unique / " + std::to_string(c.drawablesDrawn) +
           " drawn geometries, " + std::to_string(c.instances) + " instances of " + std::to_string(c.sharedSubgraphs) +
           " shared subgraphs (" + std::to_string(c.instancesNested) + " with nested sharing kept)\n";
}

}  // namespace

int infoCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("info");
    Args a = parseArgs(argc, argv, 2, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("info: expected exactly one SCENE file");
    RenderSettings s;
    applyRenderFlags(a, s);
    std::vector<std::string> warnings;
    LoadReport report;
    osg::ref_ptr<osg::Node> root = loadSceneFile(a.positional[0], defaultLoadOptions(), &warnings, &report);
    // Before extraction, which may refuse a scene its refused references emptied.
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    warnings.clear();
    RenderScene scene;
    try {
        scene = extractScene(root.get(), a.positional[0], extractOptionsFor(s), warnings);
    } catch (const Error&) {
        // A scene refused (by the memory budget, say) still says how much of it is shared.
        if (!a.has("--json")) {
            try {
                std::cout << sharingText(countGraph(root.get()));
            } catch (const Error&) {  // the first error is the one to report
            }
        }
        throw;
    }
    for (auto& w : glDifferenceWarnings(scene, s)) warnings.push_back(std::move(w));
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    // On the graph as extraction posed and walked it (core/scene/graph_counts.h).
    const GraphCounts sharing = countGraph(root.get());
    if (a.has("--json")) {
        nlohmann::json j = sceneInfoJson(scene, report);
        addSharingJson(j, sharing);
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << sceneInfoText(scene) << sharingText(sharing) << referencesText(report);
    }
    return 0;
}

}  // namespace specula::cli
