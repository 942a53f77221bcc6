// Presets: bundled presets load, bad presets are refused with the
// key and the file named, flags override presets, `preset save` round-trips.
#include "core/render/preset.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/base/error.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
    fs::path dir = fs::temp_directory_path() / "specula_preset_test";
    fs::create_directories(dir);
    fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
}

std::string errorOf(const std::string& text) {
    std::string path = writeTemp("bad.json", text);
    RenderSettings s;
    try {
        loadPreset(path, s);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Preset, BundledPresetsLoadAndValidate) {
    for (const char* name : {"thesis-2013", "interactive", "balanced", "reference"}) {
        RenderSettings s;
        EXPECT_NO_THROW(loadPreset(test::sourcePath(std::string("presets/") + name + ".json"), s)) << name;
    }
    RenderSettings s;
    loadPreset(test::sourcePath("presets/thesis-2013.json"), s);
    EXPECT_EQ(s.accel, AccelKind::KdTree);
    EXPECT_EQ(s.depth, 2);
    EXPECT_EQ(s.mip, MipMode::Off);
    EXPECT_EQ(s.threads, 1);
    EXPECT_EQ(s.width, 510);
    EXPECT_EQ(s.height, 302);
}

TEST(Preset, LeavesUnsetKeysAlone) {
    RenderSettings s;
    s.depth = 7;
    loadPreset(writeTemp("partial.json", R"({"width": 100})"), s);
    EXPECT_EQ(s.width, 100);
    EXPECT_EQ(s.depth, 7);
}

TEST(Preset, RoundTripsEverySetting) {
    RenderSettings s;
    s.width = 123;
    s.height = 45;
    s.depth = 5;
    s.spp = 9;
    s.mip = MipMode::Aniso;
    s.specular = SpecularModel::Blinn;
    s.fresnel = FresnelModel::Schlick;
    s.glassShadows = GlassShadows::Tinted;
    s.headlight = false;
    s.camera.eye = Vec3(1, 2, 3);
    s.camera.fovyDeg = 45.f;
    s.instancing = InstancingMode::Off;
    s.lighting = LightingAt::Vertex;
    s.viewer = ViewerModel::Gl;
    s.texgen = TexgenAt::Vertex;
    RenderSettings t;
    applyPresetJson(presetJson(s), "mem", t);
    EXPECT_EQ(presetJson(t), presetJson(s));
    EXPECT_EQ(t.instancing, InstancingMode::Off);
    EXPECT_EQ(t.lighting, LightingAt::Vertex);
    EXPECT_EQ(t.viewer, ViewerModel::Gl);
    EXPECT_EQ(t.texgen, TexgenAt::Vertex);
}

TEST(Preset, BadPresetsNameKeyAndFile) {
    std::string e = errorOf(R"({"widht": 100})");
    EXPECT_NE(e.find("widht"), std::string::npos) << e;
    EXPECT_NE(e.find("bad.json"), std::string::npos) << e;
    EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

    e = errorOf(R"({"depth": "two"})");
    EXPECT_NE(e.find("'depth'"), std::string::npos) << e;
    EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;

    e = errorOf(R"({"lighting": "fragment"})");
    EXPECT_NE(e.find("lighting"), std::string::npos) << e;
    EXPECT_NE(e.find("is not one of pixel, vertex"), std::string::npos) << e;

    e = errorOf(R"({"depth": -1})");
    EXPECT_NE(e.find("'depth'"), std::string::npos) << e;
    EXPECT_NE(e.find("out of range"), std::string::npos) << e;

    e = errorOf(R"({"accel": "octree"})");
    EXPECT_NE(e.find("accel"), std::string::npos) << e;
    EXPECT_NE(e.find("octree"), std::string::npos) << e;

    e = errorOf(R"({"camera": {"eye": [1, 2]}})");
    EXPECT_NE(e.find("camera.eye"), std::string::npos) << e;

    e = errorOf(R"({"width": 100,)");
    EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
    EXPECT_NE(e.find("bad.json"), std::string::npos) << e;

    e = errorOf(R"([1, 2])");
    EXPECT_NE(e.find("JSON object"), std::string::npos) << e;

    RenderSettings s;
    EXPECT_THROW(loadPreset("no-such-preset-name", s), Error);
}

TEST(Preset, CliSaveShowAndFlagsOverride) {
    fs::path dir = fs::temp_directory_path() / "specula_preset_cli";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string file = (dir / "mine.json").string();
    std::string out;
    ASSERT_EQ(test::runSpecula("preset save mine --preset thesis-2013 --depth 5 --out " + file, &out), 0) << out;
    RenderSettings s;
    loadPreset(file, s);
    EXPECT_EQ(s.depth, 5);                  // the flag overrides the preset
    EXPECT_EQ(s.accel, AccelKind::KdTree);  // the rest comes from the preset
    EXPECT_EQ(s.threads, 1);
    // Saving by name goes to $SPECULA_PRESET_DIR and is then found by name.
    std::string env = "SPECULA_PRESET_DIR=" + dir.string() + " ";
    std::string cmd = std::string("env ") + env + SPECULA_BINARY;
    ASSERT_EQ(std::system((cmd + " preset save byname --width 77 >/dev/null").c_str()), 0);
    EXPECT_TRUE(fs::exists(dir / "byname.json"));
    ASSERT_EQ(std::system((cmd + " preset show byname >/dev/null").c_str()), 0);
    // A failed save leaves an existing file untouched.
    EXPECT_NE(test::runSpecula("preset save mine --depth -1 --out " + file, &out), 0);
    RenderSettings again;
    loadPreset(file, again);
    EXPECT_EQ(again.depth, 5);
    EXPECT_NE(test::runSpecula("preset show " + (dir / "missing.json").string(), &out), 0);
    EXPECT_NE(out.find("missing.json"), std::string::npos) << out;
}
