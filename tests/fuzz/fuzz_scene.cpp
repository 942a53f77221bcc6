// libFuzzer target: scene graphs built in memory from the fuzz bytes
// (tests/fuzz/scene_builder.cpp: random nodes, transforms, primitive sets,
// arrays and state attributes), through extraction and a tiny render
// (8x8, depth 3) in-process. No file reader and no loader process, so it
// runs thousands of times faster than specula_fuzz_load and reaches the
// state handling a file reader rarely lets through.
//
// Build: as specula_fuzz_load (cmake -DCMAKE_CXX_COMPILER=clang++ -DSPECULA_BUILD_FUZZ=ON ...)
// Run:   specula_fuzz_scene CORPUS_DIR -max_total_time=600
#include <cstddef>
#include <cstdint>
#include <osg/Notify>
#include <osgText/Font>

#include "tests/fuzz/scene_builder.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    osg::setNotifyLevel(osg::FATAL);
    // The default font packs its glyphs into 1024x1024 textures: converting
    // and scanning one (with its mip pyramid) took two thirds of the fuzzing
    // time. 64x64 ones hold nine glyphs each, so a label spans one or more
    // textures; the label code traced is the same.
    osgText::Font::getDefaultFont()->setTextureSizeHint(64, 64);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    specula::fuzz::runScene(data, size);
    return 0;
}
