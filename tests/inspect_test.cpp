// The pixel inspector: its colour is the render's, its terms add
// up to its colour, mirror chains stop at the depth limit, and shadow rays
// name what blocks them.
#include "core/inspect/inspect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <osgDB/Registry>

#include "core/base/error.h"
#include "core/render/renderer.h"
#include "core/scene/loader.h"
#include "core/scene/scene_graph_map.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

/// scenes/*.osgt, plus the shared real models when present.
std::vector<std::string> sceneFiles() {
    std::vector<std::string> files;
    for (const auto& dir : {fs::path(SPECULA_SOURCE_DIR) / "scenes", fs::path(SPECULA_MODELS_DIR)}) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        std::vector<std::string> here;
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".osgt") here.push_back(e.path().string());
        std::sort(here.begin(), here.end());
        files.insert(files.end(), here.begin(), here.end());
    }
    return files;
}

/// The models' images resolve through OSG_FILE_PATH set to the models folder.
void useModelsFilePath() {
    static bool done = false;
    if (done) return;
    done = true;
    std::string dir = fs::path(SPECULA_MODELS_DIR).lexically_normal().string();
    setenv("OSG_FILE_PATH", dir.c_str(), 1);
    osgDB::Registry::instance()->getDataFilePathList().push_back(dir);
}

RenderSettings smallSettings(int w, int h) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.threads = 2;
    return s;
}

Vec4 clamp4(Vec4 c) {
    auto f = [](float v) { return std::min(1.f, std::max(0.f, v)); };
    return {f(c.x), f(c.y), f(c.z), f(c.w)};
}

/// The GL 2.1 texture-environment table (glTexEnv, tables 3.22 and 3.23),
/// written out here independently of the tracer's implementation. Texels
/// are in GL's source-colour form (core/texture/texture.h): L and I in x, A in w.
Vec4 glTexEnv(TexEnvMode mode, BaseFormat base, Vec4 cf, Vec4 ct, Vec4 cc) {
    const Vec3 f = cf.xyz(), c = cc.xyz();
    const float af = cf.w, at = ct.w;
    const Vec3 t =
        (base == BaseFormat::Luminance || base == BaseFormat::LuminanceAlpha || base == BaseFormat::Intensity)
            ? Vec3(ct.x)
            : ct.xyz();
    auto out = [](Vec3 col, float a) { return Vec4(col, a); };
    switch (base) {
        case BaseFormat::Alpha:
            return out(f, mode == TexEnvMode::Replace ? at : (mode == TexEnvMode::Decal ? af : af * at));
        case BaseFormat::Luminance:
        case BaseFormat::RGB:
            switch (mode) {
                case TexEnvMode::Replace:
                    return out(t, af);
                case TexEnvMode::Modulate:
                    return out(f * t, af);
                case TexEnvMode::Decal:
                    return out(base == BaseFormat::RGB ? t : f, af);
                case TexEnvMode::Blend:
                    return out(f * (Vec3(1.f) - t) + c * t, af);
                case TexEnvMode::Add:
                    return out(clamp01(f + t), af);
            }
            break;
        case BaseFormat::LuminanceAlpha:
        case BaseFormat::RGBA:
            switch (mode) {
                case TexEnvMode::Replace:
                    return out(t, at);
                case TexEnvMode::Modulate:
                    return out(f * t, af * at);
                case TexEnvMode::Decal:
                    return out(base == BaseFormat::RGBA ? f * (1.f - at) + t * at : f, af);
                case TexEnvMode::Blend:
                    return out(f * (Vec3(1.f) - t) + c * t, af * at);
                case TexEnvMode::Add:
                    return out(clamp01(f + t), af * at);
            }
            break;
        case BaseFormat::Intensity:
            switch (mode) {
                case TexEnvMode::Replace:
                    return out(t, t.x);
                case TexEnvMode::Modulate:
                    return out(f * t, af * t.x);
                case TexEnvMode::Decal:
                    return cf;
                case TexEnvMode::Blend:
                    return out(f * (Vec3(1.f) - t) + c * t, af * (1.f - t.x) + cc.w * t.x);
                case TexEnvMode::Add:
                    return out(clamp01(f + t), std::min(af + t.x, 1.f));
            }
            break;
    }
    return cf;
}

void expectNear3(Vec3 got, Vec3 want, float tol, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, tol) << what;
    EXPECT_NEAR(got.y, want.y, tol) << what;
    EXPECT_NEAR(got.z, want.z, tol) << what;
}

