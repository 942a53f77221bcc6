// `specula preset save NAME [render flags] [--out FILE] [--description TEXT]`,
// `specula preset list`, `specula preset show NAME|FILE`.
#include <filesystem>
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/preset.h"

namespace specula::cli {

int presetCommand(int argc, char** argv) {
    const VerbSpec& verb = verbFlags("preset");
    // `preset --help`, `preset list --help`, ...: the one help of the verb.
    for (int i = 2; i < argc && i < 4; ++i)
        if (isHelpFlag(argv[i])) {
            std::cout << verbHelp(verb);
            return 0;
        }
    if (argc < 3) throw Error("preset: expected save, list or show");
    std::string sub = argv[2];
    if (sub == "list") {
        for (const auto& n : listPresets()) std::cout << n << "  " << resolvePreset(n) << "\n";
        return 0;
    }
    if (sub == "show") {
        if (argc != 4) throw Error("preset show: expected one NAME or FILE");
        RenderSettings s;
        loadPreset(argv[3], s);
        std::cout << presetJson(s).dump(2) << "\n";
        return 0;
    }
    if (sub != "save") throw Error("preset: unknown subcommand '" + sub + "' (expected save, list or show)");
    Args a = parseArgs(argc, argv, 3, verb);
    if (printHelp(a, verb)) return 0;
    if (a.positional.size() != 1) throw Error("preset save: expected exactly one NAME");
    const std::string& name = a.positional[0];
    if (name.empty() || name.find_first_of("/\\.") != std::string::npos)
        throw Error("preset save: NAME '" + name + "' may not contain '/', '\\' or '.' (use --out FILE for a path)");
    RenderSettings s;
    applyRenderFlags(a, s);
    std::string path;
    if (const std::string* out = a.get("--out")) {
        path = *out;
    } else {
        std::string dir = userPresetDir();
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        if (ec) throw Error(dir + ": cannot create the preset folder: " + ec.message());
        path = dir + "/" + name + ".json";
    }
    const std::string* desc = a.get("--description");
    writeTextFileAtomic(path, presetJson(s, desc ? *desc : "").dump(2) + "\n");
    std::cout << "saved preset '" << name << "' to " << path << "\n";
    return 0;
}

}  // namespace specula::cli
