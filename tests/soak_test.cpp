// Soak: many short frames with random edits of lights and materials in
// between (re-extract, rebuild, re-render), checking that memory stays flat.
// SPECULA_SOAK_FRAMES sets the number of frames (default 100 in the normal
// suite; scripts/ci_hardening.sh runs 1000 in the Release build).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <osg/LightSource>
#include <osg/Material>
#include <osg/NodeVisitor>
#include <random>
#include <string>
#include <vector>

#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// A field of /proc/self/status in kB ("VmRSS", "VmHWM"), or -1.
long procStatusKb(const char* field) {
    std::ifstream f("/proc/self/status");
    std::string line;
    const std::string key = std::string(field) + ":";
    while (std::getline(f, line))
        if (line.compare(0, key.size(), key) == 0) return std::strtol(line.c_str() + key.size(), nullptr, 10);
    return -1;
}

struct Editables : osg::NodeVisitor {
    Editables() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    void apply(osg::Node& n) override {
        collect(n.getStateSet());
        if (auto* ls = dynamic_cast<osg::LightSource*>(&n))
            if (ls->getLight()) lights.push_back(ls->getLight());
        traverse(n);
    }
    void apply(osg::Drawable& d) override { collect(d.getStateSet()); }
    void collect(osg::StateSet* ss) {
        if (!ss) return;
        if (auto* m = dynamic_cast<osg::Material*>(ss->getAttribute(osg::StateAttribute::MATERIAL)))
            materials.push_back(m);
    }
    std::vector<osg::Light*> lights;
    std::vector<osg::Material*> materials;
};

}  // namespace

TEST(Soak, FramesWithRandomEditsKeepMemoryFlat) {
    int frames = 100;
    if (const char* v = std::getenv("SPECULA_SOAK_FRAMES")) frames = std::max(10, std::atoi(v));
    osg::ref_ptr<osg::Node> root = loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt"));
    Editables e;
    root->accept(e);
    ASSERT_FALSE(e.lights.empty());
    ASSERT_FALSE(e.materials.empty());

    RenderSettings s;
    s.width = 24;
    s.height = 16;
    s.threads = 2;
    s.tileSize = 8;
    ThreadPool pool(s.threads);
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    const int warmUp = frames / 10;
    long rssStart = procStatusKb("VmRSS"), hwmStart = procStatusKb("VmHWM"), rssWarm = -1, hwmWarm = -1;
    for (int f = 0; f < frames; ++f) {
        osg::Light* l = e.lights[rng() % e.lights.size()];
        l->setDiffuse({unit(rng), unit(rng), unit(rng), 1});
        osg::Vec4 p = l->getPosition();
        if (p.w() != 0) l->setPosition(p + osg::Vec4(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f, 0) * 0.1f);
        osg::Material* m = e.materials[rng() % e.materials.size()];
        m->setDiffuse(osg::Material::FRONT_AND_BACK, {unit(rng), unit(rng), unit(rng), 1});
        m->setShininess(osg::Material::FRONT_AND_BACK, 128 * unit(rng));
        s.depth = int(rng() % 4);
        PreparedScene ps = prepareSceneGraph(root.get(), "soak", s);
        RenderOutcome r = renderPrepared(ps, s, pool);
        ASSERT_TRUE(r.completed);
        ASSERT_EQ(r.image.pixels.size(), size_t(s.width) * size_t(s.height));
        if (f + 1 == warmUp) {
            rssWarm = procStatusKb("VmRSS");
            hwmWarm = procStatusKb("VmHWM");
        }
    }
    long rssEnd = procStatusKb("VmRSS"), hwmEnd = procStatusKb("VmHWM");
    std::printf(
        "soak: %d frames; VmRSS start %ld kB, after %d frames %ld kB, end %ld kB; "
        "VmHWM start %ld kB, after %d frames %ld kB, end %ld kB\n",
        frames, rssStart, warmUp, rssWarm, rssEnd, hwmStart, warmUp, hwmWarm, hwmEnd);
    ASSERT_GT(rssWarm, 0) << "no /proc/self/status";
    // Flat: after the warm-up (allocator pools, TBB's threads, Embree's
    // caches) memory may move by allocator noise, not by frames. A leak of
    // one scene copy per frame would be megabytes by the end.
    const long boundKb = 8 * 1024;
#ifdef SPECULA_TEST_SANITIZED
    // ASan keeps freed blocks in quarantine (256 MB), so RSS grows by design;
    // LeakSanitizer checks for leaks at exit instead. TSan's shadow memory
    // and access history grow with the address ranges touched, and it gives
    // them back on a timer: its peak moves from run to run (seen: +22 MB
    // after the warm-up in one run, -24 MB in the next). The frames still
    // ran, under the sanitizer; flatness is asserted by the Release soak
    // (1,000 frames, the soak step of scripts/ci_hardening.sh) and the plain suite.
    std::printf("soak: sanitizer build, RSS flatness not asserted (quarantine, shadow memory)\n");
    return;
#endif
    EXPECT_LE(rssEnd - rssWarm, boundKb) << "VmRSS grew from " << rssWarm << " to " << rssEnd << " kB";
    EXPECT_LE(hwmEnd - hwmWarm, boundKb) << "VmHWM grew from " << hwmWarm << " to " << hwmEnd << " kB";
}
