#include "tests/test_util.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <osg/ProxyNode>
#include <osg/TexEnv>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>
#include <osgDB/WriteFile>
#include <sstream>
#include <thread>

#include "core/base/error.h"
#include "core/scene/extract.h"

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
    // White, so the viewer's global Material tracks it into ambient and
    // diffuse as the analytic tests assume: GL lights geometry without
    // colours with its initial material instead (rendering-model.md, section 1).
    setOverallColor(g.get(), {1, 1, 1, 1});
    return g;
}

osg::ref_ptr<osg::Geometry> makeQuad4(osg::Vec3 a, osg::Vec3 b, osg::Vec3 c, osg::Vec3 d, osg::Vec3 n) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    v->push_back(a);
    v->push_back(b);
    v->push_back(c);
    v->push_back(d);
    g->setVertexArray(v);
    auto* na = new osg::Vec3Array;
    n.normalize();
    na->push_back(n);
    g->setNormalArray(na, osg::Array::BIND_OVERALL);
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
    setOverallColor(g.get(), {1, 1, 1, 1});  // as makeQuad
    return g;
}

osg::ref_ptr<osg::Geometry> makeSphere(osg::Vec3 center, float radius, int slices, int stacks) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    const double pi = 3.14159265358979323846;
    for (int j = 0; j <= stacks; ++j) {
        double theta = pi * j / stacks;  // from the north pole
        for (int i = 0; i <= slices; ++i) {
            double phi = 2 * pi * i / slices;
            osg::Vec3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            n->push_back(osg::Vec3(dir));
            v->push_back(osg::Vec3(osg::Vec3d(center) + dir * double(radius)));
        }
    }
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    auto* idx = new osg::DrawElementsUInt(GL_TRIANGLES);
    auto at = [&](int i, int j) { return unsigned(j * (slices + 1) + i); };
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            // CCW seen from outside: north-pole row j above row j+1.
            if (j != 0) {
                idx->push_back(at(i, j));
                idx->push_back(at(i, j + 1));
                idx->push_back(at(i + 1, j));
            }
            if (j != stacks - 1) {
                idx->push_back(at(i + 1, j));
                idx->push_back(at(i, j + 1));
                idx->push_back(at(i + 1, j + 1));
            }
        }
    g->addPrimitiveSet(idx);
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

osg::ref_ptr<osg::Program> makeShadedProgram() {
    osg::ref_ptr<osg::Program> p = new osg::Program;
    p->addShader(new osg::Shader(osg::Shader::FRAGMENT, "void main() { gl_FragColor = gl_Color; }\n"));
    return p;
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

osg::ref_ptr<osg::LightModel> makeLightModel(osg::Vec4 ambient, bool twoSided) {
    osg::ref_ptr<osg::LightModel> lm = new osg::LightModel;
    lm->setAmbientIntensity(ambient);
    lm->setTwoSided(twoSided);
    return lm;
}

osg::ref_ptr<osg::Image> checkerImage(int size, int check) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_LUMINANCE, GL_UNSIGNED_BYTE);
    img->setInternalTextureFormat(GL_LUMINANCE);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) img->data(x, y)[0] = ((x / check + y / check) % 2) ? 255 : 0;
    return img;
}

osg::ref_ptr<osg::Geode> floorGeode(float x0, float y0, float x1, float y1, float su, float sv, osg::Image* img) {
    osg::ref_ptr<osg::Geometry> g = makeQuad(x0, y0, x1, y1, 0);
    auto* uv = new osg::Vec2Array;
    uv->push_back({x0 * su, y0 * sv});
    uv->push_back({x1 * su, y0 * sv});
    uv->push_back({x1 * su, y1 * sv});
    uv->push_back({x0 * su, y1 * sv});
    g->setTexCoordArray(0, uv);
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img);
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::REPEAT);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::REPEAT);
    osg::ref_ptr<osg::Geode> geode = geodeOf(g.get(), "floor");
    geode->getOrCreateStateSet()->setTextureAttributeAndModes(0, tex.get(), osg::StateAttribute::ON);
    setUnlit(geode.get());
    return geode;
}

RenderSettings viewFrom(Vec3 eye, Vec3 center, Vec3 up, int size, MipMode mip) {
    RenderSettings s;
    s.width = s.height = size;
    s.threads = 1;
    s.mip = mip;
    s.camera.eye = eye;
    s.camera.center = center;
    s.camera.up = up;
    s.camera.fovyDeg = 30;
    return s;
}

