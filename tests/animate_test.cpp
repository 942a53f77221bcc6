// Simulation time (core/scene/animate.h, docs/rendering-model.md "Animation
// and simulation time"): the update traversal poses the generated animated
// scene (tests/animated_scene.h) as the viewer shows it at a time, on every
// rendering verb's --time, byte for byte the same for the same time.
#include "core/scene/animate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <osg/MatrixTransform>
#include <osgDB/ReadFile>
#include <osgDB/Registry>
#include <osgDB/WriteFile>
#include <osgParticle/ParticleSystem>

#include "app/cli/flags.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/animated_scene.h"
#include "tests/test_util.h"

using namespace specula;
using json = nlohmann::json;

namespace {

struct Rgb8 {
    int r, g, b;
    bool operator==(const Rgb8& o) const { return r == o.r && g == o.g && b == o.b; }
};
std::ostream& operator<<(std::ostream& os, const Rgb8& c) {
    return os << "(" << c.r << "," << c.g << "," << c.b << ")";
}

Rgb8 at(const Image& img, const RenderSettings& s, double x, double y) {
    Vec3 c = img.at(test::pixelColumn(s, x), test::pixelRow(s, y));
    return {test::byteOf(c.x), test::byteOf(c.y), test::byteOf(c.z)};
}

const Rgb8 kGrey{test::byteOf(0.3f), test::byteOf(0.3f), test::byteOf(0.3f)};

/// What the viewer shows at time t, by hand (tests/animated_scene.h).
struct Expected {
    bool seq0, sw0;
};
Expected expectedAt(double t) {
    // Sequence frames of 0.5 s advanced by 60 Hz frames: frame k at k/60 s
    // moves on once more than 0.5 s passed since the frame began.
    bool seq0 = std::fmod(t, 1.0) <= 0.5;
    return {seq0, t < 0.5};
}

void checkPose(const Image& img, const RenderSettings& s, double t, bool withSwitch = true) {
    SCOPED_TRACE("t = " + std::to_string(t));
    EXPECT_EQ(at(img, s, test::moverX(t), 1.5), (Rgb8{255, 0, 0})) << "the mover is not where the path puts it";
    EXPECT_EQ(at(img, s, test::moverX(t) + 0.7, 1.5), kGrey) << "the mover is wider than its quad";
    Expected e = expectedAt(t);
    EXPECT_EQ(at(img, s, -2.0, 0.0), e.seq0 ? (Rgb8{0, 255, 0}) : kGrey) << "sequence frame 0";
    EXPECT_EQ(at(img, s, 2.0, 0.0), e.seq0 ? kGrey : (Rgb8{0, 0, 255})) << "sequence frame 1";
    if (!withSwitch) return;
    EXPECT_EQ(at(img, s, 0.0, -1.6), e.sw0 ? (Rgb8{255, 255, 0}) : kGrey) << "switch child 0";
    EXPECT_EQ(at(img, s, 1.5, -1.6), e.sw0 ? kGrey : (Rgb8{0, 255, 255})) << "switch child 1";
}

Image renderAt(double t) {
    osg::ref_ptr<osg::Group> root = test::makeAnimatedScene();
    return test::renderGraph(root.get(), test::animatedSceneSettings(t));
}

std::string writeAnimatedFile(const test::TempDir& dir) {
    const std::string path = dir.file("animated.osgt");
    osg::ref_ptr<osg::Group> root = test::makeAnimatedScene(false);
    EXPECT_TRUE(osgDB::writeNodeFile(*root, path));
    return path;
}

std::string cameraFlags(const RenderSettings& s) {
    return " --width " + std::to_string(s.width) + " --height " + std::to_string(s.height) +
           " --threads 1 --depth 1 --eye 0,0,10 --center 0,0,0 --up 0,1,0 --fovy 40";
}

}  // namespace

TEST(AnimationTime, TheUpdateTraversalPosesTheSceneAtEachTime) {
    // 1.25 s tells the 60 Hz steps from one jump: a single traversal at 1.25
    // would move the Sequence on by one frame only (to frame 1).
    for (double t : {0.0, 0.75, 1.25, 2.3}) {
        RenderSettings s = test::animatedSceneSettings(t);
        checkPose(renderAt(t), s, t);
    }
    EXPECT_FALSE(toRGB8(renderAt(0.0)) == toRGB8(renderAt(1.25))) << "two times gave the same image";
}

