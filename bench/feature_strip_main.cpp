// feature_strip_main.cpp - writes a scene without one or more of its
// fixed-function features (eval/feature_strip.h), for side-by-side benches
// of what each costs (scripts/feature_costs.sh).
//
//   specula_feature_strip SCENE --without texgen,units,... --out FILE.osgb
#include <cstdio>
#include <osgDB/ReadFile>
#include <osgDB/WriteFile>
#include <sstream>
#include <string>

#include "eval/feature_strip.h"

using namespace specula;

int main(int argc, char** argv) {
    std::string scene, without, out;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--without" && i + 1 < argc)
            without = argv[++i];
        else if (a == "--out" && i + 1 < argc)
            out = argv[++i];
        else if (scene.empty() && a.rfind("--", 0) != 0)
            scene = a;
        else {
            std::fprintf(stderr, "specula_feature_strip: unknown argument '%s'\n", a.c_str());
            return 2;
        }
    }
    if (scene.empty() || without.empty() || out.empty()) {
        std::fprintf(stderr, "usage: specula_feature_strip SCENE --without FEATURE[,FEATURE...] --out FILE.osgb\n");
        return 2;
    }
    osg::ref_ptr<osg::Node> root = osgDB::readRefNodeFile(scene);
    if (!root) {
        std::fprintf(stderr, "specula_feature_strip: %s: cannot be read\n", scene.c_str());
        return 1;
    }
    std::stringstream words(without);
    for (std::string w; std::getline(words, w, ',');) {
        StrippedFeature f;
        if (!parseStrippedFeature(w, f)) {
            std::string known;
            for (const auto& n : strippedFeatureNames()) known += (known.empty() ? "" : ", ") + n;
            std::fprintf(stderr, "specula_feature_strip: --without: unknown feature '%s' (known: %s)\n", w.c_str(),
                         known.c_str());
            return 2;
        }
        // A feature the scene does not have would measure nothing.
        if (stripFeature(*root, f) == 0) {
            std::fprintf(stderr, "specula_feature_strip: %s: has no '%s' to remove\n", scene.c_str(), w.c_str());
            return 1;
        }
    }
    if (!osgDB::writeNodeFile(*root, out)) {
        std::fprintf(stderr, "specula_feature_strip: %s: cannot be written\n", out.c_str());
        return 1;
    }
    return 0;
}
