// The renderer's rows (Tracer::traceSpan) light a primary packet's hits on
// SSE lanes; Tracer::tracePixel lights each hit alone with the scalar code.
// The two must agree bit for bit, ray and culling counts included.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "tests/fragment_test_util.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

struct Variant {
    const char* name;
    SpecularModel specular;
    int spp;
    bool cullBackFacing;  // off: the scalar path, a control that must agree too
};

}  // namespace

TEST(TracerPacketLanes, SpansShadeEveryBundledSceneAsTracePixelDoes) {
    const char* scenes[] = {"cornell-box",      "fragment-state", "glass",       "mirror-lights",
                            "spot-attenuation", "texture-units",  "two-mirrors", "wrap-texenv"};
    const Variant variants[] = {{"phong", SpecularModel::Phong, 1, true},
                                {"blinn, 2 spp", SpecularModel::Blinn, 2, true},
                                {"phong, back-facing shadow rays cast", SpecularModel::Phong, 1, false}};
    for (const char* name : scenes) {
        for (const Variant& v : variants) {
            RenderSettings s;
            s.width = 61;  // not a multiple of the packet: partial packets at each row's end
            s.height = 37;
            s.specular = v.specular;
            s.spp = v.spp;
            s.cullBackFacing = v.cullBackFacing;
            s.mip = MipMode::Trilinear;
            PreparedScene ps = prepareSceneFile(test::sourcePath(std::string("scenes/") + name + ".osgt"), s);
            const Tracer tracer(ps.scene, *ps.accel, s);
            RayCounts span, single;
            std::vector<Vec3> row(size_t(s.width));
            size_t lit = 0, differing = 0;
            for (int y = 0; y < s.height; ++y) {
                tracer.traceSpan(0, s.width, y, row.data(), span);
                for (int x = 0; x < s.width; ++x) {
                    const Vec3 want = tracer.tracePixel(x, y, single);
                    if (std::memcmp(&want, &row[size_t(x)], sizeof(Vec3)) != 0 && differing++ == 0)
                        ADD_FAILURE() << name << " (" << v.name << "): pixel (" << x << ", " << y << ") span "
                                      << row[size_t(x)].x << " " << row[size_t(x)].y << " " << row[size_t(x)].z
                                      << ", tracePixel " << want.x << " " << want.y << " " << want.z;
                    lit += want != ps.scene.background;
                }
            }
            EXPECT_EQ(differing, 0u) << name << " (" << v.name << ")";
            EXPECT_GT(lit, size_t(s.width * s.height) / 40) << name << ": the frame shows the scene";
            EXPECT_EQ(span.primary, single.primary) << name;
            EXPECT_EQ(span.shadow, single.shadow) << name << " (" << v.name << ")";
            EXPECT_EQ(span.reflection, single.reflection) << name;
            EXPECT_EQ(span.refraction, single.refraction) << name;
            EXPECT_EQ(span.culledSpotCone, single.culledSpotCone) << name << " (" << v.name << ")";
            EXPECT_EQ(span.culledBackFacing, single.culledBackFacing) << name << " (" << v.name << ")";
        }
    }
}

TEST(TracerPacketLanes, ShadowRaysWalkedThroughBlendedSurfacesLightAsTracePixelDoes) {
    // A shiny floor under a point light with a blended pane (alpha 0.25)
    // between: under --shadow-through-alpha transmit the lanes' blocked rays
    // are walked and their diffuse and specular terms scaled by 0.75, as the
    // scalar code scales them; under opaque the same rays only block.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> floor = test::geodeOf(test::makeQuad(-4, -4, 4, 4, 0).get(), "floor");
    floor->getOrCreateStateSet()->setAttribute(
        test::makeMaterial({0.1f, 0.1f, 0.1f, 1}, {0.7f, 0.6f, 0.5f, 1}, {0.6f, 0.6f, 0.6f, 1}, 20).get());
    root->addChild(floor.get());
    namespace fr = test::fragment;
    osg::ref_ptr<osg::Geode> pane = fr::unlitQuad(-1, -1.5f, 1.5f, 1.5f, 1.2f, osg::Vec4(1, 1, 1, 0.25f), "pane");
    fr::setBlend(pane->getOrCreateStateSet(), GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    root->addChild(pane.get());
    root->addChild(
        test::makeLight(0, {0.5f, 0, 3, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet())
            .get());
    std::vector<Vec3> frames[2];
    for (AlphaShadows mode : {AlphaShadows::Transmit, AlphaShadows::Opaque}) {
        RenderSettings s = test::viewDownZ(61, 37, 9);
        s.alphaShadows = mode;
        PreparedScene ps = prepareSceneGraph(root.get(), "pane-over-floor", s);
        ASSERT_TRUE(ps.scene.features.blending);
        const Tracer tracer(ps.scene, *ps.accel, s);
        RayCounts span, single;
        std::vector<Vec3> row(size_t(s.width));
        size_t differing = 0;
        for (int y = 0; y < s.height; ++y) {
            tracer.traceSpan(0, s.width, y, row.data(), span);
            for (int x = 0; x < s.width; ++x) {
                const Vec3 want = tracer.tracePixel(x, y, single);
                if (std::memcmp(&want, &row[size_t(x)], sizeof(Vec3)) != 0 && differing++ == 0)
                    ADD_FAILURE() << toString(mode) << ": pixel (" << x << ", " << y << ")";
                frames[mode == AlphaShadows::Opaque].push_back(row[size_t(x)]);
            }
        }
        EXPECT_EQ(differing, 0u) << toString(mode);
        EXPECT_EQ(span.shadow, single.shadow) << toString(mode);
        EXPECT_EQ(span.culledBackFacing, single.culledBackFacing) << toString(mode);
    }
    // The walk passed light where the opaque answer blocked it: the pane's shadow is lighter.
    size_t lighter = 0;
    for (size_t i = 0; i < frames[0].size(); ++i) lighter += frames[0][i].x > frames[1][i].x;
    EXPECT_GT(lighter, frames[0].size() / 20);
}
