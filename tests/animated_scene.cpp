#include "tests/animated_scene.h"

#include <cmath>
#include <osg/AnimationPath>
#include <osg/MatrixTransform>
#include <osg/Sequence>
#include <osg/Switch>

#include "tests/test_util.h"

namespace specula::test {

namespace {

osg::ref_ptr<osg::Geode> colouredQuad(float x0, float y0, float x1, float y1, float z, osg::Vec4 c,
                                      const std::string& name) {
    osg::ref_ptr<osg::Geometry> g = makeQuad(x0, y0, x1, y1, z);
    setOverallColor(g.get(), c);
    osg::ref_ptr<osg::Geode> geode = geodeOf(g.get(), name);
    setUnlit(geode.get());
    return geode;
}

/// Shows child 0 before t = 0.5 s of simulation time, child 1 after.
class ToggleByTime : public osg::NodeCallback {
public:
    void operator()(osg::Node* node, osg::NodeVisitor* nv) override {
        auto* sw = dynamic_cast<osg::Switch*>(node);
        if (sw && nv->getFrameStamp()) sw->setSingleChildOn(nv->getFrameStamp()->getSimulationTime() < 0.5 ? 0 : 1);
        traverse(node, nv);
    }
};

}  // namespace

double moverX(double t) {
    double u = std::fmod(t, 2.0) / 2.0;
    return -2.0 + 4.0 * u;
}

osg::ref_ptr<osg::Group> makeAnimatedScene(bool withSwitch) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("animated");
    root->addChild(colouredQuad(-3, -3, 3, 3, 0, {0.3f, 0.3f, 0.3f, 1}, "backdrop"));

    osg::ref_ptr<osg::MatrixTransform> mover = new osg::MatrixTransform;
    mover->setName("mover");
    mover->addChild(colouredQuad(-0.4f, -0.4f, 0.4f, 0.4f, 0.1f, {1, 0, 0, 1}, "red"));
    osg::ref_ptr<osg::AnimationPath> path = new osg::AnimationPath;
    path->setLoopMode(osg::AnimationPath::LOOP);
    path->insert(0.0, osg::AnimationPath::ControlPoint(osg::Vec3d(-2, 1.5, 0)));
    path->insert(2.0, osg::AnimationPath::ControlPoint(osg::Vec3d(2, 1.5, 0)));
    mover->setUpdateCallback(new osg::AnimationPathCallback(path.get()));
    root->addChild(mover);

    osg::ref_ptr<osg::Sequence> seq = new osg::Sequence;
    seq->setName("sequence");
    seq->addChild(colouredQuad(-2.5f, -0.5f, -1.5f, 0.5f, 0.1f, {0, 1, 0, 1}, "seq0"), 0.5);
    osg::ref_ptr<osg::Geode> seq1 = colouredQuad(1.5f, -0.5f, 2.5f, 0.5f, 0.1f, {0, 0, 1, 1}, "seq1");
    osg::ref_ptr<osg::Geometry> strip = makeQuad(1.5f, 0.6f, 2.5f, 0.9f, 0.1f);
    setOverallColor(strip.get(), {0, 0, 1, 1});
    seq1->addDrawable(strip.get());  // seq1 has 4 triangles, seq0 2: the counts tell the frames apart
    seq->addChild(seq1, 0.5);
    seq->setInterval(osg::Sequence::LOOP, 0, -1);
    seq->setDuration(1.0f, -1);
    seq->setMode(osg::Sequence::START);
    root->addChild(seq);

    if (withSwitch) {
        osg::ref_ptr<osg::Switch> sw = new osg::Switch;
        sw->setName("switch");
        sw->addChild(colouredQuad(-0.5f, -2.f, 0.5f, -1.2f, 0.1f, {1, 1, 0, 1}, "sw0"), true);
        sw->addChild(colouredQuad(1.f, -2.f, 2.f, -1.2f, 0.1f, {0, 1, 1, 1}, "sw1"), false);
        sw->setUpdateCallback(new ToggleByTime);
        root->addChild(sw);
    }
    return root;
}

RenderSettings animatedSceneSettings(double time) {
    RenderSettings s;
    s.width = 160;
    s.height = 120;
    s.threads = 1;
    s.depth = 1;
    s.time = time;
    s.camera.eye = Vec3d(0, 0, 10);
    s.camera.center = Vec3d(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    s.camera.fovyDeg = 40.f;
    return s;
}

int pixelColumn(const RenderSettings& s, double worldX) {
    const double halfH = 10.0 * std::tan(double(*s.camera.fovyDeg) * 0.5 * 3.14159265358979323846 / 180.0);
    const double halfW = halfH * double(s.width) / double(s.height);
    return int(std::floor((worldX / halfW * 0.5 + 0.5) * s.width));
}

int pixelRow(const RenderSettings& s, double worldY) {
    const double halfH = 10.0 * std::tan(double(*s.camera.fovyDeg) * 0.5 * 3.14159265358979323846 / 180.0);
    return int(std::floor((0.5 - worldY / halfH * 0.5) * s.height));
}

}  // namespace specula::test
