#include <gtest/gtest.h>

#include "tests/test_util.h"

using namespace specula;

TEST(Smoke, QuadRendersUnderHeadlight) {
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(test::makeQuad(-1, -1, 1, 1, 0));
    RenderSettings s;
    s.width = 32;
    s.height = 32;
    s.threads = 1;
    s.camera.eye = Vec3(0, 0, 5);
    s.camera.center = Vec3(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    Image img = test::renderGraph(geode.get(), s);
    // Default material white via AMBIENT_AND_DIFFUSE: 0.1 global + 0.8 headlight.
    EXPECT_NEAR(img.at(16, 16).x, 0.9f, 1e-5f);
}