/// Checks that one node's recorded terms add up to its colour, recursively:
/// emission + global ambient + sum of light terms, clamped, textured per the
/// TexEnv, plus the sum of child weight x child colour.
void checkTerms(const RayTree& tree, const RayNode& n, size_t lightCount, const std::string& where) {
    if (!n.hit) {
        EXPECT_EQ(n.color, tree.background) << where << ": a miss returns the background";
        EXPECT_TRUE(n.children.empty() && n.lights.empty() && !n.local) << where;
        return;
    }
    ASSERT_TRUE(n.local.has_value()) << where << ": a hit without local terms";
    const LocalTerms& t = *n.local;
    const Material& m = n.hit->material;
    Vec3 spec(0.f);
    if (m.lighting) {
        Vec4 sum = t.emission + t.globalAmbient;
        for (const LightRecord& l : n.lights) {
            const LightTerm& lt = l.term;
            if (!lt.enabled || lt.shadow == LightTerm::Shadow::Blocked) {
                EXPECT_EQ(lt.diffuse.xyz(), Vec3(0.f)) << where << ": light " << lt.light << " adds diffuse";
                EXPECT_EQ(lt.specular.xyz(), Vec3(0.f)) << where << ": light " << lt.light << " adds specular";
            }
            if (!lt.enabled) {
                EXPECT_EQ(lt.ambient.xyz(), Vec3(0.f)) << where;
            }
            sum = sum + lt.ambient + lt.diffuse;
            spec += lt.specular.xyz();
        }
        Vec3 lit = m.separateSpecular ? clamp01(sum.xyz()) : clamp01(sum.xyz() + spec);
        expectNear3(t.lit.xyz(), lit, 2e-6f, where + ": lit = clamp(emission + global ambient + light terms)");
    } else {
        expectNear3(t.lit.xyz(), clamp01(n.hit->vertexColor.xyz()), 2e-6f, where + ": unlit colour");
        EXPECT_EQ(n.lights.size(), 0u) << where << ": an unlit surface reports no lights";
    }
    if (m.lighting) {
        EXPECT_EQ(n.lights.size(), lightCount) << where << ": one entry per scene light";
    }
    Vec3 local = t.lit.xyz();
    EXPECT_EQ(t.textured, m.texture >= 0 || m.unitCount > 0) << where;
    if (t.textured && !m.unitCount)
        local = clamp4(glTexEnv(m.texEnv, n.hit->textureBase, t.lit, t.texel, m.texEnvColor)).xyz();
    // Several units, texgen or combiners (tex_units_test.cpp checks their arithmetic): the result as recorded.
    if (m.unitCount) local = t.result;
    if (m.separateSpecular) local = clamp01(local + spec);
    expectNear3(t.result, local, 2e-6f, where + ": local result = textured lit colour");
    Vec3 total = t.result;
    for (int c : n.children) {
        const RayNode& child = tree.nodes[size_t(c)];
        EXPECT_EQ(child.parent, n.id);
        checkTerms(tree, child, lightCount, where + "/" + toString(child.kind));
        if (child.kind == RayKind::Transparent) {  // a pass behind a blended surface spends no depth
            EXPECT_EQ(child.depthLeft, n.depthLeft) << where;
            continue;
        }
        EXPECT_EQ(child.depthLeft, n.depthLeft - 1) << where;
        total += child.weight * child.color;
    }
    // Fog and blending (tests/fragment_state_test.cpp) follow the sum.
    if (m.blend.enabled || m.fog.enabled) return;
    expectNear3(n.color, total, 1e-5f, where + ": colour = local + weighted children");
}

const LightRecord* findBlocked(const RayNode& n) {
    for (const LightRecord& l : n.lights)
        if (l.term.shadow == LightTerm::Shadow::Blocked && l.diagnosis.blocker &&
            l.diagnosis.blocker->object.drawable != n.hit->object.drawable)
            return &l;
    return nullptr;
}

class InspectScene : public ::testing::TestWithParam<std::string> {};

