// Hostile input and faults: every file of the bad-input catalogue
// (tests/bad/README.md, generated into SPECULA_BAD_INPUTS_DIR at build time),
// bad presets and flags through the real CLI, a crashing OSG reader behind
// the guarded loader, out-of-memory in the loader and the BVH build, and
// write failures. Each case asserts a clear message, the exit code, no crash,
// and that no output file was written or overwritten.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <osg/ProxyNode>
#include <osgDB/ReadFile>
#include <osgDB/WriteFile>
#include <sstream>
#include <thread>

#include "core/base/error.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

std::string bad(const std::string& rel) {
    return std::string(SPECULA_BAD_INPUTS_DIR) + "/" + rel;
}

const char kSentinel[] = "an older image that must survive";

struct CliRun {
    int code = 0;
    std::string output;
};

/// `specula render FILE --out OUT.png ARGS` with OUT.png already holding
/// kSentinel; on failure asserts OUT.png is untouched and nothing else was
/// left in its folder (no temporary file).
CliRun renderInto(const std::string& file, const std::string& args = "") {
    test::TempDir dir;
    const std::string out = dir.file("out.png");
    test::writeFileBytes(out, kSentinel);
    CliRun r;
    r.code = test::runSpecula("render " + test::shellQuote(file) + " --out " + out + " --width 16 --height 12 " + args,
                              &r.output);
    if (r.code != 0) {
        EXPECT_EQ(test::readFileBytes(out), kSentinel) << "output overwritten by a failed render of " << file;
        EXPECT_EQ(dir.list(), std::vector<std::string>{"out.png"}) << "files left behind by " << file;
    }
    return r;
}

/// The loader processes this process has started (children whose command
/// line holds --specula-loader-server): pid and command line, NULs as spaces.
std::vector<std::pair<pid_t, std::string>> loaderProcesses() {
    std::vector<std::pair<pid_t, std::string>> found;
    const std::string me = std::to_string(getpid());
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator("/proc", ec)) {
        const std::string pid = entry.path().filename().string();
        if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
        std::ifstream status(entry.path() / "status");
        std::string line;
        bool mine = false;
        while (std::getline(status, line))
            if (line.rfind("PPid:", 0) == 0) mine = line.substr(line.find_first_of("0123456789")) == me;
        if (!mine) continue;
        std::ifstream cmd(entry.path() / "cmdline");
        std::string all((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
        std::replace(all.begin(), all.end(), '\0', ' ');
        if (all.find("--specula-loader-server") != std::string::npos) found.emplace_back(pid_t(std::stoi(pid)), all);
    }
    return found;
}

/// Expects exit code 0, the render's "SCENE -> OUT" line and every fragment (warnings) in the output.
void expectRendered(const CliRun& r, const std::string& file, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.code, 0) << file << ":\n" << r.output;
    EXPECT_NE(r.output.find(fs::path(file).filename().string() + " -> "), std::string::npos) << file << ":\n"
                                                                                             << r.output;
    for (const auto& f : fragments)
        EXPECT_NE(r.output.find(f), std::string::npos) << file << ": no '" << f << "' in\n" << r.output;
}

/// Expects exit code 1 and every fragment in the message.
void expectRefused(const CliRun& r, const std::vector<std::string>& fragments, const std::string& what) {
    EXPECT_EQ(r.code, 1) << what << ":\n" << r.output;
    for (const auto& f : fragments)
        EXPECT_NE(r.output.find(f), std::string::npos) << what << ": no '" << f << "' in\n" << r.output;
}