TEST(AnimationTime, ASceneWithoutTimeDependenceIsPosedInOneTraversal) {
    osg::ref_ptr<osg::Group> root = test::makeAnimatedScene();
    EXPECT_TRUE(integratesOverTime(root.get()));  // the Sequence
    osg::ref_ptr<osg::Group> plain = new osg::Group;
    plain->addChild(root->getChild(1));  // the mover alone: time-absolute
    EXPECT_FALSE(integratesOverTime(plain.get()));
    EXPECT_EQ(posedTime(plain.get()), -1.0);
    poseSceneAtTime(plain.get(), 1.5);
    EXPECT_EQ(posedTime(plain.get()), 1.5);
    auto* mover = dynamic_cast<osg::MatrixTransform*>(root->getChild(1));
    ASSERT_NE(mover, nullptr);
    EXPECT_NEAR(mover->getMatrix().getTrans().x(), test::moverX(1.5), 1e-9);
    // Back in time: the path is absolute, so the pose follows exactly.
    poseSceneAtTime(plain.get(), 0.25);
    EXPECT_NEAR(mover->getMatrix().getTrans().x(), test::moverX(0.25), 1e-9);
}

TEST(AnimationTime, TheSameTimeGivesTheSameBytes) {
    const RenderSettings s = test::animatedSceneSettings(1.25);
    const auto first = toRGB8(renderAt(1.25));
    EXPECT_TRUE(first == toRGB8(renderAt(1.25)));
    // Posed on the way (the workbench's slider): the 60 Hz frames are the same.
    osg::ref_ptr<osg::Group> root = test::makeAnimatedScene();
    test::renderGraph(root.get(), test::animatedSceneSettings(0.3));
    test::renderGraph(root.get(), test::animatedSceneSettings(0.77));
    EXPECT_TRUE(first == toRGB8(test::renderGraph(root.get(), s))) << "the frames depend on the way to the time";
}

TEST(AnimationTime, CliTimeIsDeterministicAndPosesTheFile) {
    test::TempDir dir;
    const std::string scene = writeAnimatedFile(dir);
    const RenderSettings s = test::animatedSceneSettings(1.25);
    std::string out;
    auto render = [&](const std::string& time, const std::string& name) {
        const std::string img = dir.file(name);
        int rc = test::runSpecula("render " + test::shellQuote(scene) + cameraFlags(s) + " --time " + time + " --out " +
                                      test::shellQuote(img),
                                  &out);
        EXPECT_EQ(rc, 0) << out;
        return img;
    };
    const std::string a = render("1.25", "a.png"), b = render("1.25", "b.png"), z = render("0", "z.png");
    EXPECT_EQ(test::readFileBytes(a), test::readFileBytes(b)) << "--time 1.25 twice gave different files";
    EXPECT_NE(test::readFileBytes(a), test::readFileBytes(z)) << "--time 0 and 1.25 gave the same file";
    checkPose(readImage(a), s, 1.25, false);
    checkPose(readImage(z), test::animatedSceneSettings(0), 0.0, false);
    // The graph crossed the loader process (.osgb) with its callbacks: the
    // binary's image is the in-process render of the file at that time.
    PreparedScene ps = prepareSceneFile(scene, s);
    ThreadPool pool(1);
    EXPECT_TRUE(toRGB8(readImage(a)) == toRGB8(renderPrepared(ps, s, pool).image));
}

TEST(AnimationTime, BadTimesAreRefusedNamingTheFlag) {
    test::TempDir dir;
    const std::string scene = writeAnimatedFile(dir);
    for (const char* bad : {"-1", "abc", "nan", "1e9", ""}) {
        std::string out;
        int rc = test::runSpecula("info " + test::shellQuote(scene) + " --time '" + bad + "'", &out);
        EXPECT_NE(rc, 0) << bad;
        EXPECT_NE(out.find("--time"), std::string::npos) << bad << ": " << out;
    }
}