namespace {

/// A size x size RGB ramp: red along s, green along t, `blue` throughout.
osg::ref_ptr<osg::Image> rampImage(int size, float blue) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_RGB, GL_UNSIGNED_BYTE);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            unsigned char* p = img->data(unsigned(x), unsigned(y));
            p[0] = (unsigned char)(255 * x / (size - 1));
            p[1] = (unsigned char)(255 * y / (size - 1));
            p[2] = (unsigned char)std::lround(255 * blue);
        }
    return img;
}

void linearClamped(osg::Texture* tex) {
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    tex->setWrap(osg::Texture::WRAP_R, osg::Texture::CLAMP_TO_EDGE);
}

}  // namespace

void mapWithTexgen(osg::StateSet* ss, osg::Texture* tex, osg::TexGen::Mode mode) {
    ss->setTextureAttributeAndModes(0, tex);
    osg::ref_ptr<osg::TexGen> tg = new osg::TexGen;
    tg->setMode(mode);
    ss->setTextureAttributeAndModes(0, tg.get());
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
}

RenderSettings topView(int n) {
    RenderSettings s;
    s.width = n;
    s.height = n;
    s.threads = 1;
    s.depth = 0;
    s.camera.eye = Vec3(0, 0, 1);
    s.camera.center = Vec3(0, 0, 0);
    s.camera.up = Vec3(0, 1, 0);
    s.camera.fovyDeg = 90;
    return s;
}

osg::ref_ptr<osg::Group> texgenBall(osg::TexGen::Mode mode, int slices, int stacks) {
    osg::ref_ptr<osg::Texture> tex;
    if (mode == osg::TexGen::SPHERE_MAP) {
        tex = new osg::Texture2D(rampImage(64, 0.5f).get());
    } else {
        osg::ref_ptr<osg::TextureCubeMap> cube = new osg::TextureCubeMap;
        for (unsigned f = 0; f < 6; ++f) cube->setImage(f, rampImage(32, float(f) / 5.f).get());
        tex = cube;
    }
    linearClamped(tex.get());
    osg::ref_ptr<osg::Geometry> g = makeSphere({0, 0, 0}, 1.2f, slices, stacks);
    g->setTexCoordArray(0, nullptr);
    osg::ref_ptr<osg::Geode> ball = geodeOf(g.get(), "ball");
    setUnlit(ball.get());
    mapWithTexgen(ball->getOrCreateStateSet(), tex.get(), mode);
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(ball.get());
    return root;
}

osg::ref_ptr<osg::Group> shinyPanel(float shininess, bool localViewerModel) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> q = geodeOf(makeQuad(-2, -2, 2, 2, 0).get(), "panel");
    q->getOrCreateStateSet()->setAttribute(
        makeMaterial({0, 0, 0, 1}, {0.2f, 0.2f, 0.2f, 1}, {0.6f, 0.6f, 0.6f, 1}, shininess).get());
    root->addChild(q.get());
    root->addChild(
        makeLight(0, {0, 0, 1, 0}, {0.5f, 0.5f, 0.5f, 1}, {1, 1, 1, 1}, {0, 0, 0, 1}, root->getOrCreateStateSet())
            .get());
    if (localViewerModel) {
        osg::ref_ptr<osg::LightModel> lm = makeLightModel({0, 0, 0, 1});
        lm->setLocalViewer(true);
        root->getOrCreateStateSet()->setAttribute(lm.get());
    }
    return root;
}

void setOverallColor(osg::Geometry* g, osg::Vec4 c) {
    auto* ca = new osg::Vec4Array;
    ca->push_back(c);
    g->setColorArray(ca, osg::Array::BIND_OVERALL);
}

void setUnlit(osg::Node* n) {
    n->getOrCreateStateSet()->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
}

osg::ref_ptr<osg::Geode> geodeOf(osg::Geometry* g, const std::string& name) {
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->addDrawable(g);
    geode->setName(name);
    return geode;
}

RenderSettings viewDownZ(int width, int height, double distance) {
    RenderSettings s;
    s.width = width;
    s.height = height;
    s.camera.eye = Vec3d{0, 0, distance};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    s.threads = 1;
    return s;
}

Image renderGraph(osg::Node* root, const RenderSettings& s, RayCounts* rays) {
    PreparedScene ps = prepareSceneGraph(root, "test-scene", s);
    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    if (rays) *rays = r.rays;
    return r.image;
}

int byteOf(float v) {
    return int(toByte(v));
}

