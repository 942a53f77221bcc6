// No path left that crashes or renders wrong: every accelerator on every
// bundled scene (scenes/*.osgt) at a tiny size.
//  - RenderMatrix (in-process): the main flags (depth 0 and 3, every mip
//    mode, spp 1 and 4, both Fresnel models, both glass-shadow modes) in 8
//    combinations that contain every pair of values of any two flags; each
//    image is finite and non-negative, and the OSG paths' images agree with
//    Embree's.
//  - VerbMatrix (the `specula` binary): every verb of `specula help` with
//    every accelerator on every scene; exit code 0 and well-formed output,
//    checked against the same computation in-process where there is one.
// Scene and accelerator are in each case's name (CTest runs the cases in
// parallel); a failing flag combination or verb is named in the failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "core/accel/osg_accel.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kWidth = 24, kHeight = 16;
const AccelKind kAccels[] = {AccelKind::Embree, AccelKind::KdTree, AccelKind::None};

/// scenes/*.osgt, sorted.
std::vector<std::string> bundledScenes() {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(test::sourcePath("scenes")))
        if (e.path().extension() == ".osgt") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

/// "mirror-lights" -> "mirror_lights" (gtest names take letters, digits and '_').
std::string caseName(const std::string& path) {
    std::string s = fs::path(path).stem().string();
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
}

/// Each scene loaded once per process.
osg::Node* loaded(const std::string& path) {
    static std::map<std::string, osg::ref_ptr<osg::Node>> cache;
    osg::ref_ptr<osg::Node>& n = cache[path];
    if (!n) n = loadSceneFile(path);
    return n.get();
}

RenderSettings tiny(AccelKind accel) {
    RenderSettings s;
    s.width = kWidth;
    s.height = kHeight;
    s.threads = 1;  // CTest runs cases side by side
    s.tileSize = 8;
    s.accel = accel;
    return s;
}

// ---- flag combinations ------------------------------------------------------

/// Combination i (0..7) with bits a, b, c: depth from a, mip from (b, c),
/// spp from a^b, Fresnel from a^c, glass shadows from a^b^c. Any two of the
/// five flags take every pair of their values across the 8 (the four
/// derived bits are pairwise independent linear forms of a, b, c).
struct FlagSet {
    int depth = 2, spp = 1;
    MipMode mip = MipMode::Off;
    FresnelModel fresnel = FresnelModel::Exact;
    GlassShadows glass = GlassShadows::Opaque;

    static FlagSet combination(int i) {
        const int a = i & 1, b = (i >> 1) & 1, c = (i >> 2) & 1;
        FlagSet f;
        f.depth = a ? 3 : 0;
        f.mip = MipMode(i >> 1);
        f.spp = (a ^ b) ? 4 : 1;
        f.fresnel = (a ^ c) ? FresnelModel::Schlick : FresnelModel::Exact;
        f.glass = (a ^ b ^ c) ? GlassShadows::Tinted : GlassShadows::Opaque;
        return f;
    }
    void apply(RenderSettings& s) const {
        s.depth = depth;
        s.spp = spp;
        s.mip = mip;
        s.fresnel = fresnel;
        s.glassShadows = glass;
    }
    std::string name() const {
        return "d" + std::to_string(depth) + "_" + toString(mip) + "_spp" + std::to_string(spp) + "_" +
               toString(fresnel) + "_" + toString(glass);
    }
};

TEST(RenderMatrixFlags, EveryPairOfFlagValuesIsCovered) {
    // The covering claimed above, checked: pairs of (flag, value) seen together.
    std::set<std::string> pairs;
    for (int i = 0; i < 8; ++i) {
        FlagSet f = FlagSet::combination(i);
        std::vector<std::string> v{"depth" + std::to_string(f.depth), std::string("mip") + toString(f.mip),
                                   "spp" + std::to_string(f.spp), std::string("fresnel") + toString(f.fresnel),
                                   std::string("glass") + toString(f.glass)};
        for (size_t p = 0; p < v.size(); ++p)
            for (size_t q = p + 1; q < v.size(); ++q) pairs.insert(v[p] + "+" + v[q]);
    }
    // depth x mip 2*4, depth x {spp, fresnel, glass} 3*2*2, mip x {spp, fresnel, glass} 3*4*2, the rest 3*2*2.
    EXPECT_EQ(pairs.size(), size_t(8 + 12 + 24 + 12));
}