std::string loadError(const std::string& path, const LoadOptions& o = defaultLoadOptions()) {
    try {
        loadSceneFile(path, o);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

// ---- files that are not scene files ------------------------------------------

TEST(HardeningFiles, MissingEmptyFolderFifoAndExtensions) {
    expectRefused(renderInto(bad("misc/nope.osgt")), {"nope.osgt", "no such file"}, "missing");
    expectRefused(renderInto(bad("misc/empty.osgt")), {"empty.osgt", "the file is empty"}, "empty osgt");
    expectRefused(renderInto(bad("misc/empty.obj")), {"empty.obj", "the file is empty"}, "empty obj");
    expectRefused(renderInto(bad("misc/folder.osgt")), {"folder.osgt", "is a folder"}, "folder");
    expectRefused(renderInto(bad("misc/no-extension")), {"no-extension", "no file extension"}, "no extension");
    expectRefused(renderInto(bad("misc/unknown.xyz")), {"unknown.xyz", "no reader for '.xyz'"}, "unknown extension");
    test::TempDir dir;
    const std::string fifo = dir.file("pipe.osgt");
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    expectRefused(renderInto(fifo), {"pipe.osgt", "not a regular file"}, "fifo");
}

TEST(HardeningFiles, WrongExtensions) {
    // The mismatches are refused by name, except binary osgt content named
    // .osgb, which the osgb reader takes (its image is then looked for by name).
    for (const char* f : {"misc/png-named.osgt", "misc/text-named.ive", "misc/osgt-named.3ds", "misc/binary-zeros.osgt",
                          "misc/whitespace.obj"}) {
        CliRun r = renderInto(bad(f));
        expectRefused(r, {fs::path(f).filename().string()}, f);
    }
    expectRefused(renderInto(bad("misc/osgb-named.osgt")),
                  {"osgb-named.osgt", "OSG could not read the scene: the reader did not handle it"},
                  "osgb named .osgt");
    expectRendered(renderInto(bad("misc/osgt-named.osgb")), "misc/osgt-named.osgb", {});
}

// ---- scenes that read but cannot be rendered faithfully ----------------------

TEST(HardeningScenes, NothingToTrace) {
    expectRefused(renderInto(bad("scenes/no-geometry.osgt")), {"no-geometry.osgt", "no triangles"}, "no geometry");
    expectRefused(renderInto(bad("scenes/light-only.osgt")), {"light-only.osgt", "no triangles"}, "light only");
}

TEST(HardeningScenes, NoLightsRendersWithTheHeadlightOrBlack) {
    CliRun r = renderInto(bad("scenes/no-lights.osgt"));
    EXPECT_EQ(r.code, 0) << r.output;
    CliRun dark = renderInto(bad("scenes/no-lights.osgt"), "--no-headlight");
    EXPECT_EQ(dark.code, 0) << dark.output;
}

TEST(HardeningScenes, NonFiniteCoordinates) {
    expectRefused(renderInto(bad("scenes/nan-vertex.osgb")), {"nan-vertex.osgb", "not finite"}, "nan vertex");
    expectRefused(renderInto(bad("scenes/inf-vertex.osgb")), {"inf-vertex.osgb", "not finite"}, "inf vertex");
    // The text writer prints "nan", which the osgt reader does not parse as a
    // number: the vertex it reads is finite and the scene renders.
    expectRendered(renderInto(bad("scenes/nan-vertex.osgt")), "scenes/nan-vertex.osgt", {});
}

TEST(HardeningScenes, HugeTinyCoordinatesAndBadNormalsRender) {
    // Coordinates near FLT_MAX overflow the bounding sphere: no home camera, said so.
    expectRefused(renderInto(bad("scenes/huge-coords.osgt")),
                  {"huge-coords.osgt", "bounding sphere is not finite", "--eye and --center"}, "huge coordinates");
    for (const char* f : {"scenes/tiny-coords.osgt", "scenes/nan-normal.osgb"})
        expectRendered(renderInto(bad(f)), f, {});
}

TEST(HardeningScenes, IndicesPastTheVertexArray) {
    expectRefused(renderInto(bad("scenes/index-past-end.osgt")), {"index-past-end.osgt", "999"}, "DrawElements");
    expectRefused(renderInto(bad("scenes/drawarrays-past-end.osgt")), {"drawarrays-past-end.osgt"}, "DrawArrays");
}

TEST(HardeningScenes, MismatchedArraysWarnOrRefuse) {
    expectRendered(renderInto(bad("scenes/mismatched-arrays.osgt")), "scenes/mismatched-arrays.osgt",
                   {"warning: ",
                    "mismatched-arrays.osgt: [Group]/geode/[Geometry]: normal array shorter than the vertex "
                    "array; normals computed instead"});
}

TEST(HardeningScenes, HugeArraysRunOutOfTheLoadersMemoryNotOurs) {
    // huge-primitive-list makes the osgt reader loop: the timeout stops it.
    setenv("SPECULA_LOAD_TIMEOUT", "2", 1);
    for (const char* f : {"scenes/huge-array.osgt", "scenes/huge-primitive-list.osgt", "scenes/inline-image-huge.osgb",
                          "misc/unterminated-quote.osgt"}) {
        CliRun r = renderInto(bad(f), "");
        expectRefused(r, {fs::path(f).filename().string()}, f);
    }
    unsetenv("SPECULA_LOAD_TIMEOUT");
#ifndef SPECULA_TEST_SANITIZED
    EXPECT_NE(loadError(bad("scenes/huge-array.osgt")).find("ran out of memory"), std::string::npos);
#endif
}

// ---- textures -----------------------------------------------------------------

TEST(HardeningTextures, MissingCorruptAndTruncatedTexturesAreNamed) {
    // The scene renders untextured, with a warning naming the scene and the image.
    for (auto [file, warning] :
         {std::pair<const char*, const char*>{"scenes/missing-texture.osgt",
                                              "texture image 'does-not-exist.png' was not found"},
          {"scenes/corrupt-texture.osgt", "texture image 'corrupt.png' could not be read"},
          {"scenes/truncated-texture.osgt", "texture image 'truncated.png' could not be read"},
          {"scenes/texture-is-folder.osgt", "texture image 'folder-texture.png' is not a regular file; not read"}}) {
        expectRendered(renderInto(bad(file)), file, {"warning: " + bad(file) + ": " + warning});
    }
}

TEST(HardeningTextures, BeyondTheBudgetRefusedBeforeDecoding) {
    expectRefused(renderInto(bad("scenes/huge-texture.osgt")),
                  {"huge-texture.osgt", "huge-16385.png", "16385x16384", "beyond the budget"}, "16385x16384");
    expectRefused(renderInto(bad("scenes/absurd-texture.osgt")), {"absurd.png", "1000000x1000000", "beyond the budget"},
                  "1e6 x 1e6");
}

TEST(HardeningTextures, TextureLoadOutOfMemoryIsAnErrorAndTheProgramGoesOn) {
#ifdef SPECULA_TEST_SANITIZED
    GTEST_SKIP() << "the loader's memory limit is off under sanitizers";
#else
    LoadOptions small = defaultLoadOptions();
    small.memoryBudgetBytes = size_t(24) << 20;  // the 4096^2 RGB texture needs 48 MB
    std::string e = loadError(bad("scenes/big-texture.osgt"), small);
    EXPECT_NE(e.find("big-texture.osgt"), std::string::npos) << e;
    EXPECT_NE(e.find("memory"), std::string::npos) << e;
    // Same process, default budget: it loads, texture and all.
    osg::ref_ptr<osg::Node> n = loadSceneFile(bad("scenes/big-texture.osgt"));
    ASSERT_TRUE(n);
#endif
}

// ---- the guarded loader against readers that crash or hang ------------------

TEST(HardeningLoader, ACrashingReaderBecomesAnError) {
    // Catalogue files that crash OSG 3.6.5's readers in-process. Each is first
    // read unguarded in a child, so this test survives it; the first that
    // really crashes is then loaded guarded.
    std::string crasher;
    for (const char* f : {"formats/3ds-corrupt-01.3ds", "formats/osgb-corrupt-04.osgb", "formats/osgt-corrupt-16.osgt",
                          "misc/garbage.obj"}) {
        LoadOptions direct;
        direct.isolate = false;
        int code = test::inChild([&] {
            alarm(5);
            try {
                loadSceneFile(bad(f), direct);
            } catch (...) {
            }
            return 0;
        });
        if (code > 128 && code != 128 + SIGALRM) {
            crasher = bad(f);
            break;
        }
    }
    if (crasher.empty()) GTEST_SKIP() << "none of the known crashers crashes this build's OSG readers in-process";
    std::string e = loadError(crasher);
    EXPECT_NE(e.find(crasher), std::string::npos) << e;
    EXPECT_NE(e.find("crashed (signal 11, SIGSEGV)"), std::string::npos) << e;
    // And the CLI: exit 1, a message, no output.
    expectRefused(renderInto(crasher), {fs::path(crasher).filename().string(), "crashed"}, crasher);
}

TEST(HardeningLoader, AHangingReaderIsStoppedByTheTimeout) {
    // A FIFO opened by a reader blocks forever; the loader refuses FIFOs by
    // name, so hide one behind a scene whose texture is a FIFO... which the
    // image guard also refuses. What is left to hang is OSG itself: an .osgt
    // with a proxy to a FIFO scene file, read by OSG's ProxyNode loading.
    test::TempDir dir;
    const std::string fifo = dir.file("child.osgt");
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const std::string scene = dir.file("proxy.osgt");
    osg::ref_ptr<osg::ProxyNode> proxy = new osg::ProxyNode;
    proxy->setFileName(0, "child.osgt");
    proxy->setLoadingExternalReferenceMode(osg::ProxyNode::LOAD_IMMEDIATELY);
    ASSERT_TRUE(osgDB::writeNodeFile(*proxy, scene));
    LoadOptions o = defaultLoadOptions();
    o.timeoutSeconds = 1.5;
    // While the worker hangs, look at the process it was forked from: the
    // loader process, this program started afresh in loader mode (so it holds
    // none of this multi-threaded process's locks), a child of this one.
    std::string serverCmdline;
    std::thread watcher([&] {
        for (int tries = 0; tries < 100 && serverCmdline.empty(); ++tries) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            for (const auto& p : loaderProcesses()) serverCmdline = p.second;
        }
    });
    double t0 = nowSeconds();
    std::string e = loadError(scene, o);
    double took = nowSeconds() - t0;
    watcher.join();
    EXPECT_EQ(serverCmdline.rfind("specula-loader --specula-loader-server ", 0), 0u) << serverCmdline;
    EXPECT_NE(e.find("proxy.osgt"), std::string::npos) << e;
    EXPECT_NE(e.find("did not finish within 1.5 s"), std::string::npos) << e;
    EXPECT_LT(took, 10.0);
    // The process is fine afterwards.
    EXPECT_TRUE(loadSceneFile(test::sourcePath("scenes/two-mirrors.osgt")));
}

TEST(HardeningLoader, TheLoaderMarkerInTheUsersEnvironmentChangesNothing) {
    // The loader process is recognised by an environment marker *and* its
    // argument; a marker left in the environment alone is ignored, and the
    // child does not pass it on.
    std::string out;
    EXPECT_EQ(test::runSpecula("info " + test::sourcePath("scenes/two-mirrors.osgt") + " --json", &out), 0) << out;
    std::string withMarker;
    EXPECT_EQ(test::runSpecula("info " + test::sourcePath("scenes/two-mirrors.osgt") + " --json", &withMarker,
                               "SPECULA_LOADER_CHILD=1"),
              0)
        << withMarker;
    auto untimed = [](const std::string& json) {  // without the lines that hold timings
        std::istringstream in(json);
        std::string line, kept;
        while (std::getline(in, line))
            if (line.find("_ms\"") == std::string::npos) kept += line + "\n";
        return kept;
    };
    EXPECT_EQ(untimed(out), untimed(withMarker));
    EXPECT_NE(untimed(out).find("\"triangles\": 2112"), std::string::npos) << out;
    // Loader mode with arguments that do not parse fails at once and says so.
    std::string bad;
    EXPECT_EQ(test::runSpecula("--specula-loader-server 0", &bad, "SPECULA_LOADER_CHILD=1"), 5) << bad;
    EXPECT_NE(bad.find("malformed arguments"), std::string::npos) << bad;
}

TEST(HardeningLoader, ALoaderProcessKilledFromOutsideIsReplaced) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    ASSERT_TRUE(loadSceneFile(scene));
    // Find the loader process (a child of this one) and kill it.
    int killed = 0;
    for (const auto& p : loaderProcesses()) killed += ::kill(p.first, SIGKILL) == 0;
    EXPECT_EQ(killed, 1);
    // The next load notices, starts a new one and succeeds.
    std::vector<std::string> warnings;
    osg::ref_ptr<osg::Node> n = loadSceneFile(scene, defaultLoadOptions(), &warnings);
    ASSERT_TRUE(n);
    EXPECT_TRUE(warnings.empty());
}