std::string sourcePath(const std::string& rel) {
    return std::string(SPECULA_SOURCE_DIR) + "/" + rel;
}

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> f(1);
        bool quoted = false;
        for (size_t i = 0; i < line.size(); ++i) {
            char c = line[i];
            if (quoted) {
                if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                    f.back() += '"';
                    ++i;
                } else if (c == '"') {
                    quoted = false;
                } else {
                    f.back() += c;
                }
            } else if (c == '"') {
                quoted = true;
            } else if (c == ',') {
                f.emplace_back();
            } else {
                f.back() += c;
            }
        }
        rows.push_back(f);
    }
    return rows;
}

bool inCi() {
    const char* v = std::getenv("SPECULA_CI");
    return v && std::string(v) == "1";
}

bool haveModels() {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(SPECULA_MODELS_DIR, ec))
        if (e.path().extension() == ".osgt") return true;
    return false;
}

bool traceable(osg::Node* root, const std::string& path) {
    try {
        std::vector<std::string> warnings;
        extractScene(root, path, extractOptionsFor(RenderSettings{}), warnings);
        return true;
    } catch (const Error& e) {
        const std::string what = e.what();
        if (what.find("has no triangles to trace") == std::string::npos) throw;
        EXPECT_NE(what.find(path), std::string::npos) << "the refusal does not name the file: " << what;
        std::printf("note: passed over, nothing to trace: %s\n", what.c_str());
        return false;
    }
}

bool havePovray() {
    return std::system("command -v povray > /dev/null 2>&1") == 0;
}

int runSpecula(const std::string& args, std::string* output, const std::string& environment) {
    std::string cmd =
        (environment.empty() ? std::string() : "env " + environment + " ") + SPECULA_BINARY + " " + args + " 2>&1";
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

int runSpeculaSplit(const std::string& args, std::string* out, std::string* err) {
    char path[] = "/tmp/specula-stderr-XXXXXX";
    const int fd = mkstemp(path);
    if (fd < 0) return -1;
    close(fd);
    const std::string cmd = std::string(SPECULA_BINARY) + " " + args + " 2>" + shellQuote(path);
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) {
        std::remove(path);
        return -1;
    }
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
    const int status = pclose(p);
    if (out) *out = text;
    if (err) *err = readFileBytes(path);
    std::remove(path);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// ---- reference lighting ---------------------------------------------------

osg::Vec3d mul(const osg::Vec3d& a, const osg::Vec3d& b) {
    return {a.x() * b.x(), a.y() * b.y(), a.z() * b.z()};
}
osg::Vec3d unit(osg::Vec3d v) {
    v.normalize();
    return v;
}

osg::Vec3d referenceColor(osg::Vec3d p, osg::Vec3d n, osg::Vec3d eye, const RefSide& m, osg::Vec3d globalAmbient,
                          const std::vector<RefLight>& lights, bool blinn) {
    n = unit(n);
    osg::Vec3d v = unit(eye - p);
    osg::Vec3d c = m.emission + mul(globalAmbient, m.ambient);
    for (const RefLight& l : lights) {
        osg::Vec3d toL;
        double att = 1;
        if (l.position.w() == 0) {
            toL = unit(osg::Vec3d(l.position.x(), l.position.y(), l.position.z()));
        } else {
            osg::Vec3d lp(l.position.x() / l.position.w(), l.position.y() / l.position.w(),
                          l.position.z() / l.position.w());
            double d = (lp - p).length();
            toL = (lp - p) / d;
            att = 1.0 / (l.kc + l.kl * d + l.kq * d * d);
        }
        double spot = 1;
        if (l.cutoffDeg != 180) {
            double cosAngle = -toL * unit(l.spotDir);
            spot = cosAngle < std::cos(l.cutoffDeg * 3.14159265358979323846 / 180)
                       ? 0.0
                       : std::pow(std::max(cosAngle, 0.0), l.exponent);
        }
        double nl = n * toL;
        osg::Vec3d term = mul(l.ambient, m.ambient) + mul(l.diffuse, m.diffuse) * std::max(nl, 0.0);
        if (nl > 0) {
            double s;
            if (blinn) {
                s = n * unit(toL + v);
            } else {
                osg::Vec3d r = n * (2 * nl) - toL;
                s = r * v;
            }
            term += mul(l.specular, m.specular) * std::pow(std::max(s, 0.0), m.shininess);
        }
        c += term * (att * spot);
    }
    for (int i = 0; i < 3; ++i) c[i] = std::min(1.0, std::max(0.0, c[i]));
    return c;
}

// ---- TraceScene -----------------------------------------------------------

TraceScene::TraceScene(osg::Node* root, const RenderSettings& settings)
    : m_settings(settings),
      m_ps(prepareSceneGraph(root, "test-scene", m_settings)),
      m_tracer(std::make_unique<Tracer>(m_ps.scene, *m_ps.accel, m_settings)) {}

Vec3 TraceScene::pixel(int x, int y, TraceRecorder* rec) {
    return m_tracer->tracePixel(x, y, counts, rec);
}

Vec3 TraceScene::towards(Vec3 target, TraceRecorder* rec) {
    Ray ray;
    ray.origin = m_tracer->camera().eye();
    ray.dir = normalize(target - ray.origin);
    ++counts.primary;
    RayCone cone{0.f, m_tracer->camera().pixelSpread()};
    int id = rec ? rec->beginRay(-1, RayKind::Primary, ray, Vec3(1.f), m_settings.depth) : -1;
    return m_tracer->trace(ray, cone, m_settings.depth, counts, rec, id);
}

// ---- Recorder -------------------------------------------------------------

int Recorder::beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft) {
    RecordedRay r;
    r.parent = parent;
    r.kind = kind;
    r.ray = ray;
    r.weight = weight;
    r.depthLeft = depthLeft;
    rays.push_back(r);
    return int(rays.size()) - 1;
}
void Recorder::hit(int rayId, const Hit& hit, const SurfaceHit& sh) {
    rays.at(size_t(rayId)).hasHit = true;
    rays.at(size_t(rayId)).hit = hit;
    rays.at(size_t(rayId)).surface = sh;
}
void Recorder::light(int rayId, const LightTerm& term) {
    rays.at(size_t(rayId)).lights.push_back(term);
}
void Recorder::local(int rayId, const LocalTerms& terms) {
    rays.at(size_t(rayId)).hasLocal = true;
    rays.at(size_t(rayId)).local = terms;
}
void Recorder::endRay(int rayId, Vec3 color) {
    rays.at(size_t(rayId)).color = color;
}