// Every pixel of a small render of `path` with `s`: the inspector's colour is the render's
// (same bytes; in fact the same floats) and its terms add up to it. Returns how many light
// terms came through tinted glass (a transmission strictly between 0 and 1).
int checkEveryPixel(const std::string& path, const RenderSettings& s) {
    PreparedScene ps = prepareSceneFile(path, s);
    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    std::vector<uint8_t> bytes = toRGB8(r.image);
    int hits = 0, tinted = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
            const std::string where = path + " pixel " + std::to_string(x) + "," + std::to_string(y);
            size_t k = (size_t(y) * size_t(s.width) + size_t(x)) * 3;
            EXPECT_EQ(int(toByte(tree.color.x)), int(bytes[k + 0])) << where;
            EXPECT_EQ(int(toByte(tree.color.y)), int(bytes[k + 1])) << where;
            EXPECT_EQ(int(toByte(tree.color.z)), int(bytes[k + 2])) << where;
            EXPECT_EQ(tree.color, r.image.at(x, y)) << where << ": same code path, same floats";
            EXPECT_EQ(tree.roots.size(), size_t(s.spp));
            Vec3 sum(0.f);
            for (int root : tree.roots) {
                const RayNode& n = tree.nodes[size_t(root)];
                sum += n.weight * n.color;
                checkTerms(tree, n, ps.scene.lights.size(), where);
                hits += n.hit.has_value();
            }
            for (const RayNode& n : tree.nodes)
                for (const LightRecord& l : n.lights) {
                    const float t = maxComponent(l.term.transmission);
                    tinted += l.term.shadow == LightTerm::Shadow::Lit && t > 0.f && t < 1.f;
                }
            expectNear3(tree.color, sum, 1e-5f, where + ": pixel = weighted samples");
            if (::testing::Test::HasFailure()) return tinted;
        }
    EXPECT_GT(hits, 0) << "no pixel of " << path << " hit anything: the test would prove nothing";
    return tinted;
}

}  // namespace

TEST_P(InspectScene, ColourEqualsRenderAndTermsAddUp) {
    useModelsFilePath();
    if (!test::traceable(loadSceneFile(GetParam()).get(), GetParam()))
        GTEST_SKIP() << GetParam() << " holds no triangles to trace (the refusal names it)";
    checkEveryPixel(GetParam(), smallSettings(40, 24));
}

// The same with shadow rays through glass tinted: the light terms carry the tint (their
// transmission), and they still add up to the colour.
TEST(Inspect, TintedGlassShadowTermsAddUp) {
    RenderSettings s = smallSettings(40, 24);
    s.glassShadows = GlassShadows::Tinted;
    s.depth = 3;
    for (const char* scene : {"scenes/glass.osgt", "scenes/cornell-box.osgt"}) {
        const int tinted = checkEveryPixel(test::sourcePath(scene), s);
        EXPECT_GT(tinted, 0) << scene << ": no light term came through glass, the test would prove nothing";
    }
}

