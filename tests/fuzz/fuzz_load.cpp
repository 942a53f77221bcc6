// libFuzzer target: an in-memory scene file through loading, extraction and
// a tiny render — everything Specula does with a file a user opens.
//
// The input is the file itself: "#Ascii" at the start selects the .osgt
// reader, anything else the .obj reader (the two text formats whose readers
// mostly hold up where 3ds, osgb and ive crash or abort). Reading is in-process on purpose
// (readSceneFromMemory): the guarded loader would hide crashes in a child
// process, and a crash here is what the fuzzer is for. Crashes inside OSG's
// own readers are expected and recorded separately by scripts/ci_hardening.sh
// (the guarded loader turns them into errors); crashes in Specula's code are bugs.
//
// Build: cmake -DCMAKE_CXX_COMPILER=clang++ -DSPECULA_BUILD_FUZZ=ON
//        -DSPECULA_SANITIZE=address,undefined -DSPECULA_BUILD_GUI=OFF ...
// Run:   specula_fuzz_load CORPUS_DIR scenes/ tests/fuzz/seeds/ -max_total_time=600
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <osg/Notify>
#include <string>

#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/loader.h"

namespace {

specula::ThreadPool& pool() {
    static specula::ThreadPool p(1);
    return p;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    osg::setNotifyLevel(osg::FATAL);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
    const bool osgt = bytes.compare(0, 6, "#Ascii") == 0;
    specula::RenderSettings s;
    s.width = 8;
    s.height = 6;
    s.depth = 3;
    s.threads = 1;
    s.tileSize = 4;
    try {
        osg::ref_ptr<osg::Node> root = specula::readSceneFromMemory(bytes, osgt ? "osgt" : "obj", "fuzz-input");
        specula::PreparedScene ps = specula::prepareSceneGraph(root.get(), "fuzz-input", s);
        specula::RenderOutcome r = specula::renderPrepared(ps, s, pool());
        // Touch the result so the render cannot be optimised away.
        volatile float sink = r.image.pixels.empty() ? 0.f : r.image.pixels[0].x;
        (void)sink;
    } catch (const specula::Error&) {
        // A clear refusal is the right outcome for a bad file.
    }
    return 0;
}