TEST(HardeningLoader, GuardedLoadRendersTheBundledScenesIdentically) {
    RenderSettings s;
    s.width = 64;
    s.height = 40;
    s.threads = 2;
    LoadOptions direct = defaultLoadOptions();
    direct.isolate = false;
    LoadOptions guarded = defaultLoadOptions();
    guarded.isolate = true;
    std::vector<std::string> files = {test::sourcePath("scenes/mirror-lights.osgt"),
                                      test::sourcePath("scenes/two-mirrors.osgt")};
    const std::string lz = std::string(SPECULA_MODELS_DIR) + "/lz.osgt";
    const bool haveLz = fs::exists(lz);
    if (haveLz) files.push_back(lz);
    ThreadPool pool(2);
    for (const auto& f : files) {
        std::vector<std::string> wDirect, wGuarded;
        osg::ref_ptr<osg::Node> a = loadSceneFile(f, direct, &wDirect);
        osg::ref_ptr<osg::Node> b = loadSceneFile(f, guarded, &wGuarded);
        EXPECT_EQ(wDirect, wGuarded) << f;
        PreparedScene pa = prepareSceneGraph(a.get(), f, s), pb = prepareSceneGraph(b.get(), f, s);
        EXPECT_EQ(pa.scene.triangles.size(), pb.scene.triangles.size()) << f;
        EXPECT_EQ(pa.scene.textures.size(), pb.scene.textures.size()) << f;
        for (size_t i = 0; i < std::min(pa.scene.textures.size(), pb.scene.textures.size()); ++i) {
            EXPECT_EQ(pa.scene.textures[i].name, pb.scene.textures[i].name) << f;
            EXPECT_EQ(pa.scene.textures[i].width(), pb.scene.textures[i].width()) << f;
        }
        Image ia = renderPrepared(pa, s, pool).image, ib = renderPrepared(pb, s, pool).image;
        ASSERT_EQ(ia.pixels.size(), ib.pixels.size());
        size_t differing = 0;
        for (size_t i = 0; i < ia.pixels.size(); ++i) differing += !(ia.pixels[i] == ib.pixels[i]);
        EXPECT_EQ(differing, 0u) << f << ": the guarded load renders differently";
    }
    SPECULA_REQUIRE_OR_SKIP(haveLz, "no " << lz << ": only the bundled scenes were compared");
}

