#include "tests/normal_length_cases.h"

#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/Point>

#include "tests/test_util.h"

namespace specula::test {

namespace {

/// The quad with every vertex normal (0, 0, len), under `scale` (1: no transform).
osg::ref_ptr<osg::Node> quad(float len, double scale, osg::StateAttribute::GLMode mode = 0) {
    osg::ref_ptr<osg::Geometry> g = makeQuad(-1, -1, 1, 1, 0, false);
    auto* n = new osg::Vec3Array;
    for (int k = 0; k < 4; ++k) n->push_back({0, 0, len});
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    osg::ref_ptr<osg::Geode> geode = geodeOf(g.get(), "quad");
    geode->getOrCreateStateSet()->setAttribute(makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    if (mode) geode->getOrCreateStateSet()->setMode(mode, osg::StateAttribute::ON);
    if (scale == 1.0) return geode;
    // Scaled about the quad's centre: the same quad on screen at another size.
    osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform(osg::Matrixd::scale(scale, scale, scale));
    t->addChild(geode.get());
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(t.get());
    return root;
}

/// A 41 x 41 grid of 6-pixel points over the quad, normals (0, 0, len), as a
/// scanned point cloud read without normals arrives.
osg::ref_ptr<osg::Node> points(float len) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    for (int y = 0; y <= 40; ++y)
        for (int x = 0; x <= 40; ++x) {
            v->push_back({-1.f + x / 20.f, -1.f + y / 20.f, 0});
            n->push_back({0, 0, len});
        }
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, GLsizei(v->size())));
    setOverallColor(g.get(), {1, 1, 1, 1});
    osg::ref_ptr<osg::Geode> geode = geodeOf(g.get(), "cloud");
    geode->getOrCreateStateSet()->setAttribute(makeMaterial({0, 0, 0, 1}, {1, 1, 1, 1}));
    geode->getOrCreateStateSet()->setAttribute(new osg::Point(6.f));
    return geode;
}

}  // namespace

const std::vector<NormalLengthCase>& normalLengthCases() {
    static const std::vector<NormalLengthCase> cases = {
        {"unit normals", 1.0, false, [] { return quad(1, 1); }},
        {"normals of length 0.5", 0.5, true, [] { return quad(0.5f, 1); }},
        {"zero normals", 0.0, true, [] { return quad(0, 1); }},
        {"unit normals scaled by 2", 0.5, true, [] { return quad(1, 2); }},
        {"unit normals scaled by 0.8", 1.25, true, [] { return quad(1, 0.8); }},
        {"scaled by 2 under GL_NORMALIZE", 1.0, false, [] { return quad(1, 2, GL_NORMALIZE); }},
        {"length 0.5 under GL_NORMALIZE", 1.0, false, [] { return quad(0.5f, 1, GL_NORMALIZE); }},
        {"scaled by 2 under GL_RESCALE_NORMAL", 1.0, false, [] { return quad(1, 2, 0x803A /* GL_RESCALE_NORMAL */); }},
        {"length 0.5 scaled by 2 under GL_RESCALE_NORMAL", 0.5, true, [] { return quad(0.5f, 2, 0x803A); }},
        {"a point cloud with zero normals", 0.0, true, [] { return points(0); }},
        {"a point cloud with unit normals", 1.0, false, [] { return points(1); }},
    };
    return cases;
}

}  // namespace specula::test