// ---- files ----------------------------------------------------------------

TempDir::TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "specula-test-XXXXXX").string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed for " + tmpl);
    m_path = buf.data();
}

TempDir::~TempDir() {
    std::error_code ec;
    // Restore permissions a test may have removed so everything can be deleted.
    for (auto& e : std::filesystem::recursive_directory_iterator(m_path, ec))
        std::filesystem::permissions(e.path(), std::filesystem::perms::owner_all, std::filesystem::perm_options::add,
                                     ec);
    std::filesystem::remove_all(m_path, ec);
}

std::vector<std::string> TempDir::list() const {
    std::vector<std::string> names;
    for (auto& e : std::filesystem::directory_iterator(m_path)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

bool fileExists(const std::string& path) {
    std::error_code ec;
    return std::filesystem::exists(path, ec);
}

std::string readFileBytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

void writeFileBytes(const std::string& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) {
        if (c == '\'')
            q += "'\\''";
        else
            q += c;
    }
    return q + "'";
}

bool writeProxyScene(const std::string& path, const std::string& ref, float quadZ) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    root->addChild(geodeOf(makeQuad(-1, -1, 1, 1, quadZ).get(), "quad"));
    osg::ref_ptr<osg::ProxyNode> proxy = new osg::ProxyNode;
    proxy->setName("proxy");
    proxy->setFileName(0, ref);
    root->addChild(proxy);
    return osgDB::writeNodeFile(*root, path);
}

struct LoopbackListener::Impl {
    int fd = -1;
    std::atomic<bool> stop{false};
    std::atomic<int> connections{0};
    std::thread thread;
};

LoopbackListener::LoopbackListener() : m_impl(std::make_unique<Impl>()) {
    Impl& m = *m_impl;
    m.fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    int one = 1;
    ::setsockopt(m.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(m.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(m.fd, 16) != 0) return;
    socklen_t len = sizeof a;
    ::getsockname(m.fd, reinterpret_cast<sockaddr*>(&a), &len);
    m_port = ntohs(a.sin_port);
    m.thread = std::thread([&m] {
        while (!m.stop) {
            pollfd p{m.fd, POLLIN, 0};
            if (::poll(&p, 1, 50) <= 0) continue;
            int c = ::accept(m.fd, nullptr, nullptr);
            if (c < 0) continue;
            ++m.connections;
            // A minimal answer, so a client does not wait for one.
            const char reply[] = "HTTP/1.0 404 Not Found\r\nContent-Length: 0\r\n\r\n";
            (void)!::write(c, reply, sizeof reply - 1);
            ::close(c);
        }
    });
}

LoopbackListener::~LoopbackListener() {
    m_impl->stop = true;
    if (m_impl->thread.joinable()) m_impl->thread.join();
    if (m_impl->fd >= 0) ::close(m_impl->fd);
}

int LoopbackListener::connections() const {
    return m_impl->connections;
}

}  // namespace specula::test