// Every verb whose flag table has the render flags takes --time, and what it
// computes is of the scene at that time.
TEST(AnimationTime, EveryRenderingVerbPosesTheSceneAtItsTime) {
    for (const cli::VerbSpec& v : cli::verbs())
        if (v.find("--width")) {
            EXPECT_NE(v.find("--time"), nullptr) << v.name << " lacks --time";
        }
    test::TempDir dir;
    const std::string scene = test::shellQuote(writeAnimatedFile(dir));
    const RenderSettings s = test::animatedSceneSettings(0.75);
    const std::string flags = cameraFlags(s);
    std::string out;
    auto run = [&](const std::string& args) {
        int rc = test::runSpecula(args, &out);
        EXPECT_EQ(rc, 0) << args << "\n" << out;
        return out;
    };
    // render: checked by CliTimeIsDeterministicAndPosesTheFile.
    {  // inspect: the pixel where the mover is at 0.75 s is red then, grey at 0.
        const std::string px = " --pixel " + std::to_string(test::pixelColumn(s, test::moverX(0.75))) + "," +
                               std::to_string(test::pixelRow(s, 1.5)) + " --json";
        json now = json::parse(run("inspect " + scene + flags + " --time 0.75" + px));
        json before = json::parse(run("inspect " + scene + flags + " --time 0" + px));
        EXPECT_EQ(now["color8"], json::array({255, 0, 0}));
        EXPECT_EQ(before["color8"], json::array({kGrey.r, kGrey.g, kGrey.b}));
    }
    {  // info: Sequence frame 1 has 4 triangles, frame 0 2 (+ backdrop 2, mover 2).
        json now = json::parse(run("info " + scene + flags + " --time 0.75 --json"));
        json before = json::parse(run("info " + scene + flags + " --time 0 --json"));
        EXPECT_EQ(now["counts"]["triangles"], 8);
        EXPECT_EQ(before["counts"]["triangles"], 6);
    }
    {  // sweep and bench: the rows carry the time, and the sweep's reference is of the same time.
        const std::string sweep = dir.file("sweep.json"), bench = dir.file("bench.json");
        run("sweep " + scene + flags + " --time 0.75 --vary spp=1,2 --repeat 1 --quiet --out " +
            test::shellQuote(sweep));
        json j = json::parse(test::readFileBytes(sweep));
        ASSERT_EQ(j["rows"].size(), 2u);
        for (const json& row : j["rows"]) EXPECT_EQ(row["settings"]["time"], 0.75) << row.dump();
        EXPECT_EQ(j["reference"]["settings"]["time"], 0.75);
        run("bench " + scene + flags + " --time 0.75 --repeat 1 --quiet --out " + test::shellQuote(bench));
        json b = json::parse(test::readFileBytes(bench));
        ASSERT_FALSE(b["rows"].empty());
        for (const json& row : b["rows"]) EXPECT_EQ(row["settings"]["time"], 0.75) << row.dump();
    }
    {  // export-pov: the scene written is the posed one.
        const std::string p0 = dir.file("t0.pov"), p1 = dir.file("t1.pov");
        run("export-pov " + scene + flags + " --time 0 --quiet --out " + test::shellQuote(p0));
        run("export-pov " + scene + flags + " --time 0.75 --quiet --out " + test::shellQuote(p1));
        EXPECT_NE(test::readFileBytes(p0), test::readFileBytes(p1));
    }
}

// OSG's own sample models with animation state (SPECULA_MODELS_DIR).
class AnimatedModels : public ::testing::Test {
protected:
    void SetUp() override {
        SPECULA_REQUIRE_OR_SKIP(std::filesystem::is_directory(kModels), "no models folder at " << kModels);
        setenv("OSG_FILE_PATH", kModels.c_str(), 1);
        osgDB::Registry::instance()->initDataFilePathList();
    }
    const std::string kModels = SPECULA_MODELS_DIR;
};

