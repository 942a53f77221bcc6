// osgAnimation's update callbacks pose a graph as the GL view's first
// update traversal does (docs/rendering-model.md, "Animation"): a clock hand
// stored edge-on is turned flat by its UpdateMatrixTransform's stacked
// rotation, so the tracer draws it where GL does.
#include <gtest/gtest.h>

#include <osg/Group>
#include <osg/MatrixTransform>
#include <osgAnimation/BasicAnimationManager>
#include <osgAnimation/StackedRotateAxisElement>
#include <osgAnimation/UpdateMatrixTransform>

#include "tests/test_util.h"

using namespace specula;

namespace {

osg::ref_ptr<osg::Geode> unlitQuad(float x0, float y0, float x1, float y1, float z, osg::Vec4 color) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(x0, y0, x1, y1, z);
    test::setOverallColor(g.get(), color);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "quad");
    test::setUnlit(geode.get());
    return geode;
}

}  // namespace

TEST(AnimationCallbacks, UpdateMatrixTransformPosesAHandStoredEdgeOn) {
    const float angle = -0.5f;
    auto makeClock = [&](bool animated) {
        osg::ref_ptr<osg::Group> root = new osg::Group;
        root->addChild(unlitQuad(-2, -2, 2, 2, -0.5f, {0.8f, 0.8f, 0.8f, 1}));
        // A bar along +y, stored turned 90 degrees about y: edge-on to a camera looking down z.
        osg::ref_ptr<osg::MatrixTransform> hand =
            new osg::MatrixTransform(osg::Matrix::rotate(osg::PI_2, osg::Vec3(0, 1, 0)));
        hand->setName("hand");
        hand->addChild(unlitQuad(-0.1f, 0, 0.1f, 1.8f, 0, {0.9f, 0.1f, 0.1f, 1}));
        if (animated) {
            auto* cb = new osgAnimation::UpdateMatrixTransform("hand");
            cb->getStackedTransforms().push_back(
                new osgAnimation::StackedRotateAxisElement("rotate", osg::Vec3(0, 0, 1), angle));
            hand->setUpdateCallback(cb);
            root->setUpdateCallback(new osgAnimation::BasicAnimationManager);
        }
        root->addChild(hand);
        return root;
    };
    RenderSettings s;
    s.width = s.height = 64;
    s.threads = 1;
    s.depth = 0;
    s.headlight = false;
    s.camera.eye = Vec3d{0, 0, 10};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    // Where OSG's own matrix puts the hand's middle, and where it would be unturned.
    const osg::Vec3 mid = osg::Vec3(0, 0.9f, 0) * osg::Matrix::rotate(angle, osg::Vec3(0, 0, 1));
    const Vec3 turned{mid.x(), mid.y(), 0}, unturned{0.05f, 0.9f, 0};  // off the edge-on plane x = 0
    ASSERT_GT(std::fabs(mid.x()), 0.3f);
    const Vec3 red{0.9f, 0.1f, 0.1f}, grey{0.8f, 0.8f, 0.8f};
    auto near = [](Vec3 a, Vec3 b) { return length(a - b) < 0.02f; };
    {
        test::TraceScene ts(makeClock(true).get(), s);
        EXPECT_TRUE(near(ts.towards(turned), red)) << "the posed hand is missing where GL draws it";
        EXPECT_TRUE(near(ts.towards(unturned), grey)) << "the hand is drawn unturned";
        EXPECT_TRUE(near(ts.towards(turned * (1.5f / 0.9f)), red)) << "the hand's tip";
    }
    {
        // Without the callback the hand stays edge-on: nothing of it is seen.
        test::TraceScene ts(makeClock(false).get(), s);
        EXPECT_TRUE(near(ts.towards(turned), grey));
        EXPECT_TRUE(near(ts.towards(unturned), grey));
    }
}
