#include "tests/test_util.h"

#include <cstdio>

namespace specula::test {

osg::ref_ptr<osg::Geometry> makeQuad(float x0, float y0, float x1, float y1, float z, bool withNormals) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back({x0, y0, z});
    v->push_back({x1, y0, z});
    v->push_back({x1, y1, z});
    v->push_back({x0, y1, z});
    g->setVertexArray(v);
    if (withNormals) {
        auto* n = new osg::Vec3Array;
        n->push_back({0, 0, 1});
        g->setNormalArray(n, osg::Array::BIND_OVERALL);
    }
    auto* uv = new osg::Vec2Array;
    uv->push_back({0, 0});
    uv->push_back({1, 0});
    uv->push_back({1, 1});
    uv->push_back({0, 1});
    g->setTexCoordArray(0, uv);
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
    return g;
}

osg::ref_ptr<osg::Material> makeMaterial(osg::Vec4 ambient, osg::Vec4 diffuse, osg::Vec4 specular, float shininess,
                                         osg::Vec4 emission) {
    osg::ref_ptr<osg::Material> m = new osg::Material;
    m->setColorMode(osg::Material::OFF);
    m->setAmbient(osg::Material::FRONT_AND_BACK, ambient);
    m->setDiffuse(osg::Material::FRONT_AND_BACK, diffuse);
    m->setSpecular(osg::Material::FRONT_AND_BACK, specular);
    m->setShininess(osg::Material::FRONT_AND_BACK, shininess);
    m->setEmission(osg::Material::FRONT_AND_BACK, emission);
    return m;
}

osg::ref_ptr<osg::LightSource> makeLight(int num, osg::Vec4 pos, osg::Vec4 diffuse, osg::Vec4 specular,
                                         osg::Vec4 ambient, osg::StateSet* enableOn) {
    osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
    osg::Light* l = ls->getLight();
    l->setLightNum(num);
    l->setPosition(pos);
    l->setDiffuse(diffuse);
    l->setSpecular(specular);
    l->setAmbient(ambient);
    if (enableOn) ls->setStateSetModes(*enableOn, osg::StateAttribute::ON);
    return ls;
}

Image renderGraph(osg::Node* root, const RenderSettings& s, RayCounts* rays) {
    PreparedScene ps = prepareSceneGraph(root, "test-scene", s);
    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    if (rays) *rays = r.rays;
    return r.image;
}

int byteOf(float v) { return int(toByte(v)); }

std::string sourcePath(const std::string& rel) { return std::string(SPECULA_SOURCE_DIR) + "/" + rel; }

int runSpecula(const std::string& args, std::string* output) {
    std::string cmd = std::string(SPECULA_BINARY) + " " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return -1;
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    int status = pclose(p);
    if (output) *output = out;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace specula::test
