// The CLI contract through the real binary: bad input of every kind gives a
// clear message naming the file or flag, a non-zero exit, no crash and no
// output file; good input writes every image format and the timing and info
// JSON with their contract fields.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <osg/Geode>
#include <osgDB/WriteFile>

#include "core/base/image.h"
#include "tests/test_util.h"

using namespace specula;
using test::shellQuote;

namespace {

struct CliRun {
    int rc = -1;
    std::string out;
};

CliRun cli(const std::string& args) {
    CliRun r;
    r.rc = test::runSpecula(args, &r.out);
    return r;
}

/// Runs several CLI commands at once (each is mostly process start-up).
std::vector<CliRun> cliAll(const std::vector<std::string>& args) {
    std::vector<std::future<CliRun>> running;
    for (const auto& a : args) running.push_back(std::async(std::launch::async, [a] { return cli(a); }));
    std::vector<CliRun> done;
    for (auto& f : running) done.push_back(f.get());
    return done;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

/// A failure as the contract wants it: exit 1 from a handled error (not a
/// signal, not an internal error), with every `needle` in the message.
void expectCleanFailure(const CliRun& r, const std::vector<std::string>& needles, const std::string& what) {
    EXPECT_NE(r.rc, 0) << what << ": " << r.out;
    EXPECT_LT(r.rc, 128) << what << ": killed by a signal: " << r.out;
    EXPECT_EQ(r.rc, 1) << what << ": " << r.out;
    EXPECT_EQ(r.out.find("internal error"), std::string::npos) << what << ": " << r.out;
    for (const auto& n : needles)
        EXPECT_NE(lower(r.out).find(lower(n)), std::string::npos) << what << ": no '" << n << "' in: " << r.out;
}

/// Writes a small valid scene (a quad) to `path`.
void writeQuadScene(const std::string& path) {
    ASSERT_TRUE(osgDB::writeNodeFile(*test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0)), path));
}

/// A temp folder with a valid scene in it; failures must leave only that.
struct Workspace {
    test::TempDir dir;
    std::string scene = dir.file("quad.osgt");
    Workspace() { writeQuadScene(scene); }
    std::string out(const std::string& name = "out.png") const { return dir.file(name); }
    /// Every file in the folder besides the ones the test put there.
    std::vector<std::string> extra(std::vector<std::string> expected) const {
        expected.push_back("quad.osgt");
        std::vector<std::string> e;
        for (const auto& n : dir.list())
            if (std::find(expected.begin(), expected.end(), n) == expected.end()) e.push_back(n);
        return e;
    }
};

constexpr uid_t kNobody = 65534;

/// The CLI with `args` (no shell), as this user, or as uid and gid 65534 when
/// this process is root, so that file permissions stop it as they stop a user.
CliRun cliUnprivileged(const std::vector<std::string>& args) {
    std::vector<std::string> words{SPECULA_BINARY};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    int fds[2];
    CliRun r;
    if (pipe(fds) != 0) return r;
    std::fflush(nullptr);
    const bool drop = geteuid() == 0;
    pid_t pid = fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec.
        dup2(fds[1], 1);
        dup2(fds[1], 2);
        close(fds[0]);
        close(fds[1]);
        if (drop && (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0)) _exit(120);
        execv(argv[0], argv.data());
        _exit(127);
    }
    close(fds[1]);
    char buf[4096];
    ssize_t n;
    while ((n = read(fds[0], buf, sizeof buf)) > 0) r.out.append(buf, size_t(n));
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r.rc == 120) r.out += "\n(the child could not drop to uid 65534)";
    if (r.rc == 127) r.out += "\n(uid 65534 cannot run " SPECULA_BINARY ")";
    return r;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += x + " ";
    return s;
}

}  // namespace

// ---- bad scene files ------------------------------------------------------------