// A sweep over every truncated and corrupted file of one format, loaded
// guarded in this process: only specula::Error may come out, naming the file,
// and what loads must extract and render.
class CorruptFormat : public ::testing::TestWithParam<const char*> {};

TEST_P(CorruptFormat, EveryVariantLoadsOrFailsCleanly) {
    const std::string ext = std::string(".") + GetParam();
    LoadOptions o = defaultLoadOptions();
    o.timeoutSeconds = 1;  // a sound variant loads in ~0.2 s; the hanging ones would go on for ever
    RenderSettings s;
    s.width = 12;
    s.height = 8;
    s.threads = 1;
    ThreadPool pool(1);
    int files = 0, loaded = 0, rendered = 0, refused = 0, crashed = 0, hung = 0;
    for (const auto& e : fs::directory_iterator(bad("formats"))) {
        if (e.path().extension() != ext || e.path().stem() == "good") continue;
        const std::string p = e.path().string();
        ++files;
        try {
            osg::ref_ptr<osg::Node> n = loadSceneFile(p, o);
            ++loaded;
            PreparedScene ps = prepareSceneGraph(n.get(), p, s);
            renderPrepared(ps, s, pool);
            ++rendered;
        } catch (const Error& err) {
            ++refused;
            std::string m = err.what();
            EXPECT_NE(m.find(e.path().filename().string()), std::string::npos) << m;
            crashed += m.find("crashed") != std::string::npos || m.find("aborted") != std::string::npos;
            hung += m.find("did not finish") != std::string::npos;
        }
    }
    EXPECT_GE(files, 27);
    std::printf("%s: %d variants: %d loaded (%d rendered), %d refused, of which the reader crashed %d, hung %d\n",
                GetParam(), files, loaded, rendered, refused, crashed, hung);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, CorruptFormat, ::testing::Values("osgt", "osgb", "ive", "obj", "iv", "3ds"));

