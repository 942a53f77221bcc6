// make_instanced.cpp - writes the scenes of the scale study (docs/performance.md, "Scale"):
// N osg::MatrixTransform copies, on a square grid, of one shared Geode.
//
//   specula_make_instanced --out FILE.osgt|.osgb [--copies N] [--triangles T] [--model FILE] [--meshes M]
//                          [--light] [--mirror]
//
// The shared mesh is a torus of about T triangles (default 69,120: 240 x 144 quads, indexed,
// with per-vertex normals), or the model FILE (read with osgDB, e.g. an .obj). Every copy
// refers to the same Geode, so the file stays the size of one mesh while the flattened
// scene grows with N. The torus is deterministic: two runs give the same bytes. --meshes M
// makes M different tori (each of about T triangles, its own ring count) that the copies
// take in turn: M unique meshes, M bottom-level BVHs when instanced.
// --light adds a positional LightSource (GL light 1) above the grid, --mirror a mirror quad
// under "Mirror.xform" beside it: what `specula gui --bench-edit` edits (docs/performance.md,
// "Transform edits on instances").

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/LightSource>
#include <osg/MatrixTransform>
#include <osgDB/ReadFile>
#include <osgDB/WriteFile>
#include <string>
#include <vector>

namespace {

[[noreturn]] void fail(const std::string& msg) {
    std::cerr << "specula_make_instanced: error: " << msg << std::endl;
    std::exit(1);
}

long parseCount(const char* flag, const char* text, long lo, long hi) {
    char* end = nullptr;
    long v = std::strtol(text, &end, 10);
    if (!*text || *end || v < lo || v > hi)
        fail(std::string(flag) + ": '" + text + "' is not a whole number in [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]");
    return v;
}

/// A torus (major radius 1, minor 0.35) of rings x sides quads, two triangles
/// each, the seams shared (rings * sides vertices).
osg::ref_ptr<osg::Geode> torus(long triangles, long variant = 0) {
    // About 5:3 rings to sides, as a torus's circumferences go.
    long sides = std::max(3L, std::lround(std::sqrt(double(triangles) * 0.3)));
    long rings = std::max(3L, (triangles + 2 * sides - 1) / (2 * sides)) + variant;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    const double kPi = 3.14159265358979323846, R = 1.0, r = 0.35;
    for (long i = 0; i < rings; ++i)
        for (long j = 0; j < sides; ++j) {
            const double u = 2 * kPi * double(i) / double(rings), w = 2 * kPi * double(j) / double(sides);
            const osg::Vec3d c(std::cos(u) * R, std::sin(u) * R, 0);
            const osg::Vec3d d(std::cos(u) * std::cos(w), std::sin(u) * std::cos(w), std::sin(w));
            v->push_back(c + d * r);
            n->push_back(d);
        }
    auto* idx = new osg::DrawElementsUInt(GL_TRIANGLES);
    auto at = [&](long i, long j) { return unsigned((i % rings) * sides + (j % sides)); };
    for (long i = 0; i < rings; ++i)
        for (long j = 0; j < sides; ++j) {
            const unsigned a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            for (unsigned k : {a, b, c, a, c, d}) idx->push_back(k);
        }
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(idx);
    g->setName("torus");
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(g);
    geode->setName("mesh");
    return geode;
}

}  // namespace

int main(int argc, char** argv) {
    long copies = 1, triangles = 69120, meshes = 1;
    std::string out, model;
    bool light = false, mirror = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) fail(a + " needs a value");
            return argv[++i];
        };
        if (a == "--copies")
            copies = parseCount("--copies", value(), 1, 10'000'000);
        else if (a == "--triangles")
            triangles = parseCount("--triangles", value(), 2, 100'000'000);
        else if (a == "--meshes")
            meshes = parseCount("--meshes", value(), 1, 100'000);
        else if (a == "--model")
            model = value();
        else if (a == "--out")
            out = value();
        else if (a == "--light")
            light = true;
        else if (a == "--mirror")
            mirror = true;
        else
            fail("unknown argument '" + a +
                 "' (usage: specula_make_instanced --out FILE.osgt [--copies N] [--triangles T] [--model FILE] "
                 "[--meshes M] [--light] [--mirror])");
    }
    if (out.empty()) fail("--out FILE is required");
    if (meshes > 1 && !model.empty()) fail("--meshes makes tori; it cannot be given with --model");
    osg::ref_ptr<osg::Node> mesh;
    if (!model.empty()) {
        mesh = osgDB::readRefNodeFile(model);
        if (!mesh) fail(model + ": could not be read");
    } else {
        mesh = torus(triangles);
    }
    std::vector<osg::ref_ptr<osg::Node>> shapes{mesh};
    for (long m = 1; m < meshes; ++m) shapes.push_back(torus(triangles, m));
    const osg::BoundingSphere bs = mesh->getBound();
    if (!bs.valid()) fail("the mesh has no bound");
    const double spacing = 2.5 * double(bs.radius());
    const long side = std::lround(std::ceil(std::sqrt(double(copies))));
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("copies");
    for (long k = 0; k < copies; ++k) {
        osg::ref_ptr<osg::MatrixTransform> mt = new osg::MatrixTransform;
        const osg::Vec3d at(double(k % side) * spacing, double(k / side) * spacing, 0);
        mt->setMatrix(osg::Matrixd::translate(at - osg::Vec3d(bs.center())));
        mt->setName("copy" + std::to_string(k));
        mt->addChild(shapes[size_t(k % meshes)].get());  // the same node every time: shared, not copied
        root->addChild(mt);
    }
    const double extent = double(side - 1) * spacing, r = double(bs.radius());
    if (light) {
        osg::ref_ptr<osg::Light> l = new osg::Light(1);
        l->setPosition(osg::Vec4(float(0.3 * extent), float(-0.4 * extent), float(0.5 * extent + 4 * r), 1.f));
        l->setDiffuse(osg::Vec4(0.8f, 0.8f, 0.75f, 1.f));
        l->setSpecular(osg::Vec4(1, 1, 1, 1));
        osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
        ls->setLight(l);
        ls->setName("light1");
        root->addChild(ls);
        root->getOrCreateStateSet()->setMode(GL_LIGHT1, osg::StateAttribute::ON);
    }
    if (mirror) {
        // A quad standing at the grid's far edge, facing it.
        osg::ref_ptr<osg::Geometry> q = new osg::Geometry;
        osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
        const float x0 = float(-r), x1 = float(extent + r), z1 = float(3 * r), y = float(extent + 1.5 * r);
        v->push_back({x0, y, float(-r)});
        v->push_back({x1, y, float(-r)});
        v->push_back({x1, y, z1});
        v->push_back({x0, y, z1});
        osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
        n->push_back({0, -1, 0});
        q->setVertexArray(v);
        q->setNormalArray(n, osg::Array::BIND_OVERALL);
        q->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
        osg::ref_ptr<osg::Geode> geode = new osg::Geode;
        geode->addDrawable(q);
        geode->setName("Mirror");
        geode->addDescription("Photorealism: Material.reflectiveColor 0.8 0.8 0.8");
        osg::ref_ptr<osg::MatrixTransform> mt = new osg::MatrixTransform;
        mt->setName("Mirror.xform");
        mt->addChild(geode);
        root->addChild(mt);
    }
    if (!osgDB::writeNodeFile(*root, out)) fail(out + ": could not be written");
    return 0;
}
