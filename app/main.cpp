// The `specula` executable: a verb per front-end task.
#include "app/cli/commands.h"
#include "core/error.h"

#include <cstring>
#include <iostream>
#include <string>

namespace {

void usage(std::ostream& o) {
    o << "specula — a Whitted ray tracer over OpenSceneGraph scenes\n\n"
         "  specula render SCENE --out IMAGE [--width W] [--height H] [--depth D] [--threads N]\n"
         "                 [--eye X,Y,Z --center X,Y,Z --up X,Y,Z] [--fovy DEG]\n"
         "                 [--specular phong|blinn] [--accel embree] [--no-headlight]\n"
         "                 [--timings FILE.json]\n"
         "  specula info SCENE [--json]\n"
         "  specula help\n";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        usage(std::cerr);
        return 2;
    }
    std::string verb = argv[1];
    try {
        if (verb == "render") return specula::cli::renderCommand(argc, argv);
        if (verb == "info") return specula::cli::infoCommand(argc, argv);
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
