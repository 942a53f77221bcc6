// The workbench's session without a window: loading, edits and what they
// redo (the BVH is kept for light and material edits), camera moves,
// errors, saving, timing export.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <osg/LightSource>
#include <sstream>

#include "app/gui/scene_edits.h"
#include "core/scene/loader.h"
#include "tests/gui/gui_test_util.h"

namespace specula::gui {
namespace {

using test::drawableNamed;
using test::lightNumber;
using test::linkOf;

RenderSettings small() {
    return test::sized(120, 68);
}

const TimingRecord& lastFull(const AppState& app) {
    const TimingRecord* r = app.history.lastComplete();
    EXPECT_NE(r, nullptr);
    return *r;
}

TEST(GuiSession, LoadRendersTheSameImageAsTheEngine) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    const AppState& app = s.state();
    std::string why;
    Image ref = test::engineRender(loadSceneFile(test::defaultScene()).get(), test::defaultScene(), small());
    EXPECT_TRUE(test::sameImage(app.result, ref, &why)) << why;
    const TimingRecord& r = lastFull(app);
    EXPECT_FALSE(r.accelReused);
    EXPECT_GT(r.times.load, 0);
    EXPECT_GT(r.rays.primary, 0u);
    EXPECT_EQ(s.controller().buildCount(), 1u);
}

TEST(GuiSession, LightEditKeepsTheBvhAndMatchesAFreshRender) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    Image before = app.result;
    osg::Light* l = lightNumber(app, 1);
    ASSERT_NE(l, nullptr);
    l->setDiffuse({1.0f, 0.2f, 0.1f, 1});
    Commands cmd;
    cmd.sceneEdited(EditScope::Shading);
    s.execute(cmd);
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(s.controller().buildCount(), 1u) << "a light edit rebuilt the BVH";
    const TimingRecord& r = lastFull(app);
    EXPECT_TRUE(r.accelReused);
    EXPECT_EQ(r.times.build, 0.0);
    EXPECT_EQ(r.reason, "edit");
    EXPECT_GT(r.editToImage, 0.0);
    EXPECT_TRUE(app.doc->dirty);
    std::string why;
    EXPECT_FALSE(test::sameImage(app.result, before)) << "the edit changed nothing";
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, small()), &why))
        << why;
}

TEST(GuiSession, MaterialEditKeepsTheBvh) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableRecord* d = drawableNamed(app, "ShinySphere");
    ASSERT_NE(d, nullptr);
    osg::Material* m = effectiveMaterial(linkOf(app, d).nodePath).material;
    ASSERT_NE(m, nullptr);
    m->setDiffuse(osg::Material::FRONT_AND_BACK, {0.1f, 0.9f, 0.1f, 1});
    s.sceneEdited(EditScope::Shading);
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(s.controller().buildCount(), 1u);
    EXPECT_TRUE(lastFull(app).accelReused);
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, small()), &why))
        << why;
}

TEST(GuiSession, CastShadowEditRebuildsTheBvh) {
    // Embree keeps non-casting triangles in a geometry of their own: this
    // edit changes what the BVH is built from.
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableRecord* d = drawableNamed(app, "ShinySphere");
    ASSERT_NE(d, nullptr);
    setPhotorealismValue(*linkOf(app, d).drawable, "castShadow", "0");
    s.sceneEdited(EditScope::Shading);
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(s.controller().buildCount(), 2u);
    EXPECT_FALSE(lastFull(app).accelReused);
    d = drawableNamed(app, "ShinySphere");
    EXPECT_FALSE(app.scene->materials[d->material].castShadow);
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, small()), &why))
        << why;
}

TEST(GuiSession, CameraMoveRendersALowResolutionPassFirst) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    CameraDef c = app.scene->camera;
    c.eye = c.eye + Vec3(1.5f, 0.5f, 0.8f);
    s.setUserCamera(c);
    uint64_t job = s.lastJob();
    ASSERT_TRUE(s.waitForRender(60));
    std::vector<int> passes;
    for (const TimingRecord& r : app.history.records())
        if (r.job == job) passes.push_back(r.passScale);
    ASSERT_EQ(passes.size(), 2u);
    EXPECT_EQ(passes[0], RenderController::kLowResScale);
    EXPECT_EQ(passes[1], 1);
    EXPECT_EQ(s.controller().buildCount(), 1u) << "a camera move rebuilt the BVH";
    EXPECT_FALSE(app.doc->dirty) << "a camera move is not an edit of the scene";
    RenderSettings rs = small();
    rs.camera.eye = c.eye;
    rs.camera.center = c.center;
    rs.camera.up = c.up;
    rs.camera.fovyDeg = c.fovyDeg;
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, rs), &why)) << why;
    // Home: back to the scene's camera and the first image.
    s.resetCamera();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, small()), &why))
        << why;
}