TEST(CliBadInput, MissingFile) {
    Workspace w;
    CliRun r = cli("render " + shellQuote(w.dir.file("nosuch.osgt")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"nosuch.osgt", "no such file"}, "missing file");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
    expectCleanFailure(cli("info " + shellQuote(w.dir.file("nosuch.osgt"))), {"nosuch.osgt", "no such file"},
                       "info, missing file");
}

TEST(CliBadInput, UnreadableFile) {
    // Root reads a mode-000 file anyway: as root the CLI runs as nobody (65534)
    // in a child that drops its privileges before exec, in a folder nobody owns.
    Workspace w;
    ASSERT_EQ(chmod(w.scene.c_str(), 0), 0);
    if (geteuid() == 0) {
        ASSERT_EQ(chown(w.dir.path().c_str(), kNobody, kNobody), 0) << std::strerror(errno);
    }
    CliRun r = cliUnprivileged({"render", w.scene, "--out", w.out()});
    expectCleanFailure(r, {"quad.osgt", "cannot open"}, "unreadable file");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadInput, FolderAsScene) {
    Workspace w;
    CliRun r = cli("render " + shellQuote(w.dir.path()) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {w.dir.path(), "folder"}, "a folder as the scene");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadInput, FormatOsgCannotRead) {
    Workspace w;
    test::writeFileBytes(w.dir.file("scene.xyz"), "1 2 3\n4 5 6\n");
    CliRun r = cli("render " + shellQuote(w.dir.file("scene.xyz")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"scene.xyz", ".xyz"}, "unknown extension");
    EXPECT_TRUE(w.extra({"scene.xyz"}).empty()) << joined(w.extra({"scene.xyz"}));
}

TEST(CliBadInput, GarbageInAnObj) {
    Workspace w;
    std::string garbage;
    for (int i = 0; i < 4096; ++i) garbage += char((i * 7919 + 13) % 256);
    test::writeFileBytes(w.dir.file("garbage.obj"), garbage);
    CliRun r = cli("render " + shellQuote(w.dir.file("garbage.obj")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"garbage.obj"}, "garbage .obj");
    EXPECT_TRUE(w.extra({"garbage.obj"}).empty()) << joined(w.extra({"garbage.obj"}));
}

TEST(CliBadInput, EmptyFile) {
    Workspace w;
    test::writeFileBytes(w.dir.file("empty.osgt"), "");
    CliRun r = cli("render " + shellQuote(w.dir.file("empty.osgt")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"empty.osgt", "empty"}, "empty file");
    EXPECT_TRUE(w.extra({"empty.osgt"}).empty()) << joined(w.extra({"empty.osgt"}));
}

TEST(CliBadInput, EmptyScene) {
    Workspace w;
    osg::ref_ptr<osg::Group> g = new osg::Group;
    g->addChild(new osg::Group);
    ASSERT_TRUE(osgDB::writeNodeFile(*g, w.dir.file("nothing.osgt")));
    ASSERT_NE(test::readFileBytes(w.dir.file("nothing.osgt")).find("osg::Group"), std::string::npos);
    CliRun r = cli("render " + shellQuote(w.dir.file("nothing.osgt")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"nothing.osgt", "no triangles"}, "empty scene");
    EXPECT_TRUE(w.extra({"nothing.osgt"}).empty()) << joined(w.extra({"nothing.osgt"}));
    expectCleanFailure(cli("info " + shellQuote(w.dir.file("nothing.osgt"))), {"nothing.osgt", "no triangles"},
                       "info, empty scene");
}

TEST(CliBadInput, NanVertices) {
    // Binary .osgb: OSG's ASCII .osgt reader turns a written "nan" back into 0.
    Workspace w;
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    (*static_cast<osg::Vec3Array*>(g->getVertexArray()))[1].x() = std::nanf("");
    ASSERT_TRUE(osgDB::writeNodeFile(*test::geodeOf(g, "nanQuad"), w.dir.file("nan.osgb")));
    ASSERT_NE(test::readFileBytes(w.dir.file("nan.osgb")).find(std::string("\x00\x00\xc0\x7f", 4)), std::string::npos)
        << "the file holds the NaN";
    CliRun r = cli("render " + shellQuote(w.dir.file("nan.osgb")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"nan.osgb", "nanQuad", "vertex 1 is not finite (nan, -1, 0)"}, "NaN vertex");
    EXPECT_TRUE(w.extra({"nan.osgb"}).empty()) << joined(w.extra({"nan.osgb"}));
}