// ---- presets and flags ------------------------------------------------------------

TEST(HardeningPresets, BadPresetsNameTheKeyOrPosition) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    struct Case {
        const char* file;
        std::vector<std::string> fragments;
    };
    for (const Case& c : std::vector<Case>{{"syntax.json", {"syntax.json", "invalid JSON"}},
                                           {"type-string.json", {"'width'", "expected an integer"}},
                                           {"type-float.json", {"'depth'", "expected an integer"}},
                                           {"range-depth.json", {"'depth'", "out of range"}},
                                           {"range-width.json", {"'width'", "out of range"}},
                                           {"unknown-key.json", {"'widht'", "unknown key"}},
                                           {"not-object.json", {"not-object.json", "JSON object"}},
                                           {"bad-accel.json", {"'accel'", "optix"}},
                                           {"bad-camera.json", {"bad-camera.json", "fovy"}},
                                           {"bad-vector.json", {"camera.eye", "[x, y, z]"}},
                                           {"empty.json", {"empty.json", "invalid JSON"}},
                                           {"binary.json", {"binary.json", "invalid JSON"}}}) {
        expectRefused(renderInto(scene, "--preset " + bad(std::string("presets/") + c.file)), c.fragments, c.file);
    }
    expectRefused(renderInto(scene, "--preset no-such-preset"), {"no-such-preset", "not found"}, "unknown preset");
}