TEST(GuiSession, LoadErrorsAreLoggedAndTheSceneStays) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const RenderScene* scene = app.scene.get();
    EXPECT_FALSE(s.loadScene("/nonexistent/dir/missing.osgt"));
    EXPECT_EQ(app.log.errorCount(), 1u);
    EXPECT_NE(app.log.lastError().find("missing.osgt"), std::string::npos) << app.log.lastError();
    EXPECT_EQ(app.scene.get(), scene);
    // A file that is not a scene.
    std::string dir = test::tempDir("badload");
    std::ofstream(dir + "/garbage.osgt") << "this is not an osgt file\n";
    EXPECT_FALSE(s.loadScene(dir + "/garbage.osgt"));
    EXPECT_EQ(app.log.errorCount(), 2u);
    EXPECT_EQ(app.scene.get(), scene);
    // And the workbench keeps working.
    s.restart();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.progress.state, RenderState::Done);
}

TEST(GuiSession, AcceleratorErrorsAreShownNotFatal) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    // A kind createAccelerator does not know: it throws specula::Error.
    app.edit.accel = static_cast<AccelKind>(99);
    s.update();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.progress.state, RenderState::Failed);
    EXPECT_NE(app.log.lastError().find("not available"), std::string::npos) << app.log.lastError();
    // Back to Embree: renders again, the same image as before.
    app.edit.accel = AccelKind::Embree;
    s.update();
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.progress.state, RenderState::Done);
}

TEST(GuiSession, OsgAcceleratorsWorkInTheWorkbench) {
    // kdtree and none trace the graph itself: rebuilt per render, stopped
    // before structural edits, and the saved file must not carry their kd-trees.
    RenderSettings rs;
    rs.width = 48;
    rs.height = 27;
    Session s(rs);
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    for (AccelKind kind : {AccelKind::KdTree, AccelKind::None}) {
        app.edit.accel = kind;
        s.update();
        ASSERT_TRUE(s.waitForRender(120));
        ASSERT_EQ(app.progress.state, RenderState::Done) << app.progress.error;
        RenderSettings k = rs;
        k.accel = kind;
        std::string why;
        EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, k), &why))
            << toString(kind) << ": " << why;
    }
    app.edit.accel = AccelKind::KdTree;
    s.update();
    Commands cmd;
    cmd.addLight();
    s.execute(cmd);  // waits for the kd-tree render to stop before the graph changes
    ASSERT_TRUE(s.waitForRender(120));
    EXPECT_EQ(app.progress.state, RenderState::Done);
    std::string dir = test::tempDir("osgaccel");
    ASSERT_TRUE(s.saveScene(dir + "/saved.osgt")) << app.log.lastError();
    {
        std::ifstream in(dir + "/saved.osgt");
        std::stringstream text;
        text << in.rdbuf();
        EXPECT_EQ(text.str().find("osg::KdTree"), std::string::npos) << "the accelerator's kd-trees were saved";
    }
    // The graph keeps them for the accelerator, which still renders.
    s.restart();
    ASSERT_TRUE(s.waitForRender(120));
    EXPECT_EQ(app.progress.state, RenderState::Done);
    Session t(rs);
    test::loadAndRender(t, dir + "/saved.osgt");
    EXPECT_EQ(t.state().scene->lights.size(), app.scene->lights.size());
}

TEST(GuiSession, SettingsEditsRestartOnlyWhenValidAndDifferent) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    uint64_t job = s.lastJob();
    s.update();
    EXPECT_EQ(s.lastJob(), job) << "no change, no restart";
    app.edit.width = -5;
    s.update();
    EXPECT_EQ(s.lastJob(), job);
    EXPECT_NE(app.settingsError.find("width"), std::string::npos) << app.settingsError;
    app.edit.width = 80;
    app.edit.depth = 0;
    s.update();
    EXPECT_NE(s.lastJob(), job);
    EXPECT_TRUE(app.settingsError.empty());
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(app.result.width, 80);
    EXPECT_EQ(s.controller().buildCount(), 1u) << "a settings change rebuilt the BVH";
    RenderSettings rs = small();
    rs.width = 80;
    rs.depth = 0;
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, rs), &why)) << why;
}