TEST(CliBadInput, OutOfRangeIndices) {
    Workspace w;
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    g->removePrimitiveSet(0);
    auto* e = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (unsigned i : {0u, 1u, 2u, 0u, 2u, 4099u}) e->push_back(i);
    g->addPrimitiveSet(e);
    ASSERT_TRUE(osgDB::writeNodeFile(*test::geodeOf(g, "badIndex"), w.dir.file("index.osgt")));
    ASSERT_NE(test::readFileBytes(w.dir.file("index.osgt")).find("4099"), std::string::npos)
        << "the file holds the bad index";
    CliRun r = cli("render " + shellQuote(w.dir.file("index.osgt")) + " --out " + shellQuote(w.out()));
    expectCleanFailure(r, {"index.osgt", "badIndex", "4099", "4 vertices"}, "index out of range");
    EXPECT_TRUE(w.extra({"index.osgt"}).empty()) << joined(w.extra({"index.osgt"}));
}

// ---- bad flags ------------------------------------------------------------------------

struct FlagCase {
    const char* name;
    const char* flags;
    std::vector<std::string> needles;
};

class CliBadFlag : public ::testing::TestWithParam<FlagCase> {};

TEST_P(CliBadFlag, NamesTheFlagAndWritesNothing) {
    Workspace w;
    CliRun r = cli("render " + shellQuote(w.scene) + " --out " + shellQuote(w.out()) + " " + GetParam().flags);
    expectCleanFailure(r, GetParam().needles, GetParam().flags);
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

INSTANTIATE_TEST_SUITE_P(
    Flags, CliBadFlag,
    ::testing::Values(FlagCase{"DepthNegative", "--depth -1", {"--depth", "-1", "out of range"}},
                      FlagCase{"WidthZero", "--width 0", {"--width", "out of range"}},
                      FlagCase{"WidthHuge", "--width 1000000000", {"--width", "1000000000", "out of range"}},
                      FlagCase{"WidthOverflow", "--width 99999999999999999999", {"--width"}},
                      FlagCase{"ThreadsNotANumber", "--threads abc", {"--threads", "'abc'", "not an integer"}},
                      FlagCase{"AccelBogus", "--accel bogus", {"--accel", "'bogus'"}},
                      FlagCase{"SpecularX", "--specular x", {"--specular", "'x'", "phong"}},
                      FlagCase{"EyeTwoNumbers", "--eye 1,2", {"--eye", "1,2", "three numbers"}},
                      FlagCase{"EyeNotFinite", "--eye 1,2,nan", {"--eye", "finite"}},
                      FlagCase{"EyeIsCentre", "--eye 1,2,3 --center 1,2,3", {"eye", "center", "same point"}},
                      FlagCase{"FovyZero", "--fovy 0", {"fovy", "out of range"}},
                      FlagCase{"UpZero", "--up 0,0,0", {"up", "zero vector"}},
                      FlagCase{"UnknownFlag", "--shiny 3", {"--shiny", "unknown flag"}},
                      FlagCase{"MissingValue", "--depth", {"--depth", "needs a value"}}),
    [](const ::testing::TestParamInfo<FlagCase>& info) { return std::string(info.param.name); });

TEST(CliBadInput, MissingOutFlag) {
    Workspace w;
    expectCleanFailure(cli("render " + shellQuote(w.scene)), {"--out"}, "no --out");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadInput, UnknownVerbAndNoArguments) {
    CliRun r = cli("paint");
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find("unknown verb 'paint'"), std::string::npos) << r.out;
    // `specula help` prints the usage and succeeds.
    CliRun help = cli("help");
    EXPECT_EQ(help.rc, 0) << help.out;
    EXPECT_NE(help.out.find("specula render"), std::string::npos) << "usage is printed: " << help.out;
    // No verb opens the workbench; without a display that is a clear
    // error, never a hang (a build without the GUI prints the usage instead).
    std::string out;
    FILE* p = popen("env -u DISPLAY -u WAYLAND_DISPLAY " SPECULA_BINARY " 2>&1", "r");
    ASSERT_NE(p, nullptr);
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int status = pclose(p);
    ASSERT_TRUE(WIFEXITED(status)) << out;
#if SPECULA_TEST_HAVE_GUI
    EXPECT_EQ(WEXITSTATUS(status), 1) << out;
    EXPECT_NE(out.find("specula gui: error: the workbench needs a display"), std::string::npos) << out;
#else
    EXPECT_EQ(WEXITSTATUS(status), 2) << out;
    EXPECT_NE(out.find("specula render SCENE --out IMAGE"), std::string::npos) << "the usage: " << out;
#endif
}

