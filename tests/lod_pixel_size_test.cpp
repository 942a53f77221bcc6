// An osg::LOD by pixel size on screen traces the level the GL view's cull
// visitor draws: the children whose range holds the LOD bound's size on
// screen (docs/rendering-model.md, section 1, "Traversal"). The expected
// size is worked out here from the camera alone: for a view looking at the
// bound's centre from distance d, OSG's pixel-size vector gives
// radius / (d * 0.7071 / sqrt((P00 W/2)^2 + (W/2)^2 + (P11 H/2)^2 + (H/2)^2)),
// P11 = 1 / tan(fovy / 2), P00 = P11 / aspect (osg::CullingSet).
// The GL comparison is tests/gui/x_lod_pixel_size_gl_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/LOD>

#include "core/scene/extract.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// The size on screen of a sphere of `radius` seen from `distance` straight
/// ahead, by the closed form above.
double expectedPixelSize(double radius, double distance, int width, int height, double fovyDeg) {
    const double p11 = 1.0 / std::tan(fovyDeg * 3.14159265358979323846 / 360.0), p00 = p11 * height / width;
    const double sx = std::hypot(p00 * width / 2, width / 2.0), sy = std::hypot(p11 * height / 2, height / 2.0);
    return radius / (distance * 0.7071067811 / std::hypot(sx, sy));
}

/// An LOD by pixel size with two quads at z = 0: "coarse" for sizes below
/// `split`, "fine" from it up.
osg::ref_ptr<osg::LOD> twoLevels(float split) {
    osg::ref_ptr<osg::LOD> lod = new osg::LOD;
    lod->setName("lod");
    lod->setRangeMode(osg::LOD::PIXEL_SIZE_ON_SCREEN);
    lod->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "coarse"), 0.f, split);
    lod->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "fine"), split, 1e9f);
    return lod;
}

std::vector<std::string> drawnPaths(osg::Node* root, const RenderSettings& s) {
    std::vector<std::string> warnings, out;
    const RenderScene scene = extractScene(root, "t", extractOptionsFor(s), warnings);
    for (const DrawableRecord& d : scene.drawables) out.push_back(d.pathString());
    return out;
}

}  // namespace

TEST(LodPixelSize, TheLevelWhoseRangeHoldsTheSizeOnScreenIsTraced) {
    for (double distance : {4.0, 12.0}) {
        RenderSettings s = test::viewDownZ(160, 120, distance);
        s.camera.fovyDeg = 30;
        const double radius = twoLevels(1.f)->getBound().radius();
        const double size = expectedPixelSize(radius, distance, s.width, s.height, *s.camera.fovyDeg);
        // The split just above the size: the coarse level; just below: the fine one.
        for (const auto& [split, level] : {std::pair{size * 1.05, "coarse"}, std::pair{size * 0.95, "fine"}}) {
            osg::ref_ptr<osg::LOD> lod = twoLevels(float(split));
            const std::vector<std::string> paths = drawnPaths(lod.get(), s);
            ASSERT_EQ(paths.size(), 1u) << "distance " << distance << ", split " << split;
            EXPECT_NE(paths[0].find(std::string("lod/") + level), std::string::npos)
                << paths[0] << ": distance " << distance << ", size " << size << ", split " << split;
        }
    }
    // Not listed among what is not traced.
    std::vector<std::string> warnings;
    const RenderScene scene = extractScene(twoLevels(10.f).get(), "t", ExtractOptions{}, warnings);
    EXPECT_TRUE(scene.notTraced.empty());
}

// The size follows the render's resolution (the viewport), as GL's does: the
// same view at twice the pixels sees the bound twice as large on screen.
TEST(LodPixelSize, TheSizeFollowsTheResolution) {
    RenderSettings s = test::viewDownZ(160, 120, 6);
    s.camera.fovyDeg = 40;
    const double radius = twoLevels(1.f)->getBound().radius();
    const double size = expectedPixelSize(radius, 6, s.width, s.height, *s.camera.fovyDeg);
    osg::ref_ptr<osg::LOD> lod = twoLevels(float(size * 1.5));
    EXPECT_NE(drawnPaths(lod.get(), s).at(0).find("lod/coarse"), std::string::npos);
    s.width *= 2;
    s.height *= 2;
    EXPECT_NE(drawnPaths(lod.get(), s).at(0).find("lod/fine"), std::string::npos);
}

// Every accelerator hits the level extraction drew, by pixel size and by
// distance: the OSG paths walk the graph themselves, and their intersection
// visitor would otherwise take its own level (the finest).
TEST(LodPixelSize, EveryAcceleratorTracesTheLevelExtractionDrew) {
    for (osg::LOD::RangeMode mode : {osg::LOD::PIXEL_SIZE_ON_SCREEN, osg::LOD::DISTANCE_FROM_EYE_POINT}) {
        // Coarse: a red quad; fine: a blue one. From distance 12 the coarse level is drawn
        // (44 pixels on screen against a split at 80; 12 against a split at 8).
        osg::ref_ptr<osg::LOD> lod = new osg::LOD;
        lod->setRangeMode(mode);
        osg::ref_ptr<osg::Geometry> red = test::makeQuad(-1, -1, 1, 1, 0), blue = test::makeQuad(-1, -1, 1, 1, 0);
        test::setOverallColor(red.get(), {1, 0, 0, 1});
        test::setOverallColor(blue.get(), {0, 0, 1, 1});
        osg::ref_ptr<osg::Geode> r = test::geodeOf(red.get(), "red"), b = test::geodeOf(blue.get(), "blue");
        test::setUnlit(r.get());
        test::setUnlit(b.get());
        if (mode == osg::LOD::PIXEL_SIZE_ON_SCREEN) {
            lod->addChild(r.get(), 0.f, 80.f);
            lod->addChild(b.get(), 80.f, 1e9f);
        } else {
            lod->addChild(b.get(), 0.f, 8.f);
            lod->addChild(r.get(), 8.f, 1e9f);
        }
        for (AccelKind accel : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
            RenderSettings s = test::viewDownZ(128, 96, 12);
            s.camera.fovyDeg = 30;
            s.accel = accel;
            test::TraceScene ts(lod.get(), s);
            const Vec3 c = ts.pixel(64, 48);
            EXPECT_EQ(c, Vec3(1, 0, 0)) << toString(accel) << ", range mode " << int(mode) << ": (" << c.x << ", "
                                        << c.y << ", " << c.z << ")";
        }
    }
}