/// Whether the 8-bit values of two pixels differ by more than one step in some channel.
bool overOneStep(const Vec3& p, const Vec3& q) {
    bool differs = false;
    for (int c = 0; c < 3; ++c) differs |= std::abs(test::byteOf(p[c]) - test::byteOf(q[c])) > 1;
    return differs;
}

/// Whether a primary ray of pixel (x, y) meets an edge tie: the two
/// accelerators hit different triangles at the same distance with both hits
/// on an edge of their triangle (an edge or corner two triangles share), or
/// one hits on an edge where the other misses (a silhouette edge).
bool primaryTie(const Tracer& tracer, const Accelerator& a, const Accelerator& b, int spp, int x, int y) {
    auto onEdge = [](const Hit& h) { return std::min({h.u, h.v, 1.f - h.u - h.v}) < 1e-4f; };
    for (int k = 0; k < spp; ++k) {
        const Vec2 sp = Tracer::samplePosition(k, spp);
        Ray r;
        r.origin = tracer.camera().eye();
        r.dir = tracer.camera().direction(float(x) + sp.x, float(y) + sp.y);
        Hit ha, hb;
        const bool fa = a.intersect(r, ha), fb = b.intersect(r, hb);
        if (fa && fb && ha.prim != hb.prim && std::fabs(ha.t - hb.t) <= 1e-4f * std::max(ha.t, 1.f) && onEdge(ha) &&
            onEdge(hb))
            return true;
        if (fa != fb && onEdge(fa ? ha : hb)) return true;
    }
    return false;
}

using RenderCase = std::tuple<std::string, AccelKind>;

class RenderMatrix : public ::testing::TestWithParam<RenderCase> {};

}  // namespace