// The suite above is instantiated from whatever scene files exist; this says
// when the shared models are not among them (a failure in CI).
TEST(InspectSceneSet, IncludesTheSharedModels) {
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(),
                            "no shared models at " SPECULA_MODELS_DIR ": InspectScene covers only scenes/*.osgt");
    size_t models = 0;
    for (const std::string& f : sceneFiles())
        models += f.find(fs::path(SPECULA_MODELS_DIR).filename().string()) != std::string::npos;
    EXPECT_GT(models, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllScenes, InspectScene, ::testing::ValuesIn(sceneFiles()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             std::string n = fs::path(info.param).stem().string();
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

// On two-mirrors.osgt a pixel on one mirror reflects onto the other, and
// that onto the first, until the depth limit: the last node still hits a
// mirror but spawns nothing.
TEST(Inspect, MirrorChainStopsAtDepthLimit) {
    RenderSettings s = smallSettings(64, 40);
    s.depth = 3;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    bool found = false;
    for (int y = 0; y < s.height && !found; ++y)
        for (int x = 0; x < s.width && !found; ++x) {
            RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
            std::vector<const RayNode*> chain{&tree.root()};
            while (chain.back()->hit && chain.back()->hit->material.isMirror() && chain.back()->children.size() == 1) {
                const RayNode& child = tree.nodes[size_t(chain.back()->children[0])];
                if (child.kind != RayKind::Reflection || !child.hit || !child.hit->material.isMirror() ||
                    child.hit->object.drawable == chain.back()->hit->object.drawable)
                    break;
                chain.push_back(&child);
            }
            if (chain.size() != size_t(s.depth) + 1) continue;
            found = true;
            const RayNode& last = *chain.back();
            SCOPED_TRACE("pixel " + std::to_string(x) + "," + std::to_string(y));
            EXPECT_EQ(last.depthLeft, 0);
            EXPECT_TRUE(last.hit->material.isMirror()) << "the last ray hits a mirror ...";
            EXPECT_TRUE(last.children.empty()) << "... and goes no further";
            EXPECT_EQ(tree.counts.reflection, uint64_t(s.depth));
            EXPECT_EQ(tree.generations(), s.depth);
            for (size_t i = 1; i < chain.size(); ++i) {
                EXPECT_NE(chain[i]->hit->object.path, chain[i - 1]->hit->object.path) << "alternates mirrors";
                EXPECT_EQ(chain[i]->weight, chain[i - 1]->hit->material.reflective);
            }
            nlohmann::json j = nlohmann::json::parse(rayTreeJson(tree).dump());
            const nlohmann::json* node = &j["ray"];
            for (int i = 0; i < s.depth; ++i) {
                ASSERT_EQ((*node)["children"].size(), 1u);
                node = &(*node)["children"][0];
                EXPECT_EQ((*node)["kind"], "reflection");
                EXPECT_TRUE((*node)["hit"]["material"]["mirror"].get<bool>());
            }
            EXPECT_EQ((*node)["children"].size(), 0u);
            EXPECT_EQ((*node)["depth_left"], 0);
        }
    EXPECT_TRUE(found) << "no pixel of two-mirrors.osgt reflects between the mirrors " << s.depth << " times";
}

// A shadowed pixel names its blocker; with castShadow 0 on that node the
// same pixel is lit there and the tree says the shadow ray passed through it.
TEST(Inspect, ShadowNamesBlockerAndCastShadowZeroPassesThrough) {
    RenderSettings s = smallSettings(64, 40);
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    struct Candidate {
        int x, y, light;
    };
    std::map<uint32_t, std::vector<Candidate>> byBlocker;
    bool sawPassThrough = false;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
            const RayNode& n = tree.root();
            if (!n.hit) continue;
            for (const LightRecord& l : n.lights) {
                EXPECT_TRUE(l.term.shadow == LightTerm::Shadow::NotTraced || l.diagnosis.agreesWithTracer)
                    << "pixel " << x << "," << y << " light " << l.term.light;
                for (const auto& c : l.diagnosis.passedThrough) {
                    EXPECT_FALSE(ps.scene.materials[ps.scene.triangleMaterial[c.object.triangle]].castShadow);
                    sawPassThrough = true;
                }
            }
            if (const LightRecord* l = findBlocked(n))
                byBlocker[l->diagnosis.blocker->object.drawable].push_back({x, y, l->term.light});
        }
    EXPECT_TRUE(sawPassThrough) << "the bundled GlassPane (castShadow 0) should be passed through somewhere";
    ASSERT_FALSE(byBlocker.empty()) << "no shadowed pixel in mirror-lights.osgt";
    auto most = std::max_element(byBlocker.begin(), byBlocker.end(),
                                 [](const auto& a, const auto& b) { return a.second.size() < b.second.size(); });
    const uint32_t blocker = most->first;
    const std::string blockerPath = ps.scene.drawables[blocker].pathString();
    const Candidate first = most->second.front();
    {
        RayTree tree = inspectPixel(ps.scene, *ps.accel, s, first.x, first.y);
        EXPECT_NE(rayTreeText(tree).find("blocked by " + blockerPath), std::string::npos) << rayTreeText(tree);
    }

    ps.graph->drawables[blocker].drawable->addDescription("Photorealism: Material.castShadow 0");
    PreparedScene edited = prepareSceneGraph(ps.graph->root.get(), "mirror-lights (edited)", s);
    int nowLit = 0;
    for (const Candidate& c : most->second) {
        RayTree tree = inspectPixel(edited.scene, *edited.accel, s, c.x, c.y);
        const LightRecord& l = tree.root().lights[size_t(c.light)];
        SCOPED_TRACE("pixel " + std::to_string(c.x) + "," + std::to_string(c.y) + " light " + std::to_string(c.light));
        ASSERT_NE(l.term.shadow, LightTerm::Shadow::NotTraced);
        bool passed = std::any_of(l.diagnosis.passedThrough.begin(), l.diagnosis.passedThrough.end(),
                                  [&](const ShadowCrossing& x) { return x.object.path == blockerPath; });
        EXPECT_TRUE(passed) << "the shadow ray should say it passed through " << blockerPath;
        if (l.diagnosis.blocker) {
            EXPECT_NE(l.diagnosis.blocker->object.path, blockerPath);
        }
        if (l.term.shadow == LightTerm::Shadow::Lit) {
            ++nowLit;
            EXPECT_GT(maxComponent(l.term.diffuse.xyz()), 0.f);
        }
    }
    EXPECT_GT(nowLit, 0) << "no pixel shadowed by " << blockerPath << " is lit once it has castShadow 0";
    RayTree tree = inspectPixel(edited.scene, *edited.accel, s, first.x, first.y);
    EXPECT_NE(rayTreeText(tree).find("passed through " + blockerPath), std::string::npos) << rayTreeText(tree);
}

// With supersampling the tree holds one primary ray per sample, weighted
// 1/spp, and the pixel is still the render's.
// The diagnostic walk decides as the tracer's shadow query does on a scene with
// an alpha-tested cut-out and blended stacks: through the alpha test's filter,
// and under --shadow-through-alpha transmit through the blended surfaces, each
// listed with its alpha. It agrees with the tracer's verdict on every pixel.
TEST(Inspect, ShadowDiagnosisFollowsTheAlphaTestAndBlending) {
    for (AlphaShadows mode : {AlphaShadows::Opaque, AlphaShadows::Transmit}) {
        RenderSettings s = smallSettings(64, 40);
        s.alphaShadows = mode;
        PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/fragment-state.osgt"), s);
        int traced = 0, blendedCrossings = 0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
                for (const RayNode& n : tree.nodes)
                    for (const LightRecord& l : n.lights) {
                        if (l.term.shadow == LightTerm::Shadow::NotTraced) continue;
                        ++traced;
                        EXPECT_TRUE(l.diagnosis.agreesWithTracer)
                            << toString(mode) << ": pixel " << x << "," << y << " light " << l.term.light;
                        bool blended = false;
                        for (const auto& c : l.diagnosis.passedThrough) blended |= c.alpha >= 0.f;
                        blendedCrossings += blended;
                        if (mode == AlphaShadows::Opaque) EXPECT_FALSE(blended) << "pixel " << x << "," << y;
                        // A light the tracer let through partly names what dimmed it.
                        if (l.term.shadow == LightTerm::Shadow::Lit && maxComponent(l.term.transmission) < 1.f)
                            EXPECT_FALSE(l.diagnosis.passedThrough.empty()) << "pixel " << x << "," << y;
                    }
            }
        EXPECT_GT(traced, 1000) << toString(mode);
        if (mode == AlphaShadows::Transmit)
            EXPECT_GT(blendedCrossings, 0) << "no shadow ray crossed a blended surface: the test would prove nothing";
    }
}

