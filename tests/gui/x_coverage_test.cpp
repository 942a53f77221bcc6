// The ray tracer and OpenGL agree on coverage: for every bundled scene, the
// pixels OSG's GL view covers with geometry (its depth buffer) and the
// pixels whose primary ray hits a triangle differ in under 0.5% of the
// image (edges), from the same camera: the scene's own and a turned one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <osg/NodeVisitor>
#include <osg/Program>

#include "core/render/tracer.h"
#include "core/scene/extract.h"
#include "core/scene/loader.h"
#include "glview/gl_reference.h"
#include "tests/gui/gui_test_util.h"
#include "tests/test_util.h"

namespace specula::gui {
namespace {

struct Coverage {
    double glFraction = 0, traceFraction = 0, differ = 0;
};

void writeMasks(const std::vector<uint8_t>& gl, const std::vector<uint8_t>& tr, int w, int h, const std::string& path) {
    Image img(w, h);
    for (size_t i = 0; i < gl.size(); ++i) img.pixels[i] = Vec3(gl[i] ? 1.f : 0.f, tr[i] ? 1.f : 0.f, 0.f);
    writeImage(img, path);
}

Coverage compare(osg::Node* root, const std::string& scenePath, const RenderSettings& s, std::string& failureImage) {
    Coverage c;
    std::vector<std::string> warnings;
    RenderScene scene = extractScene(root, scenePath, extractOptionsFor(s), warnings);
    std::unique_ptr<Accelerator> accel = createAccelerator(AccelKind::Embree, scene);
    Tracer tracer(scene, *accel, s);
    std::vector<uint8_t> traced(size_t(s.width * s.height)), gl(traced.size());
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            Hit hit;
            traced[size_t(y * s.width + x)] = accel->intersect(tracer.primaryRay(x, y), hit) ? 1 : 0;
        }

    // The GL view exactly as the workbench and compare-gl draw it, from the same camera.
    const glview::GlReference ref = glview::renderGlReference(root, scene, s, 0.0);
    gl = ref.coverage;
    size_t differ = 0, ng = 0, nt = 0;
    for (size_t i = 0; i < gl.size(); ++i) {
        differ += gl[i] != traced[i];
        ng += gl[i];
        nt += traced[i];
    }
    c.glFraction = double(ng) / double(gl.size());
    c.traceFraction = double(nt) / double(gl.size());
    c.differ = double(differ) / double(gl.size());
    if (c.differ >= 0.005) {
        failureImage = test::tempDir("coverage") + "/masks.png";
        writeMasks(gl, traced, s.width, s.height, failureImage);
    }
    return c;
}

/// Whether any state set in the graph carries a GLSL program. The GL view
/// then draws what the program computes (a vertex shader may move the
/// geometry), while the tracer traces the fixed-function state beneath it, so
/// their coverage need not agree.
bool usesGlsl(osg::Node* root) {
    struct Find : osg::NodeVisitor {
        Find() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
        bool found = false;
        void check(const osg::StateSet* ss) {
            if (ss && ss->getAttribute(osg::StateAttribute::PROGRAM)) found = true;
        }
        void apply(osg::Node& n) override {
            check(n.getStateSet());
            traverse(n);
        }
        void apply(osg::Drawable& d) override { check(d.getStateSet()); }
    } f;
    root->accept(f);
    return f.found;
}

TEST(GuiCoverage, GlAndTracerCoverTheSamePixels) {
    test::GlContext ctx;
    ASSERT_TRUE(ctx.ok()) << ctx.error();
    std::vector<std::string> scenes = test::bundledScenes();
    ASSERT_GE(scenes.size(), 2u);
    for (const std::string& path : scenes) {
        osg::ref_ptr<osg::Node> root = loadSceneFile(path);
        if (!::specula::test::traceable(root.get(), path)) continue;
        if (usesGlsl(root.get())) {
            std::printf("note: passed over, drawn by a GLSL program in the GL view: %s\n", path.c_str());
            continue;
        }
        RenderSettings s;
        s.width = 320;
        s.height = 240;
        // The scene's own camera, then one turned 35 degrees about the vertical and raised.
        for (int view = 0; view < 2; ++view) {
            RenderSettings v = s;
            if (view == 1) {
                std::vector<std::string> w;
                CameraDef home = extractScene(root.get(), path, extractOptionsFor(s), w).camera;
                Vec3 d = home.eye - home.center;
                float a = 35.f * 3.14159265f / 180.f;
                Vec3 turned(d.x * std::cos(a) - d.y * std::sin(a), d.x * std::sin(a) + d.y * std::cos(a),
                            d.z + 0.3f * length(d));
                v.camera.eye = home.center + turned;
                v.camera.center = home.center;
                v.camera.up = home.up;
            }
            std::string failure;
            Coverage c = compare(root.get(), path, v, failure);
            std::printf("[   info   ] %s view %d: GL covers %.2f%%, tracer %.2f%%, differ %.3f%%\n", path.c_str(), view,
                        100 * c.glFraction, 100 * c.traceFraction, 100 * c.differ);
            EXPECT_GT(c.traceFraction, 0.002) << path << " view " << view << ": nothing in view";
            EXPECT_LT(c.differ, 0.005) << path << " view " << view << ": GL (red) and tracer (green) coverage in "
                                       << failure;
        }
    }
}

}  // namespace
}  // namespace specula::gui