TEST(GuiSession, AddRemoveAndDisableLights) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    size_t n = app.scene->lights.size();
    Commands cmd;
    cmd.addLight();
    s.execute(cmd);
    ASSERT_EQ(app.scene->lights.size(), n + 1);
    std::vector<LightNode> lights = findLights(app.doc->root.get());
    osg::LightSource* added = lights.back().source.get();
    int num = added->getLight()->getLightNum();
    EXPECT_TRUE(lightEnabledAtRoot(app.doc->root.get(), num));
    bool someLit = false;
    for (const Material& m : app.scene->materials) someLit |= (m.lightMask >> num) & 1u;
    EXPECT_TRUE(someLit);

    setLightEnabledAtRoot(app.doc->root.get(), num, false);
    s.sceneEdited(EditScope::Shading);
    for (const Material& m : app.scene->materials) EXPECT_FALSE((m.lightMask >> num) & 1u);

    cmd.removeLight(added);
    s.execute(cmd);
    EXPECT_EQ(app.scene->lights.size(), n);
    EXPECT_FALSE(app.doc->root->getStateSet()->getModeList().count(GL_LIGHT0 + num));
    ASSERT_TRUE(s.waitForRender(60));
    EXPECT_EQ(s.controller().buildCount(), 1u);
    std::string why;
    EXPECT_TRUE(test::sameImage(app.result, test::engineRender(app.doc->root.get(), app.doc->path, small()), &why))
        << why;
}

TEST(GuiSession, PhotorealismKeysEditTheMirror) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    const DrawableRecord* d = drawableNamed(app, "ShinySphere");
    ASSERT_NE(d, nullptr);
    osg::ref_ptr<osg::Drawable> sphere = linkOf(app, d).drawable;
    EXPECT_FALSE(app.scene->materials[d->material].isMirror());
    setPhotorealismValue(*sphere, "reflectiveColor", "0.5 0.25 1");
    s.sceneEdited(EditScope::Shading);
    d = drawableNamed(app, "ShinySphere");
    const Material& m = app.scene->materials[d->material];
    EXPECT_TRUE(m.isMirror());
    EXPECT_EQ(m.reflective, Vec3(0.5f, 0.25f, 1.f));
    EXPECT_EQ(photorealismKey("Photorealism: Material.reflectiveColor 1 1 1"), "reflectiveColor");
    EXPECT_TRUE(removePhotorealismValue(*sphere, "reflectiveColor"));
    s.sceneEdited(EditScope::Shading);
    d = drawableNamed(app, "ShinySphere");
    EXPECT_FALSE(app.scene->materials[d->material].isMirror());
}

TEST(GuiSession, SaveWritesAnOsgtThatLoadsWithTheEdits) {
    // A copy of the bundled scene with its images, so the relative paths resolve.
    std::string dir = test::tempDir("save");
    std::filesystem::copy_file(test::defaultScene(), dir + "/scene.osgt");
    std::filesystem::copy(std::string(SPECULA_SOURCE_DIR) + "/scenes/images", dir + "/images");
    Session s(small());
    test::loadAndRender(s, dir + "/scene.osgt");
    AppState& app = s.state();
    lightNumber(app, 2)->setDiffuse({0.9f, 0.1f, 0.3f, 1});
    s.sceneEdited(EditScope::Shading);
    ASSERT_TRUE(app.doc->dirty);
    std::string path = dir + "/edited.osgt";
    ASSERT_TRUE(s.saveScene(path)) << app.log.lastError();
    EXPECT_FALSE(app.doc->dirty);
    EXPECT_EQ(app.doc->path, path);
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
    Session t(small());
    test::loadAndRender(t, path);
    osg::Light* l = lightNumber(t.state(), 2);
    ASSERT_NE(l, nullptr);
    EXPECT_EQ(l->getDiffuse(), osg::Vec4(0.9f, 0.1f, 0.3f, 1));
    ASSERT_TRUE(s.waitForRender(60));
    std::string why;
    EXPECT_TRUE(test::sameImage(t.state().result, app.result, &why)) << why;

    // Failures: not .osgt, a folder that does not exist. Nothing is written.
    std::string bad = test::tempDir("save-bad");
    EXPECT_FALSE(s.saveScene(bad + "/scene.obj"));
    EXPECT_NE(app.log.lastError().find(".osgt"), std::string::npos);
    EXPECT_FALSE(s.saveScene(bad + "/no/such/dir/scene.osgt"));
    EXPECT_TRUE(std::filesystem::is_empty(bad));
}