// One case per scene and accelerator; the flag combinations run inside it
// (SCOPED_TRACE names the one that fails) on one preparation, which none of
// these flags affects, to spare 8 process start-ups, loads and builds a case.
//
// Agreement: every pixel within one 8-bit step of Embree's (the OSG paths
// re-solve hits in double, Embree in float), as in tests/accel_test.cpp,
// except pixels whose primary rays meet an edge tie (primaryTie): there the
// intersectors may pick different triangles, so no bound on the difference
// holds. tests/accel_test.cpp allows such pixels by count (0.2%, at least
// 2), which at this size is 2 pixels, and the symmetric bundled scenes put
// up to 4 ties exactly on pixel centres or on the sample pattern's pixel
// edges (its first sample sits on the pixel's top edge, which for an even
// height runs through the image centre). So ties are identified rather
// than counted, and at most one pixel over one step without a primary tie
// (a tie met by a reflected, refracted or shadow ray) is allowed per image;
// over this matrix none was measured.
TEST_P(RenderMatrix, FiniteAndTheAcceleratorsAgree) {
    const auto& [path, accel] = GetParam();
    osg::Node* root = loaded(path);
    const RenderSettings base = tiny(accel);
    PreparedScene ps = prepareSceneGraph(root, path, base);
    RenderSettings embreeBase = base;
    embreeBase.accel = AccelKind::Embree;
    std::unique_ptr<PreparedScene> eps;
    if (accel != AccelKind::Embree) eps = std::make_unique<PreparedScene>(prepareSceneGraph(root, path, embreeBase));
    ThreadPool pool(base.threads);

    for (int combination = 0; combination < 8; ++combination) {
        const FlagSet flags = FlagSet::combination(combination);
        SCOPED_TRACE(flags.name());
        RenderSettings s = base;
        flags.apply(s);
        RenderOutcome r = renderPrepared(ps, s, pool);
        ASSERT_TRUE(r.completed);
        ASSERT_EQ(r.image.width, kWidth);
        ASSERT_EQ(r.image.height, kHeight);
        EXPECT_EQ(r.rays.primary, uint64_t(kWidth * kHeight * s.spp));
        int nonFinite = 0, negative = 0, background = 0;
        for (const Vec3& p : r.image.pixels) {
            for (int c = 0; c < 3; ++c) {
                nonFinite += std::isfinite(p[c]) ? 0 : 1;
                negative += p[c] < 0.f ? 1 : 0;
            }
            background += p == ps.scene.background ? 1 : 0;
        }
        EXPECT_EQ(nonFinite, 0);
        EXPECT_EQ(negative, 0);
        EXPECT_LT(background, kWidth * kHeight) << "nothing of the scene in view";
        if (!eps) continue;

        RenderSettings es = s;
        es.accel = AccelKind::Embree;
        Image reference = renderPrepared(*eps, es, pool).image;
        const Tracer tracer(ps.scene, *ps.accel, s);
        int ties = 0, unexplained = 0, x = -1, y = -1;
        for (int py = 0; py < kHeight; ++py)
            for (int px = 0; px < kWidth; ++px) {
                if (!overOneStep(reference.at(px, py), r.image.at(px, py))) continue;
                if (primaryTie(tracer, *eps->accel, *ps.accel, s.spp, px, py)) {
                    ++ties;
                } else if (unexplained++ == 0) {
                    x = px;
                    y = py;
                }
            }
        EXPECT_LE(unexplained, 1) << toString(accel) << " differs from embree by more than one step in " << unexplained
                                  << " pixels without an edge tie, first at (" << x << ", " << y << ")";
        if (ties + unexplained > 0)
            std::printf("[   info   ] %s: %d pixel(s) over one step at edge ties, %d without, first at (%d, %d)\n",
                        flags.name().c_str(), ties, unexplained, x, y);
    }
    if (eps) {
        auto* osgAccel = dynamic_cast<const OsgAccelerator*>(ps.accel.get());
        ASSERT_NE(osgAccel, nullptr);
        EXPECT_EQ(osgAccel->unmappedHits(), 0u) << "OSG hits the primitive table could not place";
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, RenderMatrix,
                         ::testing::Combine(::testing::ValuesIn(bundledScenes()), ::testing::ValuesIn(kAccels)),
                         [](const ::testing::TestParamInfo<RenderCase>& i) {
                             return caseName(std::get<0>(i.param)) + "_" + toString(std::get<1>(i.param));
                         });

// ---- the verbs through the binary ---------------------------------------------

namespace {

/// The verbs run per scene and accelerator; `preset` (no scene) has its own
/// test below, and `gui` is the workbench, whose jobs run this matrix in
/// tests/gui/gui_jobs_matrix_test.cpp.
const std::vector<std::string> kSceneVerbs = {"render", "inspect",    "info",      "sweep",
                                              "bench",  "export-pov", "compare-gl"};

struct CliRun {
    int rc = -1;
    std::string out;     // stdout, then stderr (messages, warnings)
    std::string stdOut;  // stdout alone: what --json writes
};

CliRun run(const std::string& args) {
    CliRun r;
    std::string err;
    r.rc = test::runSpeculaSplit(args, &r.stdOut, &err);
    r.out = r.stdOut + err;
    return r;
}

std::string sizeFlags(AccelKind accel) {
    return std::string(" --width ") + std::to_string(kWidth) + " --height " + std::to_string(kHeight) +
           " --threads 1 --accel " + toString(accel);
}

json parseJson(const std::string& text, const std::string& what) {
    try {
        return json::parse(text);
    } catch (const std::exception& e) {
        ADD_FAILURE() << what << " is not JSON: " << e.what() << "\n" << text;
        return json();
    }
}

/// The render the verbs should reproduce: the same settings in-process.
Image inProcessRender(const std::string& path, const RenderSettings& s) {
    PreparedScene ps = prepareSceneFile(path, s);
    ThreadPool pool(s.threads);
    return renderPrepared(ps, s, pool).image;
}

/// One verb on one scene with one accelerator: exit 0 and well-formed output.
void checkVerb(const std::string& verb, const std::string& path, AccelKind accel) {
    test::TempDir dir;
    const std::string scene = test::shellQuote(path), flags = sizeFlags(accel);
    const std::string accelName = toString(accel);
    const RenderSettings s = tiny(accel);

    if (verb == "render") {
        const std::string img = dir.file("out.png"), timings = dir.file("t.json"), aov = dir.file("normal.png");
        CliRun r = run("render " + scene + flags + " --out " + test::shellQuote(img) + " --timings " +
                       test::shellQuote(timings));
        ASSERT_EQ(r.rc, 0) << r.out;
        Image written = readImage(img);
        ASSERT_EQ(written.width, kWidth);
        ASSERT_EQ(written.height, kHeight);
        EXPECT_TRUE(toRGB8(written) == toRGB8(inProcessRender(path, s))) << "the binary's image is not the engine's";
        json t = parseJson(test::readFileBytes(timings), timings);
        EXPECT_EQ(t["settings"]["accel"], accelName);
        EXPECT_EQ(t["width"], kWidth);
        EXPECT_EQ(t["rays"]["primary"], kWidth * kHeight);
        EXPECT_GE(t["stages_s"]["render"].get<double>(), 0.0);
        CliRun a = run("render " + scene + flags + " --aov normal --out " + test::shellQuote(aov));
        ASSERT_EQ(a.rc, 0) << a.out;
        Image n = readImage(aov);
        EXPECT_EQ(n.width, kWidth);
        EXPECT_EQ(n.height, kHeight);
    } else if (verb == "inspect") {
        const int px = kWidth / 2, py = kHeight / 2;
        CliRun r =
            run("inspect " + scene + flags + " --pixel " + std::to_string(px) + "," + std::to_string(py) + " --json");
        ASSERT_EQ(r.rc, 0) << r.out;
        json j = parseJson(r.stdOut, "inspect --json");
        EXPECT_EQ(j["settings"]["accel"], accelName);
        EXPECT_EQ(j["pixel"], json::array({px, py}));
        EXPECT_EQ(j["rays"]["primary"], 1);
        // The inspector traces the pixel as the render does; Embree's packet
        // kernel (the render's) and single-ray kernel may differ in the last bit.
        Image img = inProcessRender(path, s);
        for (int c = 0; c < 3; ++c)
            EXPECT_LE(std::abs(j["color8"][c].get<int>() - test::byteOf(img.at(px, py)[c])), 1) << "channel " << c;
    } else if (verb == "info") {
        CliRun r = run("info " + scene + flags + " --json");
        ASSERT_EQ(r.rc, 0) << r.out;
        json j = parseJson(r.stdOut, "info --json");
        std::vector<std::string> warnings;
        RenderScene rs = extractScene(loaded(path), path, extractOptionsFor(s), warnings);
        EXPECT_EQ(j["scene"], path);
        EXPECT_EQ(j["counts"]["triangles"], rs.triangles.size());
        EXPECT_EQ(j["counts"]["lights"], rs.lights.size());
        EXPECT_EQ(j["counts"]["drawables"], rs.drawables.size());
    } else if (verb == "sweep") {
        const std::string out = dir.file("sweep.json");
        CliRun r = run("sweep " + scene + flags + " --vary spp=1,4 --repeat 1 --out " + test::shellQuote(out));
        ASSERT_EQ(r.rc, 0) << r.out;
        json j = parseJson(test::readFileBytes(out), out);
        ASSERT_EQ(j["rows"].size(), 2u);
        for (const json& row : j["rows"]) {
            EXPECT_EQ(row["settings"]["accel"], accelName);
            EXPECT_TRUE(row["rmse"].is_number()) << row.dump();
            EXPECT_GT(row["rays"].get<double>(), 0.0);
        }
        // 4 samples are nearer the 16-sample reference than 1.
        EXPECT_LE(j["rows"][1]["rmse"].get<double>(), j["rows"][0]["rmse"].get<double>() + 1e-9);
    } else if (verb == "bench") {
        const std::string out = dir.file("bench.json");
        CliRun r = run("bench " + scene + flags + " --repeat 1 --quiet --out " + test::shellQuote(out));
        ASSERT_EQ(r.rc, 0) << r.out;
        json j = parseJson(test::readFileBytes(out), out);
        ASSERT_EQ(j["rows"].size(), 1u) << j.dump(1);
        const json& row = j["rows"][0];
        EXPECT_EQ(row["settings"]["accel"], accelName);
        EXPECT_EQ(row["settings"]["width"], kWidth);
        EXPECT_EQ(row["runs"], 1);
        EXPECT_EQ(row["rays"]["primary"], kWidth * kHeight);
        EXPECT_EQ(row["traced_fraction"], 1.0);
    } else if (verb == "export-pov") {
        const std::string out = dir.file("scene.pov");
        CliRun r = run("export-pov " + scene + flags + " --out " + test::shellQuote(out));
        ASSERT_EQ(r.rc, 0) << r.out;
        const std::string pov = test::readFileBytes(out);
        EXPECT_NE(pov.find("camera"), std::string::npos);
        EXPECT_NE(pov.find("light_source"), std::string::npos);
        EXPECT_EQ(std::count(pov.begin(), pov.end(), '{'), std::count(pov.begin(), pov.end(), '}'))
            << "unbalanced braces";
        EXPECT_NE(pov.find(" +W" + std::to_string(kWidth) + " +H" + std::to_string(kHeight)), std::string::npos)
            << "the render line does not carry the size";
        EXPECT_NE(pov.find("max_trace_level " + std::to_string(s.depth + 1)), std::string::npos);
    } else if (verb == "compare-gl") {
        // No GL under the sanitizer suite's leak checker (tests/gl_compare_test.cpp says why).
        if (std::getenv("SPECULA_NO_GL")) return;
        if (!SPECULA_TEST_HAVE_GUI) return;  // a build without GL says so (tests/gl_compare_test.cpp)
        const std::string prefix = dir.file("cmp");
        CliRun r = run("compare-gl " + scene + flags + " --json --out " + test::shellQuote(prefix));
        ASSERT_EQ(r.rc, 0) << r.out;
        json j = parseJson(r.stdOut, "compare-gl --json");
        EXPECT_EQ(j["width"], kWidth);
        EXPECT_EQ(j["height"], kHeight);
        const double mismatch = j["coverage_mismatch"].get<double>();
        EXPECT_TRUE(mismatch >= 0 && mismatch <= 1) << j.dump();
        EXPECT_LE(j["direct_pixels"].get<double>(), j["both_covered_pixels"].get<double>());
        EXPECT_GT(j["both_covered_pixels"].get<double>(), 0) << j.dump();
        for (const char* suffix : {"-gl.png", "-traced.png", "-diff.png"}) {
            Image img = readImage(prefix + suffix);
            EXPECT_EQ(img.width, kWidth) << suffix;
            EXPECT_EQ(img.height, kHeight) << suffix;
        }
        // compare-gl filters textures trilinearly unless told otherwise, as GL does.
        RenderSettings trilinear = s;
        trilinear.mip = MipMode::Trilinear;
        EXPECT_TRUE(toRGB8(readImage(prefix + "-traced.png")) == toRGB8(inProcessRender(path, trilinear)))
            << "the traced image is not the engine's";
    } else {
        FAIL() << "no case for verb " << verb;
    }
}

using VerbCase = std::tuple<std::string, AccelKind>;
class VerbMatrix : public ::testing::TestWithParam<VerbCase> {};

}  // namespace

// A case per scene and accelerator, the verbs inside it (a failure names
// its verb): a case's process start costs as much as a verb's run.
TEST_P(VerbMatrix, EveryVerbExitsZeroWithWellFormedOutput) {
    const auto& [path, accel] = GetParam();
    for (const std::string& verb : kSceneVerbs) {
        SCOPED_TRACE("specula " + verb);
        checkVerb(verb, path, accel);
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, VerbMatrix,
                         ::testing::Combine(::testing::ValuesIn(bundledScenes()), ::testing::ValuesIn(kAccels)),
                         [](const ::testing::TestParamInfo<VerbCase>& i) {
                             return caseName(std::get<0>(i.param)) + "_" + toString(std::get<1>(i.param));
                         });

namespace {
class PresetMatrix : public ::testing::TestWithParam<AccelKind> {};
}  // namespace

// `preset save` with the accelerator, `preset show` of the file, and a render from it.
TEST_P(PresetMatrix, SavedShownAndRenderedFrom) {
    const std::string accelName = toString(GetParam());
    test::TempDir dir;
    const std::string preset = dir.file("p.json"), img = dir.file("out.png"), timings = dir.file("t.json");
    CliRun save = run("preset save matrix" + sizeFlags(GetParam()) + " --spp 4 --out " + test::shellQuote(preset));
    ASSERT_EQ(save.rc, 0) << save.out;
    EXPECT_EQ(parseJson(test::readFileBytes(preset), preset)["accel"], accelName);
    CliRun show = run("preset show " + test::shellQuote(preset));
    ASSERT_EQ(show.rc, 0) << show.out;
    json shown = parseJson(show.stdOut, "preset show");
    EXPECT_EQ(shown["accel"], accelName);
    EXPECT_EQ(shown["spp"], 4);
    CliRun render =
        run("render " + test::shellQuote(test::sourcePath("scenes/mirror-lights.osgt")) + " --preset " +
            test::shellQuote(preset) + " --out " + test::shellQuote(img) + " --timings " + test::shellQuote(timings));
    ASSERT_EQ(render.rc, 0) << render.out;
    json t = parseJson(test::readFileBytes(timings), timings);
    EXPECT_EQ(t["settings"]["accel"], accelName);
    EXPECT_EQ(t["settings"]["spp"], 4);
    EXPECT_EQ(readImage(img).width, kWidth);
}

INSTANTIATE_TEST_SUITE_P(Accels, PresetMatrix, ::testing::ValuesIn(kAccels),
                         [](const ::testing::TestParamInfo<AccelKind>& i) { return std::string(toString(i.param)); });

namespace {
class MergeMatrix : public ::testing::TestWithParam<AccelKind> {};
}  // namespace

// `sweep --shard I/2` twice with the accelerator and `merge` of the parts:
// exit 0, every row once, and the rows' errors those of the unsharded sweep.
TEST_P(MergeMatrix, ShardsMergeIntoTheWholeSweep) {
    const std::string accelName = toString(GetParam());
    test::TempDir dir;
    const std::string scene = test::shellQuote(test::sourcePath("scenes/mirror-lights.osgt"));
    const std::string sweep = scene + sizeFlags(GetParam()) + " --vary spp=1,4 --vary depth=1,2 --repeat 1";
    const std::string whole = dir.file("whole.json"), merged = dir.file("merged.json"), md = dir.file("merged.md");
    ASSERT_EQ(run("sweep " + sweep + " --out " + test::shellQuote(whole)).rc, 0);
    std::string parts;
    for (int i = 0; i < 2; ++i) {
        const std::string part = dir.file("part-" + std::to_string(i) + ".json");
        CliRun r = run("sweep " + sweep + " --shard " + std::to_string(i) + "/2 --out " + test::shellQuote(part));
        ASSERT_EQ(r.rc, 0) << r.out;
        parts += " " + test::shellQuote(part);
    }
    CliRun m = run("merge" + parts + " --out " + test::shellQuote(merged));
    ASSERT_EQ(m.rc, 0) << m.out;
    ASSERT_EQ(run("merge" + parts + " --out " + test::shellQuote(md)).rc, 0);
    EXPECT_NE(test::readFileBytes(md).find("| "), std::string::npos) << "the merged Markdown has no table";
    json a = parseJson(test::readFileBytes(whole), whole), b = parseJson(test::readFileBytes(merged), merged);
    ASSERT_EQ(a["rows"].size(), 4u);
    ASSERT_EQ(b["rows"].size(), a["rows"].size());
    for (size_t i = 0; i < a["rows"].size(); ++i) {
        EXPECT_EQ(b["rows"][i]["settings"], a["rows"][i]["settings"]) << "row " << i;
        EXPECT_EQ(b["rows"][i]["settings"]["accel"], accelName);
        EXPECT_EQ(b["rows"][i]["rmse"], a["rows"][i]["rmse"]) << "row " << i;
    }
}

// Bench parts go through the same checks as a sweep's: a repeated or missing
// shard is refused, naming the file and the shard.
TEST(MergeParts, BenchShardsRepeatedOrMissingAreRefused) {
    test::TempDir dir;
    const std::string scene = test::shellQuote(test::sourcePath("scenes/mirror-lights.osgt"));
    const std::string part0 = dir.file("part-0.json"), part1 = dir.file("part-1.json"), out = dir.file("t.md");
    for (const auto& [i, part] : {std::pair{0, part0}, std::pair{1, part1}}) {
        CliRun r = run("bench " + scene + sizeFlags(AccelKind::Embree) + " --threads 1,2 --repeat 1 --quiet --shard " +
                       std::to_string(i) + "/2 --out " + test::shellQuote(part));
        ASSERT_EQ(r.rc, 0) << r.out;
    }
    ASSERT_EQ(
        run("merge " + test::shellQuote(part0) + " " + test::shellQuote(part1) + " --out " + test::shellQuote(out)).rc,
        0);
    CliRun twice = run("merge " + test::shellQuote(part0) + " " + test::shellQuote(part0) + " --out " +
                       test::shellQuote(dir.file("twice.md")));
    EXPECT_EQ(twice.rc, 1) << twice.out;
    EXPECT_NE(twice.out.find("repeats shard 0"), std::string::npos) << twice.out;
    CliRun missing = run("merge " + test::shellQuote(part0) + " --out " + test::shellQuote(dir.file("missing.md")));
    EXPECT_EQ(missing.rc, 1) << missing.out;
    EXPECT_NE(missing.out.find("shard 1 of 2 is missing"), std::string::npos) << missing.out;
    EXPECT_FALSE(std::filesystem::exists(dir.file("missing.md"))) << "a refused merge wrote its table";
}

INSTANTIATE_TEST_SUITE_P(Accels, MergeMatrix, ::testing::ValuesIn(kAccels),
                         [](const ::testing::TestParamInfo<AccelKind>& i) { return std::string(toString(i.param)); });

// The matrix covers every verb `specula help` lists: a new verb fails here
// until it has a case above.
TEST(VerbMatrixCoverage, EveryVerbOfTheHelpHasACase) {
    CliRun r = run("--help");
    ASSERT_EQ(r.rc, 0) << r.out;
    std::set<std::string> listed;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
        // The usage lines: indented, starting with "specula VERB".
        const size_t start = line.find_first_not_of(' ');
        if (start == 0 || start == std::string::npos || line.compare(start, 8, "specula ") != 0) continue;
        std::istringstream words(line.substr(start));
        std::string first, verb;
        if (words >> first >> verb && first == "specula" && verb.rfind("--", 0) != 0) listed.insert(verb);
    }
    if (r.out.find("\n  help ") != std::string::npos) listed.insert("help");  // the verb list's own entry
    std::set<std::string> covered(kSceneVerbs.begin(), kSceneVerbs.end());
    covered.insert({"preset", "merge", "help", "gui"});  // PresetMatrix, MergeMatrix, this test, tests/gui
    EXPECT_EQ(listed, covered);
}