TEST(Inspect, SupersampledPixelHasOneTreePerSample) {
    RenderSettings s = smallSettings(24, 16);
    s.spp = 4;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    ThreadPool pool(s.threads);
    Image img = renderPrepared(ps, s, pool).image;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            RayTree tree = inspectPixel(ps.scene, *ps.accel, s, x, y);
            ASSERT_EQ(tree.roots.size(), 4u);
            ASSERT_EQ(tree.color, img.at(x, y)) << x << "," << y;
            Vec3 sum(0.f);
            for (int r : tree.roots) {
                EXPECT_EQ(tree.nodes[size_t(r)].weight, Vec3(0.25f));
                sum += tree.nodes[size_t(r)].weight * tree.nodes[size_t(r)].color;
            }
            expectNear3(tree.color, sum, 1e-5f, "pixel = mean of its samples");
        }
    RayTree tree = inspectPixel(ps.scene, *ps.accel, s, 12, 8);
    EXPECT_EQ(rayTreeJson(tree)["samples"].size(), 4u);
}

TEST(Inspect, PixelOutsideImageIsAnError) {
    RenderSettings s = smallSettings(8, 6);
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/two-mirrors.osgt"), s);
    EXPECT_THROW(inspectPixel(ps.scene, *ps.accel, s, 8, 0), Error);
    EXPECT_THROW(inspectPixel(ps.scene, *ps.accel, s, 0, -1), Error);
}