// morphing.osg is an OSG 1.x file of indexed arrays, which OSG 3.6's .osg
// reader drops ("Geometry with vertex indices no longer supported"), leaving
// primitive sets that reach past the vertex arrays (OSG's own viewer gets an
// invalid bound and draws nothing). Its osgAnimation callbacks cross the
// loader process; the refusal names the drawable and the data OSG dropped.
TEST_F(AnimatedModels, MorphingKeepsItsCallbacksAndIsRefusedWithItsCause) {
    const std::string path = kModels + "/morphing.osg";
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::exists(path), "no " << path);
    std::vector<std::string> warnings;
    osg::ref_ptr<osg::Node> root = loadSceneFile(path, defaultLoadOptions(), &warnings);
    osg::Callback* cb = root->getUpdateCallback();
    ASSERT_NE(cb, nullptr) << "the animation manager did not survive the transfer";
    EXPECT_EQ(std::string(cb->libraryName()) + "::" + cb->className(), "osgAnimation::BasicAnimationManager");
    bool named = false;
    for (const std::string& w : warnings) named |= w.find("vertex indices no longer supported") != std::string::npos;
    EXPECT_TRUE(named) << "the load did not say OSG dropped the vertex indices";
    RenderSettings s;
    s.width = 32;
    s.height = 24;
    try {
        prepareSceneFile(path, s);
        ADD_FAILURE() << "an inconsistent graph was traced";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("uses vertex index 7935"), std::string::npos) << m;
        EXPECT_NE(m.find("no longer supported"), std::string::npos) << m;
    }
}

TEST_F(AnimatedModels, ParticleSystemsAreNamedAsNotTraced) {
    const std::string path = kModels + "/osgcool.osgt";
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::exists(path), "no " << path);
    osg::ref_ptr<osg::Node> root = loadSceneFile(path);
    std::vector<std::string> warnings;
    listUntracedParticleSystems(root.get(), warnings);
    ASSERT_FALSE(warnings.empty());
    EXPECT_NE(warnings[0].find("particle system"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("ParticleSystem"), std::string::npos) << warnings[0];
}

// tests/animated.osgt (the Python tests' scene) is the generated scene without
// its Switch, as osgDB writes it: it poses as the generated one.
TEST(AnimationTime, TheCommittedAnimatedSceneIsTheGeneratedOne) {
    const std::string path = test::sourcePath("tests/animated.osgt");
    for (double t : {0.0, 1.25}) {
        const RenderSettings s = test::animatedSceneSettings(t);
        PreparedScene ps = prepareSceneFile(path, s);
        ThreadPool pool(1);
        checkPose(renderPrepared(ps, s, pool).image, s, t, false);
    }
}

// osgParticle advances in the cull traversal, which posing does not run:
// after a second of update traversals the effect holds no particle (the
// documented limit; the particle systems are named as not traced).
TEST_F(AnimatedModels, ParticlesAreNotAdvancedByTheUpdateTraversal) {
    const std::string path = kModels + "/osgcool.osgt";
    SPECULA_REQUIRE_OR_SKIP(std::filesystem::exists(path), "no " << path);
    osg::ref_ptr<osg::Node> root = loadSceneFile(path);
    poseSceneAtTime(root.get(), 1.0);
    struct Count : osg::NodeVisitor {
        Count() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
        int systems = 0, particles = 0;
        void apply(osg::Drawable& d) override {
            if (auto* ps = dynamic_cast<osgParticle::ParticleSystem*>(&d)) {
                ++systems;
                particles += ps->numParticles();
            }
        }
    } c;
    root->accept(c);
    EXPECT_EQ(c.systems, 1);
    EXPECT_EQ(c.particles, 0);
}

// The engine refuses a time beyond the longest simulation time itself (the
// front ends' flag checks aside): a stepped graph would run a frame count
// that no long holds. NaN and negative times pose at 0.
TEST(AnimationTime, PosingBeyondTheLongestTimeIsRefused) {
    osg::ref_ptr<osg::Group> root = test::makeAnimatedScene();
    ASSERT_TRUE(integratesOverTime(root.get()));
    EXPECT_THROW(poseSceneAtTime(root.get(), 1.06e21), Error);
    EXPECT_THROW(poseSceneAtTime(root.get(), std::numeric_limits<double>::infinity()), Error);
    EXPECT_THROW(poseSceneAtTime(root.get(), kMaxSimulationTime * 2), Error);
    poseSceneAtTime(root.get(), std::nan(""));
    EXPECT_EQ(posedTime(root.get()), 0.0);
    ExtractOptions o;
    o.time = 1e30;
    std::vector<std::string> warnings;
    EXPECT_THROW(extractScene(root.get(), "animated", o, warnings), Error);
}