// ---- unwritable output ---------------------------------------------------------------

TEST(CliBadOutput, MissingFolder) {
    Workspace w;
    std::string out = w.dir.file("no/such/folder/out.png");
    CliRun r = cli("render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(out));
    expectCleanFailure(r, {out, "does not exist"}, "missing output folder");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadOutput, FolderAsOutput) {
    Workspace w;
    ASSERT_EQ(mkdir(w.dir.file("sub").c_str(), 0755), 0);
    std::string out = w.dir.file("sub");
    CliRun r = cli("render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(out));
    expectCleanFailure(r, {out, "folder"}, "a folder as the output");
    EXPECT_TRUE(w.extra({"sub"}).empty()) << joined(w.extra({"sub"}));
    EXPECT_TRUE(std::filesystem::is_empty(out)) << "nothing written inside the folder either";
}

TEST(CliBadOutput, UnknownImageExtension) {
    Workspace w;
    CliRun r = cli("render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(w.out("out.bmpx")));
    expectCleanFailure(r, {"out.bmpx", "extension"}, "unknown image extension");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadOutput, UnwritableTimingsWritesNoImage) {
    // The render must not leave an image behind when its timing record cannot be written.
    Workspace w;
    std::string timings = w.dir.file("missing/t.json");
    CliRun r = cli("render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(w.out()) +
                   " --timings " + shellQuote(timings));
    expectCleanFailure(r, {timings, "does not exist"}, "unwritable --timings");
    EXPECT_TRUE(w.extra({}).empty()) << joined(w.extra({}));
}

TEST(CliBadOutput, ExistingOutputSurvivesAFailedRender) {
    Workspace w;
    const std::string precious = "not really a png, but precious";
    const std::string out = w.out();
    test::writeFileBytes(out, precious);
    test::writeFileBytes(w.dir.file("t.json"), precious);
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    (*static_cast<osg::Vec3Array*>(g->getVertexArray()))[1].x() = std::nanf("");
    ASSERT_TRUE(osgDB::writeNodeFile(*test::geodeOf(g), w.dir.file("nan.osgb")));
    const std::string runs[] = {
        "render " + shellQuote(w.dir.file("nan.osgb")) + " --out " + shellQuote(out),
        "render " + shellQuote(w.dir.file("nosuch.osgt")) + " --out " + shellQuote(out),
        "render " + shellQuote(w.scene) + " --width 0 --out " + shellQuote(out),
        "render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(out) + " --timings " +
            shellQuote(w.dir.file("missing/t.json")),
        "render " + shellQuote(w.scene) + " --width 8 --height 8 --out " + shellQuote(w.dir.file("missing/o.png")) +
            " --timings " + shellQuote(w.dir.file("t.json")),
    };
    // Run together: none of them may touch the files, so the order does not matter.
    std::vector<CliRun> results = cliAll(std::vector<std::string>(std::begin(runs), std::end(runs)));
    std::string all;
    for (size_t i = 0; i < results.size(); ++i) {
        EXPECT_EQ(results[i].rc, 1) << runs[i] << ": " << results[i].out;
        all += runs[i] + "\n";
    }
    EXPECT_EQ(test::readFileBytes(out), precious) << all;
    EXPECT_EQ(test::readFileBytes(w.dir.file("t.json")), precious) << all;
    EXPECT_TRUE(w.extra({"out.png", "t.json", "nan.osgb"}).empty())
        << joined(w.extra({"out.png", "t.json", "nan.osgb"}));
}

// ---- good output ----------------------------------------------------------------------

TEST(CliRender, WritesPngJpegTiffAndFloatExr) {
    test::TempDir dir;
    const std::string scene = shellQuote(test::sourcePath("scenes/mirror-lights.osgt"));
    const char* exts[] = {"png", "jpg", "tif", "exr"};
    std::vector<std::string> args;
    for (const char* ext : exts)
        args.push_back("render " + scene + " --width 40 --height 24 --out " +
                       shellQuote(dir.file(std::string("img.") + ext)));
    std::vector<CliRun> results = cliAll(args);
    for (size_t i = 0; i < results.size(); ++i) {
        ASSERT_EQ(results[i].rc, 0) << exts[i] << ": " << results[i].out;
        EXPECT_NE(results[i].out.find("render"), std::string::npos) << "the stage table is printed: " << results[i].out;
    }
    // Each file is what its extension says.
    auto magic = [&](const char* ext) { return test::readFileBytes(dir.file(std::string("img.") + ext)).substr(0, 4); };
    EXPECT_EQ(magic("png"), std::string("\x89PNG", 4));
    EXPECT_EQ(magic("jpg").substr(0, 2), std::string("\xFF\xD8", 2));
    EXPECT_TRUE(magic("tif") == std::string("II*\0", 4) || magic("tif") == std::string("MM\0*", 4));
    EXPECT_EQ(magic("exr"), std::string("\x76\x2f\x31\x01", 4));

    Image png = readImage(dir.file("img.png"));
    Image jpg = readImage(dir.file("img.jpg"));
    Image tif = readImage(dir.file("img.tif"));
    Image exr = readImage(dir.file("img.exr"));
    for (const Image* im : {&png, &jpg, &tif, &exr}) {
        ASSERT_EQ(im->width, 40);
        ASSERT_EQ(im->height, 24);
    }
    double jpegError = 0;
    size_t unquantised = 0;
    for (size_t i = 0; i < png.pixels.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            float p = png.pixels[i][k], e = exr.pixels[i][k];
            // The EXR holds the float colour; the PNG its 8-bit rounding.
            EXPECT_NEAR(std::min(std::max(e, 0.f), 1.f), p, 0.5f / 255.f + 1e-6f) << "pixel " << i;
            EXPECT_EQ(tif.pixels[i][k], p) << "TIFF and PNG are both 8-bit: pixel " << i;
            float scaled = e * 255.f;
            unquantised += (e > 0.f && e < 1.f && std::fabs(scaled - std::round(scaled)) > 0.01f) ? 1 : 0;
            jpegError += std::fabs(jpg.pixels[i][k] - p);
        }
    EXPECT_GT(unquantised, png.pixels.size() / 4) << "EXR values are floats, not 8-bit steps";
    EXPECT_LT(jpegError / double(png.pixels.size() * 3), 0.03) << "JPEG is lossy but close";
}

TEST(CliRender, TimingsJsonHasTheContractFields) {
    test::TempDir dir;
    const std::string scene = test::sourcePath("scenes/mirror-lights.osgt");
    CliRun r = cli("render " + shellQuote(scene) + " --width 50 --height 30 --depth 3 --threads 2 --out " +
                   shellQuote(dir.file("o.png")) + " --timings " + shellQuote(dir.file("t.json")));
    ASSERT_EQ(r.rc, 0) << r.out;
    nlohmann::json j = nlohmann::json::parse(test::readFileBytes(dir.file("t.json")), nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << test::readFileBytes(dir.file("t.json"));
    EXPECT_EQ(j["scene"], scene);
    EXPECT_EQ(j["width"], 50);
    EXPECT_EQ(j["height"], 30);
    ASSERT_TRUE(j["settings"].is_object());
    EXPECT_EQ(j["settings"]["depth"], 3);
    EXPECT_EQ(j["settings"]["accel"], "embree");
    EXPECT_EQ(j["settings"]["threads"], 2);
    ASSERT_TRUE(j["stages_s"].is_object());
    for (const char* k : {"prepare", "build", "render", "total"}) {
        ASSERT_TRUE(j["stages_s"][k].is_number()) << k;
        EXPECT_GE(j["stages_s"][k].get<double>(), 0.0) << k;
    }
    double sum = j["stages_s"]["prepare"].get<double>() + j["stages_s"]["build"].get<double>() +
                 j["stages_s"]["render"].get<double>();
    EXPECT_NEAR(j["stages_s"]["total"].get<double>(), sum, 1e-6);
    ASSERT_TRUE(j["rays"].is_object());
    for (const char* k : {"primary", "shadow", "reflection", "refraction"}) ASSERT_TRUE(j["rays"][k].is_number()) << k;
    EXPECT_EQ(j["rays"]["primary"].get<uint64_t>(), 50u * 30u);
    EXPECT_GT(j["rays"]["shadow"].get<uint64_t>(), 0u);
    EXPECT_GT(j["rays"]["reflection"].get<uint64_t>(), 0u);
    ASSERT_TRUE(j["mrays_per_s"].is_number());
    EXPECT_GT(j["mrays_per_s"].get<double>(), 0.0);
}

TEST(CliInfo, JsonHasCountsBoundAndFeatures) {
    const std::string scene = test::sourcePath("scenes/mirror-lights.osgt");
    CliRun r = cli("info " + shellQuote(scene) + " --json");
    ASSERT_EQ(r.rc, 0) << r.out;
    size_t start = r.out.find('{');
    ASSERT_NE(start, std::string::npos) << r.out;
    nlohmann::json j = nlohmann::json::parse(r.out.substr(start), nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    const auto& c = j["counts"];
    for (const char* k : {"nodes", "drawables", "triangles", "lights", "mirrors", "textures"})
        ASSERT_TRUE(c[k].is_number_unsigned()) << k;
    // The thesis scene: one mirror, four lights, three textures (256², 256², 512²).
    EXPECT_EQ(c["mirrors"], 1);
    EXPECT_EQ(c["lights"], 4);
    EXPECT_EQ(c["textures"], 3);
    EXPECT_GT(c["triangles"].get<size_t>(), 100u);
    EXPECT_GT(c["nodes"].get<size_t>(), c["drawables"].get<size_t>());
    ASSERT_TRUE(j["bounding_sphere"]["center"].is_array());
    EXPECT_EQ(j["bounding_sphere"]["center"].size(), 3u);
    EXPECT_GT(j["bounding_sphere"]["radius"].get<double>(), 0.0);
    ASSERT_TRUE(j["features"].is_array());
    std::vector<std::string> features = j["features"].get<std::vector<std::string>>();
    for (const char* f : {"textures", "spot-lights", "attenuated-lights", "mirrors"})
        EXPECT_NE(std::find(features.begin(), features.end(), f), features.end()) << f;
    std::vector<int> sizes;
    for (const auto& t : j["textures"]) sizes.push_back(t["width"].get<int>() * t["height"].get<int>());
    std::sort(sizes.begin(), sizes.end());
    EXPECT_EQ(sizes, (std::vector<int>{256 * 256, 256 * 256, 512 * 512}));

    CliRun text = cli("info " + shellQuote(scene));
    ASSERT_EQ(text.rc, 0) << text.out;
    EXPECT_NE(text.out.find("triangles"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("mirrors"), std::string::npos) << text.out;
}