TEST(HardeningFlags, BadFlagsNameTheFlag) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    struct Case {
        const char* args;
        std::vector<std::string> fragments;
    };
    for (const Case& c : std::vector<Case>{{"--depth -1", {"--depth", "out of range"}},
                                           {"--width 0", {"--width", "out of range"}},
                                           {"--width 1000000000", {"--width", "out of range"}},
                                           {"--width 1e9", {"--width", "not an integer"}},
                                           {"--height 99999999999999999999", {"--height", "not an integer"}},
                                           {"--accel optix", {"--accel", "optix", "embree"}},
                                           {"--threads -3", {"--threads", "out of range"}},
                                           {"--spp 0", {"--spp", "out of range"}},
                                           {"--fovy nan", {"--fovy", "finite"}},
                                           {"--fovy 180", {"fovy", "out of range"}},
                                           {"--eye 1,2", {"--eye", "three numbers"}},
                                           {"--eye 0,0,0 --center 0,0,0", {"eye and center"}},
                                           {"--depth", {"--depth", "needs a value"}},
                                           {"--bogus 3", {"--bogus", "unknown flag"}}}) {
        expectRefused(renderInto(scene, c.args), c.fragments, c.args);
    }
    // No --out at all, or an --out the writer cannot take: refused before rendering.
    std::string out;
    EXPECT_EQ(test::runSpecula("render " + scene, &out), 1);
    EXPECT_NE(out.find("--out"), std::string::npos) << out;
    test::TempDir dir;
    EXPECT_EQ(test::runSpecula("render " + scene + " --width 8 --height 8 --out " + dir.file("x.bmpx"), &out), 1);
    EXPECT_NE(out.find("x.bmpx"), std::string::npos) << out;
    EXPECT_TRUE(dir.list().empty());
}

// ---- faults: out of memory, write failures ------------------------------------------

// The out-of-memory BVH build runs in a fresh process (this binary again,
// only the test below): TBB, which Embree builds with, does not survive a
// fork once its workers exist, so a forked child of a process that has
// rendered would hang rather than fail.
TEST(HardeningFaults, BvhBuildOutOfMemoryIsAnErrorAndTheProgramGoesOn) {
#ifdef SPECULA_TEST_SANITIZED
    GTEST_SKIP() << "RLIMIT_AS cannot be used under sanitizers (shadow memory)";
#else
    std::string cmd = "SPECULA_BVH_OOM_CHILD=1 /proc/" + std::to_string(getpid()) +
                      "/exe --gtest_filter=HardeningFaultsChild.BvhBuildUnderAnAddressSpaceCap 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_TRUE(p);
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int status = pclose(p);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
    EXPECT_NE(out.find("[  PASSED  ] 1 test"), std::string::npos) << out;
#endif
}