TEST(GuiSession, TimingsExportAsMarkdownCsvAndJson) {
    std::string dir = test::tempDir("export");
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    s.restart();
    ASSERT_TRUE(s.waitForRender(60));
    AppState& app = s.state();
    size_t n = app.history.records().size();
    ASSERT_GE(n, 2u);
    ASSERT_TRUE(s.exportTimings(dir + "/t.md"));
    ASSERT_TRUE(s.exportTimings(dir + "/t.csv"));
    ASSERT_TRUE(s.exportTimings(dir + "/t.json"));
    auto read = [](const std::string& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    auto lines = [](const std::string& t) { return size_t(std::count(t.begin(), t.end(), '\n')); };
    std::string md = read(dir + "/t.md"), csv = read(dir + "/t.csv");
    EXPECT_EQ(lines(md), n + 2);
    EXPECT_EQ(md.rfind("| job |", 0), 0u) << md;
    EXPECT_EQ(lines(csv), n + 1);
    EXPECT_EQ(csv.rfind("job,scene,reason,", 0), 0u) << csv;
    nlohmann::json j = nlohmann::json::parse(read(dir + "/t.json"), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    ASSERT_EQ(j["renders"].size(), n);
    const auto& first = j["renders"][0];
    EXPECT_EQ(first["width"], 120);
    EXPECT_TRUE(first["stages_s"].contains("build"));
    EXPECT_TRUE(first["rays"].contains("shadow"));
    EXPECT_EQ(first["bvh_reused"], false);
    EXPECT_EQ(j["renders"][1]["bvh_reused"], true);
    EXPECT_FALSE(s.exportTimings(dir + "/missing/t.json"));
}

TEST(GuiSession, PickedPixelIsInspectedAndStaysPinnedAcrossEdits) {
    Session s(small());
    test::loadAndRender(s, test::defaultScene());
    AppState& app = s.state();
    // A pixel on the sphere: the pick selects it and the inspector explains it.
    const int x = 60, y = 40;
    Commands cmd;
    cmd.pickPixel(x, y);
    s.execute(cmd);
    ASSERT_TRUE(app.picked);
    ASSERT_NE(app.inspected, nullptr);
    EXPECT_EQ(app.inspected->x, x);
    EXPECT_EQ(app.inspected->y, y);
    EXPECT_EQ(app.inspected->color, app.result.at(x, y)) << "the inspector's colour is not the rendered pixel's";
    EXPECT_EQ(app.inspectedBefore, nullptr);
    if (app.picked->triangle >= 0) {
        EXPECT_FALSE(app.selection.empty());
        const DrawableLink& d = app.graph->forTriangle(*app.scene, uint32_t(app.picked->triangle));
        EXPECT_EQ(app.selection.node(), d.nodePath.back());
    }
    // An edit: re-traced after the render, the previous tree kept for comparison.
    lightNumber(app, 0)->setDiffuse({0.9f, 0.9f, 0.2f, 1});
    s.sceneEdited(EditScope::Shading);
    ASSERT_TRUE(s.waitForRender(60));
    ASSERT_NE(app.inspectedBefore, nullptr);
    EXPECT_EQ(app.inspected->color, app.result.at(x, y));
}

TEST(GuiSession, SameSettingsIgnoresOnlyTheCamera) {
    RenderSettings a, b;
    EXPECT_TRUE(sameSettings(a, b));
    b.camera.eye = Vec3(1, 2, 3);
    EXPECT_TRUE(sameSettings(a, b));
    b.depth = 3;
    EXPECT_FALSE(sameSettings(a, b));
    b = a;
    b.mip = MipMode::Trilinear;
    EXPECT_FALSE(sameSettings(a, b));
    b = a;
    b.accel = AccelKind::KdTree;
    EXPECT_FALSE(sameSettings(a, b));
}

}  // namespace
}  // namespace specula::gui
