// The `specula` executable: a verb per front-end task.
#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/flags.h"
#include "core/base/error.h"
#include "dist/comm.h"
#ifdef SPECULA_HAVE_GUI
#include "app/gui/gui_command.h"
#endif

#include <cstring>
#include <iostream>
#include <string>

namespace {

/// The verb list, generated from the flag tables (app/cli/flags.h).
void usage(std::ostream& o) {
    o << specula::cli::mainHelp();
}

}  // namespace

int main(int argc, char** argv) {
#ifndef SPECULA_HAVE_GUI
    if (argc < 2) {
        usage(std::cerr);
        return 2;
    }
#endif
    std::string verb = argc < 2 ? "gui" : argv[1];
    try {
        if (verb == "gui") {
#ifdef SPECULA_HAVE_GUI
            return specula::gui::guiCommand(argc, argv);
#else
            // The flag table still answers --help (and refuses unknown flags) without the workbench.
            const specula::cli::VerbSpec& flags = specula::cli::verbFlags("gui");
            if (specula::cli::printHelp(specula::cli::parseArgs(argc, argv, 2, flags), flags)) return 0;
            std::cerr << "specula gui: this build has no workbench (configured with -DSPECULA_BUILD_GUI=OFF); "
                         "rebuild with -DSPECULA_BUILD_GUI=ON\n";
            return 2;
#endif
        }
        if (verb == "render") return specula::cli::renderCommand(argc, argv);
        if (verb == "info") return specula::cli::infoCommand(argc, argv);
        if (verb == "inspect") return specula::cli::inspectCommand(argc, argv);
        if (verb == "preset") return specula::cli::presetCommand(argc, argv);
        if (verb == "sweep") return specula::cli::sweepCommand(argc, argv);
        if (verb == "bench") return specula::cli::benchCommand(argc, argv);
        if (verb == "merge") return specula::cli::mergeCommand(argc, argv);
        if (verb == "export-pov") return specula::cli::exportPovCommand(argc, argv);
        if (verb == "compare-gl") return specula::cli::compareGlCommand(argc, argv);
        if (verb == "help" || verb == "--help" || verb == "-h") {
            // `specula help VERB`: that verb's flags.
            if (argc >= 3) {
                const specula::cli::VerbSpec* v = specula::cli::findVerb(argv[2]);
                if (!v) {
                    std::cerr << "specula help: unknown verb '" << argv[2] << "'\n";
                    usage(std::cerr);
                    return 2;
                }
                std::cout << specula::cli::verbHelp(*v);
                return 0;
            }
            usage(std::cout);
            return 0;
        }
        std::cerr << "specula: unknown verb '" << verb << "'\n";
        usage(std::cerr);
        return 2;
    } catch (const specula::Error& e) {
        // Under an MPI launcher every rank finds the same bad flag: rank 0 says it.
        if (specula::dist::launchedWithRanks() && specula::dist::launcherRank() > 0) return 1;
        std::cerr << "specula " << verb << ": error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "specula " << verb << ": internal error: " << e.what() << "\n";
        return 3;
    }
}