TEST(HardeningFaultsChild, BvhBuildUnderAnAddressSpaceCap) {
    if (!std::getenv("SPECULA_BVH_OOM_CHILD")) GTEST_SKIP() << "run by HardeningFaults.BvhBuildOutOfMemory...";
    // A 2M-triangle scene built first, then the address space capped 400 MB
    // above what is in use (the BVH needs more), then the Embree build.
    RenderScene big;
    const int n = 1000;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) big.positions.push_back(Vec3(float(x), float(y), float((x * y) % 7)));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            uint32_t a = uint32_t(y * (n + 1) + x);
            big.triangles.push_back({a, a + 1, a + uint32_t(n) + 2});
            big.triangles.push_back({a, a + uint32_t(n) + 2, a + uint32_t(n) + 1});
        }
    big.materials.resize(1);
    big.triangleMaterial.assign(big.triangles.size(), 0);
    std::ifstream status("/proc/self/status");
    std::string line;
    size_t vm = 0;
    while (std::getline(status, line))
        if (line.rfind("VmSize:", 0) == 0) vm = size_t(std::stoull(line.substr(7))) * 1024;
    ASSERT_GT(vm, 0u);
    struct rlimit old {};
    getrlimit(RLIMIT_AS, &old);
    struct rlimit cap = old;
    cap.rlim_cur = rlim_t(vm + (size_t(400) << 20));
    ASSERT_EQ(setrlimit(RLIMIT_AS, &cap), 0);
    std::string message;
    try {
        createAccelerator(AccelKind::Embree, big);
    } catch (const Error& e) {
        message = e.what();
    }
    setrlimit(RLIMIT_AS, &old);
    EXPECT_NE(message.find("out of memory"), std::string::npos) << "'" << message << "'";
    // Usable afterwards: a small scene builds and renders.
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(test::makeQuad(-1, -1, 1, 1, 0));
    RenderSettings s;
    s.width = 8;
    s.height = 8;
    s.threads = 1;
    Image img = test::renderGraph(geode.get(), s);
    EXPECT_EQ(img.pixels.size(), 64u);
}

namespace {

/// In a child with the file size capped at `limit` bytes (the kernel then
/// fails write() with EFBIG, as a full disk fails it with ENOSPC): `write`
/// must throw specula::Error naming the path and leave the old file intact
/// and no temporary file; with the cap lifted the same write must succeed.
int writeUnderFileSizeLimit(const std::string& dir, const std::string& path, const std::function<void()>& write) {
    return test::inChild([&] {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit old {};
        getrlimit(RLIMIT_FSIZE, &old);
        struct rlimit cap = old;
        cap.rlim_cur = 4096;
        setrlimit(RLIMIT_FSIZE, &cap);
        bool threwNamed = false;
        try {
            write();
        } catch (const Error& e) {
            threwNamed = std::string(e.what()).find(path) != std::string::npos;
        }
        setrlimit(RLIMIT_FSIZE, &old);
        if (!threwNamed) return 2;
        if (test::readFileBytes(path) != kSentinel) return 3;
        size_t entries = 0;
        for (auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() || e.is_directory();
        if (entries != 1) return 4;
        write();  // now it must work
        return test::readFileBytes(path) == kSentinel ? 5 : 0;
    });
}

/// Expects `body` to return 0 in a fresh run of this test binary (gtest's
/// threadsafe death-test style starts the binary again and runs this test
/// up to here), which removes `dir` before it exits. A plain fork of a
/// process that earlier tests of the same run left worker threads in can
/// wait forever: after an EXR write, OpenEXR's pool in the child waits for
/// threads the child does not have (a whole-binary run hung here).
void expectZeroInFreshProcess(const std::string& dir, const std::function<int()>& body, const std::string& meaning) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(
        {
            const int code = body();
            std::error_code ec;
            fs::remove_all(dir, ec);  // _Exit runs no destructors
            std::_Exit(code);
        },
        ::testing::ExitedWithCode(0), "")
        << meaning;
}

Image noise(int w, int h) {
    Image img(w, h);
    uint32_t x = 1;
    for (auto& p : img.pixels) {
        x = x * 1664525u + 1013904223u;
        p = Vec3(float(x >> 8 & 255) / 255.f, float(x >> 16 & 255) / 255.f, float(x >> 24) / 255.f);
    }
    return img;
}

}  // namespace

