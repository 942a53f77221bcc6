// The structure-aware fuzz target's builder (tests/fuzz/scene_builder.cpp)
// in the regular suite: the recorded findings replay cleanly, and a fixed
// set of pseudo-random inputs builds graphs that extraction renders or
// refuses with a specula::Error, never anything else.
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "tests/fuzz/scene_builder.h"
#include "tests/test_util.h"

namespace specula {
namespace {

std::vector<uint8_t> randomBytes(uint32_t seed, size_t n) {
    std::vector<uint8_t> b(n);
    uint64_t x = 0x9E3779B97F4A7C15ull * (seed + 1);
    for (auto& v : b) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        v = uint8_t(x >> 24);
    }
    return b;
}

TEST(FuzzScene, RecordedFindingsReplayCleanly) {
    const std::string dir = test::sourcePath("tests/fuzz/scene_findings");
    DIR* d = opendir(dir.c_str());
    ASSERT_NE(d, nullptr) << dir;
    std::vector<std::string> files;
    while (dirent* e = readdir(d))
        if (e->d_name[0] != '.') files.push_back(e->d_name);
    closedir(d);
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
        const std::string bytes = test::readFileBytes(dir + "/" + f);
        EXPECT_NO_THROW(fuzz::runScene(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size())) << f;
    }
}

TEST(FuzzScene, RandomGraphsRenderOrAreRefused) {
    int rendered = 0, refused = 0, withWide = 0, withNotTraced = 0;
    for (uint32_t seed = 0; seed < 700; ++seed) {
        std::vector<uint8_t> b = randomBytes(seed, 64 + seed % 512);
        fuzz::FuzzScene fs = fuzz::buildScene(b.data(), b.size());
        ASSERT_TRUE(fs.root.valid());
        try {
            std::vector<std::string> w;
            RenderScene s = extractScene(fs.root.get(), "fuzz", extractOptionsFor(fs.settings), w);
            withWide += !s.widePrims.empty();
            withNotTraced += !s.notTraced.empty();
        } catch (const Error& e) {
            if (seed < 12) std::cout << "refused: " << e.what() << "\n";
        }
        (fuzz::runScene(b.data(), b.size()) ? rendered : refused)++;
    }
    std::cout << "rendered " << rendered << " refused " << refused << " wide " << withWide << " not traced "
              << withNotTraced << "\n";
    // The builder reaches both outcomes and the new primitives and kinds.
    EXPECT_GT(rendered, 10);
    EXPECT_GT(refused, 100);
    EXPECT_GT(withWide, 5);
    EXPECT_GT(withNotTraced, 5);
    EXPECT_GT(fuzz::attributeKinds(), 20u);
}

// Every maker of the builder builds something for some of the fixed
// inputs above, so RandomGraphsRenderOrAreRefused (and the fuzzer's first
// inputs) exercise each: a maker no input reaches fails here.
TEST(FuzzScene, EveryMakerIsReached) {
    std::vector<unsigned> attributes(fuzz::attributeKinds(), 0), nodes(fuzz::nodeKinds(), 0);
    for (uint32_t seed = 0; seed < 400; ++seed) {
        std::vector<uint8_t> b = randomBytes(seed, 64 + seed % 512);
        fuzz::FuzzScene fs = fuzz::buildScene(b.data(), b.size());
        ASSERT_EQ(fs.attributesMade.size(), attributes.size());
        ASSERT_EQ(fs.nodesMade.size(), nodes.size());
        for (size_t k = 0; k < attributes.size(); ++k) attributes[k] += fs.attributesMade[k];
        for (size_t k = 0; k < nodes.size(); ++k) nodes[k] += fs.nodesMade[k];
    }
    for (size_t k = 0; k < attributes.size(); ++k) EXPECT_GT(attributes[k], 0u) << "state attribute maker " << k;
    for (size_t k = 0; k < nodes.size(); ++k) EXPECT_GT(nodes[k], 0u) << "node maker " << k;
}

}  // namespace
}  // namespace specula
