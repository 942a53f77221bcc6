// `specula info SCENE [--json] [--allow-external-refs]`
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "eval/report.h"

namespace specula::cli {

namespace {

/// The files the scene referred to and the script callbacks removed from it.
nlohmann::json referencesJson(const LoadReport& report) {
    nlohmann::json refs = nlohmann::json::array();
    for (const auto& r : report.references) {
        nlohmann::json j{{"kind", r.kind}, {"name", r.name}, {"status", r.status}, {"loaded", r.status == "loaded"}};
        j["resolved"] = r.resolved.empty() ? nlohmann::json() : nlohmann::json(r.resolved);
        if (!r.referrer.empty()) j["referrer"] = r.referrer;
        if (!r.node.empty()) j["node"] = r.node;
        if (!r.reason.empty()) j["reason"] = r.reason;
        refs.push_back(j);
    }
    return refs;
}

nlohmann::json scriptsJson(const LoadReport& report) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : report.scripts)
        out.push_back({{"node", s.node}, {"slot", s.slot}, {"script", s.script}, {"removed", true}});
    return out;
}

/// What the scene holds that the tracer does not trace, by node path: today
/// the script callbacks, which are removed so no traversal can run them.
nlohmann::json notTracedJson(const LoadReport& report) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : report.scripts)
        out.push_back({{"kind", "script callback"},
                       {"node", s.node},
                       {"what", s.script + " (" + s.slot + " callback, removed: scripts never run)"}});
    return out;
}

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
    RenderScene scene = extractScene(root.get(), a.positional[0], extractOptionsFor(s), warnings);
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    if (a.has("--json")) {
        nlohmann::json j = sceneInfoJson(scene);
        j["external_references"] = referencesJson(report);
        j["script_callbacks"] = scriptsJson(report);
        j["not_traced"] = notTracedJson(report);
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << sceneInfoText(scene) << referencesText(report);
    }
    return 0;
}

}  // namespace specula::cli