TEST(HardeningFaults, ImageWriteFailureKeepsTheOldFile) {
    for (const char* ext : {"png", "exr", "tif", "jpg"}) {
        test::TempDir dir;
        const std::string path = dir.file(std::string("render.") + ext);
        test::writeFileBytes(path, kSentinel);
        Image img = noise(256, 256);  // far beyond 4 kB in every format
        expectZeroInFreshProcess(
            dir.path(), [&] { return writeUnderFileSizeLimit(dir.path(), path, [&] { writeImage(img, path); }); },
            std::string(ext) +
                ": 2 no error naming the file, 3 old file damaged, 4 temporary left, "
                "5 no write after the fault");
    }
}

TEST(HardeningFaults, TextWriteFailureKeepsTheOldFile) {
    test::TempDir dir;
    const std::string path = dir.file("timings.json");
    test::writeFileBytes(path, kSentinel);
    std::string text(20000, 'x');
    expectZeroInFreshProcess(
        dir.path(), [&] { return writeUnderFileSizeLimit(dir.path(), path, [&] { writeTextFileAtomic(path, text); }); },
        "2 no error naming the file, 3 old file damaged, 4 temporary left, 5 no write after");
}

TEST(HardeningFaults, ReadOnlyFolderRefusesWritesCleanly) {
    // As root, permissions do not stop writes: the child drops to 'nobody'.
    test::TempDir dir;
    const std::string ro = dir.file("readonly");
    fs::create_directory(ro);
    const std::string path = ro + "/render.png";
    test::writeFileBytes(path, kSentinel);
    chmod(dir.path().c_str(), 0755);
    chmod(ro.c_str(), 0555);
    chmod(path.c_str(), 0644);
    int code = test::inChild([&] {
        if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return 10;
        int bad = 0;
        try {
            writeImage(noise(8, 8), path);
            bad |= 1;
        } catch (const Error& e) {
            if (std::string(e.what()).find(path) == std::string::npos) bad |= 2;
        }
        try {
            writeTextFileAtomic(ro + "/t.json", "{}");
            bad |= 4;
        } catch (const Error& e) {
            if (std::string(e.what()).find("t.json") == std::string::npos) bad |= 8;
        }
        return bad;
    });
    EXPECT_EQ(code, 0) << "1/4: a write into a read-only folder succeeded; 2/8: the error does not name the file";
    EXPECT_EQ(test::readFileBytes(path), kSentinel);
    EXPECT_EQ(fs::directory_iterator(ro) == fs::directory_iterator(), false);
    size_t n = 0;
    for (auto& e : fs::directory_iterator(ro)) n += !e.path().empty();
    EXPECT_EQ(n, 1u) << "a temporary file was left in the read-only folder";
}

TEST(HardeningFaults, CliRenderIntoReadOnlyFolderKeepsTheOldImage) {
    if (geteuid() == 0) {
        // The CLI runs as root here, where folder permissions do not apply;
        // /proc/self is a folder no one can create files in.
        std::string out;
        int code = test::runSpecula("render " + test::sourcePath("scenes/two-mirrors.osgt") +
                                        " --width 8 --height 8 --out /proc/self/specula.png",
                                    &out);
        EXPECT_EQ(code, 1) << out;
        EXPECT_NE(out.find("/proc/self/specula.png"), std::string::npos) << out;
        return;
    }
    test::TempDir dir;
    const std::string path = dir.file("render.png");
    test::writeFileBytes(path, kSentinel);
    chmod(dir.path().c_str(), 0555);
    std::string out;
    EXPECT_EQ(
        test::runSpecula(
            "render " + test::sourcePath("scenes/two-mirrors.osgt") + " --width 8 --height 8 --out " + path, &out),
        1)
        << out;
    EXPECT_EQ(test::readFileBytes(path), kSentinel);
}
