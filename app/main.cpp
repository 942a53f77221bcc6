// The `specula` executable: a verb per front-end task.
#include "app/cli/commands.h"
#include "core/error.h"
#ifdef SPECULA_HAVE_GUI
#include "app/gui/gui_command.h"
#endif

#include <cstring>
#include <iostream>
#include <string>

namespace {

void usage(std::ostream& o) {
    o << "specula — a Whitted ray tracer over OpenSceneGraph scenes\n\n"
         "  specula render SCENE --out IMAGE [--width W] [--height H] [--depth D] [--threads N]\n"
         "                 [--eye X,Y,Z --center X,Y,Z --up X,Y,Z] [--fovy DEG]\n"
         "                 [--specular phong|blinn] [--accel embree] [--no-headlight]\n"
         "                 [--timings FILE.json] [--aov depth|normal|albedo|object-id|rays|recursion|mip]\n"
         "  specula inspect SCENE --pixel X,Y [render flags] [--json]\n"
         "  specula info SCENE [--json]   (also lists the files the scene refers to)\n"
         "  specula preset save NAME [render flags] [--out FILE] [--description TEXT]\n"
         "  specula preset list | specula preset show NAME|FILE\n"
         "  specula sweep SCENE --vary KEY=V1,V2,... [--vary ...] [--reference PRESET|FLAGS] [--repeat N]\n"
         "                [--out FILE.md|.csv|.json] [render flags]\n"
         "  every rendering verb also takes --preset NAME|FILE (flags override it), --spp N,\n"
         "  --mip off|nearest|trilinear|aniso, --fresnel exact|schlick, --shadow-through-glass opaque|tinted\n"
         "  specula bench SCENE... [--accel LIST] [--threads LIST] [--width W --height H] [--depth D]\n"
         "                [--repeat N] [--out FILE.md|.csv|.json] [--with-thesis] [--vs-povray] [--none-budget SECONDS]\n"
         "  specula bench SCENE --culling [--thresholds LIST] [--threads N] [--repeat N] [--out FILE.md|.csv|.json]\n"
         "              (rays and time saved per culling rule; --no-cull, --no-cull-spot, --no-cull-back-facing,\n"
         "               --cull-threshold T are render flags)\n"
         "  specula bench --scaling [--quick] [--accel LIST] [--threads LIST] [--out FILE.csv]\n"
         "  specula export-pov SCENE [render flags] --out FILE.pov   (POV-Ray 3.7 scene, textures beside it)\n"
         "  specula gui [SCENE] [render flags] [--screenshot FILE --frames N] [--pick X,Y] [--bench-edit]\n"
         "              (also `specula` with no verb: the workbench on the bundled default scene)\n"
         "  every verb that opens a scene also takes --allow-external-refs: files the scene refers to\n"
         "  (ProxyNode, PagedLOD, textures) may then lie outside its folder and OSG_FILE_PATH\n"
         "  specula help\n";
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
        if (verb == "export-pov") return specula::cli::exportPovCommand(argc, argv);
        if (verb == "help" || verb == "--help" || verb == "-h") {
            usage(std::cout);
            return 0;
        }
        std::cerr << "specula: unknown verb '" << verb << "'\n";
        usage(std::cerr);
        return 2;
    } catch (const specula::Error& e) {
        std::cerr << "specula " << verb << ": error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "specula " << verb << ": internal error: " << e.what() << "\n";
        return 3;
    }
}