namespace {

void expectRayNode(const nlohmann::json& n, const std::string& where) {
    for (const char* key : {"kind", "origin", "direction", "hit", "lights", "children"})
        ASSERT_TRUE(n.contains(key)) << where << " lacks '" << key << "'";
    EXPECT_EQ(n["origin"].size(), 3u) << where;
    EXPECT_EQ(n["direction"].size(), 3u) << where;
    EXPECT_TRUE(n["hit"].is_null() || n["hit"].is_object()) << where;
    for (const auto& l : n["lights"]) {
        ASSERT_TRUE(l.contains("shadow")) << where;
        const auto& ray = l["shadow"]["ray"];
        if (!ray.is_null()) {
            EXPECT_EQ(ray["kind"], "shadow") << where;
            expectRayNode(ray, where + "/shadow");
        }
        for (const char* key : {"ambient", "diffuse", "specular", "attenuation", "spot"})
            EXPECT_TRUE(l.contains(key)) << where << " light lacks '" << key << "'";
    }
    for (const auto& c : n["children"]) expectRayNode(c, where + "/" + c["kind"].get<std::string>());
}

}  // namespace

TEST(InspectCli, JsonHasTheContractFields) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    RenderSettings s = smallSettings(48, 30);
    PreparedScene ps = prepareSceneFile(scene, s);
    ThreadPool pool(2);
    Image img = renderPrepared(ps, s, pool).image;
    // A pixel on a mirror, so the JSON has a child ray and a hit.
    int x = -1, y = -1;
    for (int py = 0; py < s.height && x < 0; ++py)
        for (int px = 0; px < s.width && x < 0; ++px)
            if (!inspectPixel(ps.scene, *ps.accel, s, px, py).root().children.empty()) {
                x = px;
                y = py;
            }
    ASSERT_GE(x, 0) << "no mirror pixel in two-mirrors.osgt";
    {
        std::string out;
        std::string args = "inspect " + scene + " --pixel " + std::to_string(x) + "," + std::to_string(y) +
                           " --width 48 --height 30 --json";
        std::string err;
        ASSERT_EQ(test::runSpeculaSplit(args, &out, &err), 0) << out << err;
        nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
        ASSERT_FALSE(j.is_discarded()) << out;
        EXPECT_EQ(j["pixel"], nlohmann::json::array({x, y}));
        ASSERT_EQ(j["color"].size(), 3u);
        ASSERT_EQ(j["color8"].size(), 3u);
        Vec3 px = img.at(x, y);
        EXPECT_EQ(j["color8"], nlohmann::json::array({toByte(px.x), toByte(px.y), toByte(px.z)}))
            << "the rendered bytes";
        for (int c = 0; c < 3; ++c) EXPECT_EQ(j["color"][c].get<float>(), px[c]) << "the tracer's float, round-tripped";
        ASSERT_TRUE(j["ray"].is_object());
        EXPECT_EQ(j["ray"]["kind"], "primary");
        expectRayNode(j["ray"], "ray");
        ASSERT_TRUE(j["ray"]["hit"].is_object());
        EXPECT_EQ(j["ray"]["lights"].size(), ps.scene.lights.size());
        EXPECT_TRUE(j["ray"]["hit"]["node_path"].is_string());
        ASSERT_EQ(j["ray"]["children"].size(), 1u);
        EXPECT_EQ(j["ray"]["children"][0]["kind"], "reflection");
    }
    std::string text;
    const std::string pixel = std::to_string(x) + "," + std::to_string(y);
    ASSERT_EQ(test::runSpecula("inspect " + scene + " --pixel " + pixel + " --width 48 --height 30", &text), 0) << text;
    EXPECT_NE(text.find("pixel " + pixel), std::string::npos) << text;
    EXPECT_NE(text.find("reflection"), std::string::npos) << text;
}

TEST(InspectCli, BadPixelIsAClearError) {
    const std::string scene = test::sourcePath("scenes/two-mirrors.osgt");
    std::string out;
    EXPECT_EQ(test::runSpecula("inspect " + scene + " --pixel 48,2 --width 48 --height 30", &out), 1);
    EXPECT_NE(out.find("--pixel"), std::string::npos) << out;
    EXPECT_NE(out.find("outside"), std::string::npos) << out;
    EXPECT_EQ(test::runSpecula("inspect " + scene + " --pixel 7", &out), 1);
    EXPECT_NE(out.find("X,Y"), std::string::npos) << out;
    EXPECT_EQ(test::runSpecula("inspect " + scene, &out), 1);
    EXPECT_NE(out.find("--pixel"), std::string::npos) << out;
}
