// The three accelerators agree: `none` (OSG's IntersectionVisitor),
// `kdtree` (the same after osg::KdTreeBuilder) and `embree` give the same
// image on every bundled scene and the same hit for the same ray; OSG's
// primitive numbering is mapped back to the right RenderScene triangle for
// every primitive-set kind; shadow rays honour castShadow per instance.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <osg/KdTree>
#include <osg/MatrixTransform>
#include <osgDB/Registry>
#include <osgUtil/IntersectionVisitor>
#include <osgUtil/LineSegmentIntersector>

#include "core/accel/osg_accel.h"
#include "core/scene/instancing.h"
#include "core/scene/loader.h"
#include "core/scene/scene_graph_map.h"
#include "tests/test_util.h"

using namespace specula;
namespace fs = std::filesystem;

namespace {

const AccelKind kAll[] = {AccelKind::Embree, AccelKind::KdTree, AccelKind::None};

/// scenes/*.osgt and the models in SPECULA_MODELS_DIR, which need OSG_FILE_PATH for their images.
std::vector<std::string> bundledScenes() {
    std::string models = fs::path(SPECULA_MODELS_DIR).lexically_normal().string();
    static bool pathSet = false;
    if (!pathSet) {
        pathSet = true;
        setenv("OSG_FILE_PATH", models.c_str(), 1);
        osgDB::Registry::instance()->getDataFilePathList().push_back(models);
    }
    std::vector<std::string> files;
    for (const std::string& dir : {test::sourcePath("scenes"), models}) {
        std::vector<std::string> here;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".osgt") here.push_back(e.path().string());
        std::sort(here.begin(), here.end());
        files.insert(files.end(), here.begin(), here.end());
    }
    return files;
}

/// Each bundled scene loaded once for the whole file (loading dominates these tests).
osg::Node* loaded(const std::string& path) {
    static std::map<std::string, osg::ref_ptr<osg::Node>> cache;
    osg::ref_ptr<osg::Node>& n = cache[path];
    if (!n) n = loadSceneFile(path);
    return n.get();
}

RenderSettings settingsFor(AccelKind accel, int w, int h, int threads = 2) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.threads = threads;
    s.accel = accel;
    return s;
}

Image renderWith(osg::Node* root, const std::string& name, const RenderSettings& s, uint64_t* unmapped = nullptr) {
    PreparedScene ps = prepareSceneGraph(root, name, s);
    ThreadPool pool(s.threads);
    RenderOutcome r = renderPrepared(ps, s, pool);
    if (unmapped) {
        auto* osgAccel = dynamic_cast<const OsgAccelerator*>(ps.accel.get());
        *unmapped = osgAccel ? osgAccel->unmappedHits() : 0;
    }
    return r.image;
}

/// Pixels whose 8-bit value differs by more than one step in some channel.
int differingPixels(const Image& a, const Image& b, int* firstX = nullptr, int* firstY = nullptr) {
    int n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const Vec3 &p = a.at(x, y), &q = b.at(x, y);
            bool differs = false;
            for (int c = 0; c < 3; ++c) differs |= std::abs(test::byteOf(p[c]) - test::byteOf(q[c])) > 1;
            if (differs && n++ == 0 && firstX) {
                *firstX = x;
                *firstY = y;
            }
        }
    return n;
}

/// A node carrying a Photorealism flag in its description list.
void flag(osg::Node* n, const std::string& text) {
    n->addDescription("Photorealism: Material." + text);
}

}  // namespace

// Tolerance: every pixel within one 8-bit step (the OSG paths recompute the
// barycentrics in double, Embree in float), except at most 0.2% of the
// pixels (and at least 2 are allowed), where a primary or shadow ray meets
// a triangle edge or a corner and the intersectors break the tie differently.
// At 96x57 the bundled scenes show 0-2 such pixels.
TEST(Accel, SameImageOnEveryBundledScene) {
    std::vector<std::string> scenes = bundledScenes();
    ASSERT_GE(scenes.size(), 5u) << "expected scenes/*.osgt and the shared models";
    for (const std::string& path : scenes) {
        SCOPED_TRACE(path);
        osg::Node* root = loaded(path);
        if (!test::traceable(root, path)) continue;
        Image reference = renderWith(root, path, settingsFor(AccelKind::Embree, 96, 57));
        for (AccelKind k : {AccelKind::KdTree, AccelKind::None}) {
            uint64_t unmapped = 0;
            Image img = renderWith(root, path, settingsFor(k, 96, 57), &unmapped);
            int x = -1, y = -1;
            int bad = differingPixels(reference, img, &x, &y);
            int allowed = std::max(2, int(0.002 * 96 * 57));
            EXPECT_LE(bad, allowed) << toString(k) << " differs from embree in " << bad << " pixels, first at (" << x
                                    << ", " << y << ")";
            EXPECT_EQ(unmapped, 0u) << toString(k) << ": OSG hits the primitive table could not place";
        }
    }
    // The model half: a skip that says so without the models, a failure in CI.
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(),
                            "no shared models at " SPECULA_MODELS_DIR ": only scenes/*.osgt were checked");
}

TEST(Accel, PacketsAnswerAsSingleRaysDoEvenAtTheSceneBox) {
    // Every accelerator's packet path against its single-ray path, for
    // primary rays over the image and for rays aimed from outside at the
    // triangles that touch the scene's box (where Embree's packet path
    // decides without Embree that a packet misses the box), in packets that
    // mix such rays with rays into the sky. Embree's 8-wide and single-ray
    // kernels are separate code: the same triangle, t within 1e-5 relative.
    for (const std::string& path : bundledScenes()) {
        SCOPED_TRACE(path);
        if (!test::traceable(loaded(path), path)) continue;
        RenderSettings s = settingsFor(AccelKind::Embree, 48, 32);
        s.instancing = InstancingMode::Off;  // aims at the flattened triangles (instanced packets: instancing_test.cpp)
        PreparedScene ps = prepareSceneGraph(loaded(path), path, s);
        const RenderScene& sc = ps.scene;
        Tracer tracer(sc, *ps.accel, s);
        std::vector<Ray> rays;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) rays.push_back(tracer.primaryRay(x, y));
        // The box, and the triangles with a vertex on one of its faces.
        Vec3 lo = sc.positions[0], hi = lo;
        for (const Vec3& p : sc.positions) {
            lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z)};
            hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z)};
        }
        const Vec3 mid = (lo + hi) * 0.5f;
        const float reach = length(hi - lo) + 1.f;
        int aimed = 0;
        for (uint32_t t = 0; t < sc.triangles.size() && aimed < 400; ++t) {
            const auto& tri = sc.triangles[t];
            bool onFace = false;
            for (uint32_t k : tri)
                for (int a = 0; a < 3; ++a) onFace |= sc.positions[k][a] == lo[a] || sc.positions[k][a] == hi[a];
            if (!onFace) continue;
            const Vec3 c = (sc.positions[tri[0]] + sc.positions[tri[1]] + sc.positions[tri[2]]) * (1.f / 3.f);
            // From outside the box, straight at the centroid, and from the
            // opposite side through the centre.
            Vec3 away = normalize(c - mid);
            if (!(length(c - mid) > 0.f)) away = Vec3(0, 0, 1);
            const Vec3 nt = normalize(
                cross(sc.positions[tri[1]] - sc.positions[tri[0]], sc.positions[tri[2]] - sc.positions[tri[0]]));
            // Not along the triangle's plane (a flat scene's box is flat, and
            // a finely cut floor's corner triangles lie in it): grazing rays
            // are ties between the kernels, not a test of the box, so such a
            // triangle is aimed at along its normal instead.
            if (std::fabs(dot(nt, away)) < 0.05f) away = dot(nt, away) < 0.f ? -nt : nt;
            bool pushed = false;  // a degenerate triangle gets no ray
            for (const Vec3& from : {c + away * reach, mid - away * reach}) {
                if (!(std::fabs(dot(nt, normalize(c - from))) >= 0.05f)) continue;
                pushed = true;
                Ray r;
                r.origin = from;
                r.dir = c - from;
                r.tfar = 2.f;  // the centroid is at t = 1
                rays.push_back(r);
                Ray sky = r;  // the same origin, turned away from the scene
                sky.dir = from - c;
                rays.push_back(sky);
            }
            aimed += pushed;
        }
        EXPECT_GT(aimed, 0);
        for (AccelKind k : kAll) {
            std::unique_ptr<Accelerator> accel = createAccelerator(k, sc, ps.graph.get());
            // Where the kernels differ, the hit one of them reports must be
            // a tie: within 1e-5 (barycentric) of an edge, or a ray grazing
            // the triangle's plane (|cos| < 1e-3), which ROBUST traversal
            // decides per kernel.
            auto tie = [&](const Ray& r, const Hit& h) {
                const auto& tri = sc.triangles[h.prim];
                const Vec3 n = normalize(
                    cross(sc.positions[tri[1]] - sc.positions[tri[0]], sc.positions[tri[2]] - sc.positions[tri[0]]));
                const bool grazing = std::fabs(dot(n, normalize(r.dir))) < 1e-3f;
                return grazing || std::fmin(std::fmin(h.u, h.v), 1.f - h.u - h.v) < 1e-5f;
            };
            int hits = 0, missedByPacket = 0, ties = 0, other = 0;
            for (size_t p0 = 0; p0 < rays.size(); p0 += Accelerator::kPacket) {
                const int n = int(std::min<size_t>(Accelerator::kPacket, rays.size() - p0));
                Hit packet[Accelerator::kPacket];
                bool found[Accelerator::kPacket];
                accel->intersectPacket(&rays[p0], packet, found, n);
                for (int i = 0; i < n; ++i) {
                    const Ray& r = rays[p0 + size_t(i)];
                    Hit single;
                    const bool hs = accel->intersect(r, single);
                    hits += hs;
                    if (hs && !found[i]) {
                        if (tie(r, single))
                            ++ties;
                        else
                            ++missedByPacket;
                    } else if (!hs && found[i]) {
                        ++(tie(r, packet[i]) ? ties : other);
                    } else if (hs && single.prim != packet[i].prim) {
                        const bool sameT = std::fabs(single.t - packet[i].t) <= 1e-5f * std::max(1.f, single.t);
                        ++(sameT || tie(r, single) || tie(r, packet[i]) ? ties : other);
                    } else if (hs) {
                        EXPECT_NEAR(single.t, packet[i].t, 1e-5f * std::max(1.f, single.t));
                    }
                }
            }
            SCOPED_TRACE(std::to_string(rays.size()) + " rays, " + std::to_string(hits) + " hits, " +
                         std::to_string(ties) + " ties");
            EXPECT_EQ(missedByPacket, 0) << toString(k);
            EXPECT_EQ(other, 0) << toString(k);
            EXPECT_LE(ties, hits * 5 / 100 + 1) << toString(k);
            EXPECT_GT(hits, aimed) << toString(k);
        }
    }
    // The model half: a skip that says so without the models, a failure in CI.
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(),
                            "no shared models at " SPECULA_MODELS_DIR ": only scenes/*.osgt were checked");
}

TEST(Accel, SameHitForTheSameRay) {
    // Primary rays over the image: hit or miss alike, and where both hit,
    // the same triangle (or, at an edge tie, the same t) and barycentrics.
    // Edge ties are the one tolerated difference: a ray whose hit lies within
    // 1e-5 (barycentric) of a triangle edge may be claimed by the neighbour,
    // or by neither (OSG's intersector is not watertight across a shared
    // edge); at most 3% of the hits may be such ties (the default scene has 3
    // of 176 at 40x24: its tiled floor puts many edges under pixel centres),
    // and no other ray may differ.
    auto onEdge = [](const Hit& h) { return std::fmin(std::fmin(h.u, h.v), 1.f - h.u - h.v) < 1e-5f; };
    for (const std::string& path : bundledScenes()) {
        SCOPED_TRACE(path);
        if (!test::traceable(loaded(path), path)) continue;
        RenderSettings s = settingsFor(AccelKind::Embree, 40, 24);
        s.instancing = InstancingMode::Off;  // one flattened scene for all three: the same triangle numbers
        PreparedScene em = prepareSceneGraph(loaded(path), path, s);
        Tracer tracer(em.scene, *em.accel, s);
        for (AccelKind k : {AccelKind::KdTree, AccelKind::None}) {
            std::unique_ptr<Accelerator> osgAccel = createAccelerator(k, em.scene, em.graph.get());
            int disagree = 0, hits = 0, edgeTies = 0;
            for (int y = 0; y < s.height; ++y)
                for (int x = 0; x < s.width; ++x) {
                    Ray ray = tracer.primaryRay(x, y);
                    Hit a, b;
                    bool ha = em.accel->intersect(ray, a), hb = osgAccel->intersect(ray, b);
                    hits += ha;
                    if (ha != hb) {
                        ++(onEdge(ha ? a : b) ? edgeTies : disagree);
                        continue;
                    }
                    if (!ha) continue;
                    if (a.prim == b.prim) {
                        EXPECT_NEAR(a.t, b.t, 1e-4f * std::max(1.f, a.t));
                        EXPECT_NEAR(a.u, b.u, 1e-3f);
                        EXPECT_NEAR(a.v, b.v, 1e-3f);
                    } else if (std::fabs(a.t - b.t) > 1e-4f * std::max(1.f, a.t)) {
                        ++(onEdge(a) || onEdge(b) ? edgeTies : disagree);  // a different surface
                    }
                }
            EXPECT_GT(hits, 0);
            EXPECT_EQ(disagree, 0) << toString(k);
            EXPECT_LE(edgeTies, hits * 3 / 100 + 1) << toString(k) << ": " << hits << " hits";
        }
    }
    // The model half: a skip that says so without the models, a failure in CI.
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(),
                            "no shared models at " SPECULA_MODELS_DIR ": only scenes/*.osgt were checked");
}

namespace {

/// One Geometry holding every primitive-set kind, side by side in z = 0,
/// each quad planar, so that a ray down through the centroid of any
/// extracted triangle hits exactly that triangle.
osg::ref_ptr<osg::Geometry> everyPrimitiveKind() {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto add = [&](float x, float y) {
        v->push_back({x, y, 0});
        return unsigned(v->size() - 1);
    };
    auto arrays = [&](GLenum mode, std::vector<std::pair<float, float>> pts) {
        unsigned first = unsigned(v->size());
        for (auto [x, y] : pts) add(x, y);
        g->addPrimitiveSet(new osg::DrawArrays(mode, first, unsigned(pts.size())));
    };
    arrays(GL_POINTS, {{-9, -9}, {-8, -9}});
    arrays(GL_TRIANGLES, {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {3, 0}, {3, 1}});
    arrays(GL_LINES, {{-9, -8}, {-8, -8}});
    arrays(GL_QUADS, {{4, 0}, {5, 0}, {5, 1}, {4, 1}, {6, 0}, {7.5f, 0}, {7, 1}, {6, 1.2f}});
    arrays(GL_TRIANGLE_STRIP, {{0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 2}, {2, 3.5f}});
    arrays(GL_TRIANGLE_FAN, {{4, 2.5f}, {5, 2}, {5.5f, 3}, {4.5f, 4}, {3.5f, 3.5f}});
    arrays(GL_POLYGON, {{6, 2}, {7, 2}, {7.5f, 3}, {6.5f, 3.8f}, {5.8f, 3}});
    arrays(GL_LINE_STRIP, {{-9, -7}, {-8, -7}, {-7, -7}});
    // Indexed sets over shared vertices.
    unsigned a = add(3, 5), b = add(4, 5), c = add(4, 6), d = add(3, 6), e = add(5, 5), f = add(5, 6);
    auto* quads = new osg::DrawElementsUShort(GL_QUADS);
    for (unsigned i : {a, b, c, d, b, e, f, c}) quads->push_back(i);
    g->addPrimitiveSet(quads);
    unsigned p = add(6, 5), q = add(7, 5), r = add(6.5f, 6), s = add(7.5f, 6);
    auto* strip = new osg::DrawElementsUInt(GL_TRIANGLE_STRIP);
    for (unsigned i : {p, q, r, s}) strip->push_back(i);
    g->addPrimitiveSet(strip);
    g->setVertexArray(v);
    auto* n = new osg::Vec3Array;
    n->push_back({0, 0, 1});
    g->setNormalArray(n, osg::Array::BIND_OVERALL);
    return g;
}

/// A quad strip on its own: OSG 3.6.5's kd-tree builder gets these wrong, so
/// the kdtree accelerator must leave such geometry to OSG's plain path.
osg::ref_ptr<osg::Geometry> quadStrip() {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (auto [x, y] :
         std::vector<std::pair<float, float>>{{0, 8}, {0, 9}, {1, 8}, {1, 9.2f}, {2, 8}, {2, 9}, {3, 8.1f}, {3, 9}})
        v->push_back({x, y, 0});
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUAD_STRIP, 0, 8));
    return g;
}

Vec3 centroid(const RenderScene& s, uint32_t t) {
    const auto& i = s.triangles[t];
    return (s.positions[i[0]] + s.positions[i[1]] + s.positions[i[2]]) * (1.f / 3.f);
}

}  // namespace

TEST(Accel, OsgPrimitivesMapToTheirTriangles) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(everyPrimitiveKind().get(), "kinds");
    geode->addDrawable(quadStrip());
    root->addChild(geode);
    RenderSettings s = settingsFor(AccelKind::Embree, 8, 8);
    PreparedScene ps = prepareSceneGraph(root.get(), "kinds", s);
    ASSERT_GE(ps.scene.triangleCount(), 20u);
    for (AccelKind k : kAll) {
        SCOPED_TRACE(toString(k));
        std::unique_ptr<Accelerator> accel = createAccelerator(k, ps.scene, ps.graph.get());
        for (uint32_t t = 0; t < ps.scene.triangleCount(); ++t) {
            Vec3 c = centroid(ps.scene, t);
            Ray ray;
            ray.origin = c + Vec3(0, 0, 2);
            ray.dir = {0, 0, -4};  // not unit: t is in units of |dir|, the plane is at t = 0.5
            Hit h;
            ASSERT_TRUE(accel->intersect(ray, h)) << "triangle " << t;
            EXPECT_EQ(h.prim, t);
            EXPECT_NEAR(h.t, 0.5f, 1e-6f);
            EXPECT_NEAR(h.u, 1.f / 3.f, 1e-5f);
            EXPECT_NEAR(h.v, 1.f / 3.f, 1e-5f);
        }
        if (auto* o = dynamic_cast<const OsgAccelerator*>(accel.get())) {
            EXPECT_EQ(o->unmappedHits(), 0u);
            if (k == AccelKind::KdTree) {
                EXPECT_EQ(o->kdTreeCount(), 1u) << "none for the quad strip";
            }
        }
    }
}

TEST(Accel, OsgNumbersPrimitivesItsOwnWay) {
    // Why core/accel/osg_accel.cpp keeps its own table: OSG 3.6's
    // LineSegmentIntersector counts points and lines and counts a quad once,
    // so its primitiveIndex is not extraction's triangle ordinal.
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    for (osg::Vec3 p : {osg::Vec3(-5, -5, 0), osg::Vec3(-4, -5, 0),                                      // 2 points
                        osg::Vec3(0, 0, 0), osg::Vec3(1, 0, 0), osg::Vec3(1, 1, 0), osg::Vec3(0, 1, 0),  // a quad
                        osg::Vec3(2, 0, 0), osg::Vec3(3, 0, 0), osg::Vec3(2, 1, 0)})                     // a triangle
        v->push_back(p);
    g->setVertexArray(v);
    g->addPrimitiveSet(new osg::DrawArrays(GL_POINTS, 0, 2));
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 2, 4));
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 6, 3));
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get());
    PreparedScene ps = prepareSceneGraph(geode.get(), "numbering", settingsFor(AccelKind::Embree, 8, 8));
    ASSERT_EQ(ps.scene.triangleCount(), 3u);  // the quad's two halves, then the triangle
    EXPECT_EQ(ps.scene.triangleSource[2].primitiveIndex, 2u);

    osg::ref_ptr<osgUtil::LineSegmentIntersector> lsi =
        new osgUtil::LineSegmentIntersector(osg::Vec3d(2.3, 0.3, 1), osg::Vec3d(2.3, 0.3, -1));
    osgUtil::IntersectionVisitor iv(lsi.get());
    geode->accept(iv);
    ASSERT_TRUE(lsi->containsIntersections());
    EXPECT_EQ(lsi->getFirstIntersection().primitiveIndex, 3u) << "2 points and 1 quad before it";

    std::unique_ptr<Accelerator> plain = createAccelerator(AccelKind::None, ps.scene, ps.graph.get());
    Ray ray;
    ray.origin = {2.3f, 0.3f, 1};
    ray.dir = {0, 0, -1};
    Hit h;
    ASSERT_TRUE(plain->intersect(ray, h));
    EXPECT_EQ(h.prim, 2u);
}

TEST(Accel, RespectsTnearTfarAndUnboundedRays) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(test::geodeOf(test::makeQuad(-1, -1, 1, 1, 0).get(), "quad"));
    PreparedScene ps = prepareSceneGraph(root.get(), "quad", settingsFor(AccelKind::Embree, 8, 8));
    for (AccelKind k : kAll) {
        SCOPED_TRACE(toString(k));
        std::unique_ptr<Accelerator> accel = createAccelerator(k, ps.scene, ps.graph.get());
        Ray ray;
        ray.origin = {0.2f, 0.1f, 5};
        ray.dir = {0, 0, -10};
        Hit h;
        ASSERT_TRUE(accel->intersect(ray, h));
        EXPECT_NEAR(h.t, 0.5f, 1e-6f);
        EXPECT_TRUE(accel->occluded(ray));
        ray.tfar = 0.45f;
        EXPECT_FALSE(accel->intersect(ray, h));
        EXPECT_FALSE(accel->occluded(ray));
        ray.tfar = 3.4e38f;
        ray.tnear = 0.55f;
        EXPECT_FALSE(accel->intersect(ray, h));
        EXPECT_FALSE(accel->occluded(ray));
        // An unbounded ray from far outside the scene's sphere.
        Ray far;
        far.origin = {0.3f, -0.2f, 1e5f};
        far.dir = {0, 0, -1};
        far.tfar = std::numeric_limits<float>::infinity();
        ASSERT_TRUE(accel->intersect(far, h));
        EXPECT_NEAR(h.t, 1e5f, 0.02f);
        EXPECT_TRUE(accel->occluded(far));
        // Pointing away, and a shadow ray that stops short of the quad.
        far.dir = {0, 0, 1};
        EXPECT_FALSE(accel->intersect(far, h));
        Ray shadow;
        shadow.origin = {0, 0, 3};
        shadow.dir = Vec3(0, 0, 1) - shadow.origin;  // towards a light at z = 1, above the quad
        shadow.tfar = 1.f - 1e-5f;
        EXPECT_FALSE(accel->occluded(shadow));
    }
}

TEST(Accel, ShadowRaysSkipNonCastingInstances) {
    // One quad drawable instanced twice; only the instance under "caster"
    // casts shadows. A floor below; shadow rays go up from the floor.
    osg::ref_ptr<osg::Geode> quad = test::geodeOf(test::makeQuad(-0.5f, -0.5f, 0.5f, 0.5f, 0).get(), "quad");
    osg::ref_ptr<osg::MatrixTransform> caster = new osg::MatrixTransform(osg::Matrix::translate(-2, 0, 2));
    osg::ref_ptr<osg::MatrixTransform> ghost = new osg::MatrixTransform(osg::Matrix::translate(2, 0, 2));
    caster->addChild(quad);
    ghost->addChild(quad);
    flag(ghost.get(), "castShadow 0");
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(caster);
    root->addChild(ghost);
    root->addChild(test::geodeOf(test::makeQuad(-5, -5, 5, 5, 0).get(), "floor"));
    for (AccelKind k : kAll) {
        SCOPED_TRACE(toString(k));
        // Embree traces the shared quad through two instances, the OSG paths flattened.
        PreparedScene ps = prepareSceneGraph(root.get(), "instances", settingsFor(k, 8, 8));
        ASSERT_EQ(ps.scene.drawables.size(), 3u);
        EXPECT_EQ(ps.scene.instances.size(), k == AccelKind::Embree ? 2u : 0u);
        const Accelerator* accel = ps.accel.get();
        auto shadowFrom = [&](float x) {
            Ray r;
            r.origin = {x, 0.1f, 0.001f};
            r.dir = Vec3(x, 0.1f, 10) - r.origin;
            r.tfar = 1.f - 1e-5f;
            return accel->occluded(r);
        };
        EXPECT_TRUE(shadowFrom(-2));
        EXPECT_FALSE(shadowFrom(2));
        EXPECT_FALSE(shadowFrom(0));
        // Closest-hit rays see both instances, each as its own record's triangle.
        for (float x : {-2.f, 2.f}) {
            Ray down;
            down.origin = {x, 0.2f, 5};
            down.dir = {0, 0, -1};
            Hit h;
            ASSERT_TRUE(accel->intersect(down, h));
            EXPECT_NEAR(h.t, 3.f, 1e-5f);
            const DrawableRecord& rec = ps.scene.drawables[hitDrawable(ps.scene, h.prim, h.instance)];
            EXPECT_EQ(ps.scene.materials[rec.material].castShadow, x < 0);
        }
    }
}

TEST(Accel, KdTreesAreBuiltOnceAndReleasedByTheLastUser) {
    PreparedScene ps = prepareSceneGraph(loaded(test::sourcePath("scenes/mirror-lights.osgt")), "mirror-lights",
                                         settingsFor(AccelKind::Embree, 8, 8));
    auto kdTrees = [&] {
        size_t n = 0;
        for (const auto& d : ps.graph->drawables) n += dynamic_cast<osg::KdTree*>(d.drawable->getShape()) != nullptr;
        return n;
    };
    ASSERT_EQ(kdTrees(), 0u);
    auto first = std::make_unique<OsgAccelerator>(ps.scene, ps.graph.get(), OsgAccelerator::Mode::KdTree);
    size_t built = kdTrees();
    EXPECT_GT(built, 0u);
    EXPECT_EQ(first->kdTreeCount(), built);
    auto second = std::make_unique<OsgAccelerator>(ps.scene, ps.graph.get(), OsgAccelerator::Mode::KdTree);
    EXPECT_EQ(second->kdTreeCount(), built);
    first.reset();
    EXPECT_EQ(kdTrees(), built) << "the second accelerator still uses them";
    Tracer tracer(ps.scene, *second, settingsFor(AccelKind::KdTree, 8, 8));
    Hit h;
    EXPECT_TRUE(second->intersect(tracer.primaryRay(4, 4), h));
    second.reset();
    EXPECT_EQ(kdTrees(), 0u) << "the graph is as it was";
}

TEST(Accel, OsgPathsGiveTheSameImageOnOneAndTwoThreads) {
    osg::Node* root = loaded(test::sourcePath("scenes/mirror-lights.osgt"));
    for (AccelKind k : {AccelKind::KdTree, AccelKind::None}) {
        Image one = renderWith(root, "mirror-lights", settingsFor(k, 64, 38, 1));
        Image two = renderWith(root, "mirror-lights", settingsFor(k, 64, 38, 2));
        for (size_t i = 0; i < one.pixels.size(); ++i) ASSERT_EQ(one.pixels[i], two.pixels[i]) << toString(k);
    }
}

TEST(Accel, CliRendersWithTheThesisAccelerator) {
    // The in-process tests cover every kind; this checks `--accel` reaches them.
    test::TempDir dir;
    std::string out;
    std::string png = dir.file("kdtree.png");
    int rc = test::runSpecula("render " + test::shellQuote(test::sourcePath("scenes/two-mirrors.osgt")) +
                                  " --width 24 --height 16 --accel kdtree --out " + test::shellQuote(png),
                              &out);
    EXPECT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("kdtree"), std::string::npos) << out;
    EXPECT_TRUE(test::fileExists(png));
}

TEST(Accel, OcclusionPacketsAnswerAsSingleRaysDo) {
    // Accelerator::occludedPacket, which the tracer hands a primary packet's
    // shadow rays to one light, against occluded() ray by ray, exactly: the
    // shadow rays from the primary hits to every light (a headlight where
    // the scene has none), and segments between triangles, in packets with
    // lanes switched off; and through a hit filter (every other triangle
    // rejected) against occludedFiltered.
    struct OddOnly final : HitFilter {
        bool accept(const Ray&, const Hit& h, const HitQuery&) const override { return h.prim % 2 == 1; }
    } oddOnly;
    const HitQuery filtered{&oddOnly, 0.f, 0.f, false};
    int instanced = 0;
    for (const std::string& path : bundledScenes())
        for (InstancingMode mode : {InstancingMode::Off, InstancingMode::Auto}) {
            SCOPED_TRACE(path + (mode == InstancingMode::Auto ? " (instanced)" : " (flattened)"));
            if (!test::traceable(loaded(path), path)) continue;
            RenderSettings s = settingsFor(AccelKind::Embree, 48, 32);
            s.instancing = mode;
            PreparedScene ps = prepareSceneGraph(loaded(path), path, s);
            const RenderScene& sc = ps.scene;
            // Flattened, one extraction serves every accelerator; instanced, only Embree traces it.
            if (mode == InstancingMode::Auto && sc.instances.empty()) continue;
            instanced += mode == InstancingMode::Auto;
            Tracer tracer(sc, *ps.accel, s);
            std::vector<Ray> rays;
            std::vector<Vec3> hitPoints;  // scene-frame, instanced surfaces included
            for (int y = 0; y < s.height; ++y)
                for (int x = 0; x < s.width; ++x) {
                    const Ray pr = tracer.primaryRay(x, y);
                    Hit h;
                    if (!ps.accel->intersect(pr, h)) continue;
                    const SurfaceHit sh = tracer.surfaceHit(pr, h);
                    hitPoints.push_back(sh.point.p);
                    for (const Light& light : sc.lights) {
                        Ray r;
                        const Vec3 towards = light.directional ? light.direction : light.position - sh.point.p;
                        r.origin = offsetRayOrigin(sh.point, sh.ng, towards);
                        r.dir = light.directional ? light.direction : light.position - r.origin;
                        r.tfar = light.directional ? std::numeric_limits<float>::infinity() : 1.f - 1e-5f;
                        rays.push_back(r);
                    }
                }
            uint32_t seed = 12345;
            auto next = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
            // Segments between primary hits, which cross instanced geometry as well as flat.
            for (int k = 0; k < 400 && hitPoints.size() > 1; ++k) {
                Ray r;
                r.origin = hitPoints[next() % hitPoints.size()];
                r.dir = hitPoints[next() % hitPoints.size()] - r.origin;
                r.tnear = 1e-3f;
                r.tfar = 1.f - 1e-3f;
                rays.push_back(r);
            }
            for (int k = 0; k < 800 && sc.triangleCount() > 0; ++k) {
                auto centroid = [&](uint32_t t) {
                    const auto& tri = sc.triangles[t];
                    return (sc.positions[tri[0]] + sc.positions[tri[1]] + sc.positions[tri[2]]) * (1.f / 3.f);
                };
                const Vec3 a = centroid(uint32_t(next() % sc.triangleCount()));
                const Vec3 b = centroid(uint32_t(next() % sc.triangleCount()));
                Ray r;
                r.origin = a;
                r.dir = b - a;
                r.tnear = 1e-3f;
                r.tfar = 1.f - 1e-3f;
                rays.push_back(r);
            }
            ASSERT_GT(rays.size(), 100u);
            for (AccelKind kind : kAll) {
                if (mode == InstancingMode::Auto && kind != AccelKind::Embree) continue;
                SCOPED_TRACE(toString(kind));
                std::unique_ptr<Accelerator> accel = createAccelerator(kind, sc, ps.graph.get());
                int blockedCount = 0, differ = 0, lanes = 0;
                for (const HitQuery* q : {static_cast<const HitQuery*>(nullptr), &filtered}) {
                    for (size_t p0 = 0; p0 < rays.size(); p0 += Accelerator::kPacket) {
                        const int n = int(std::min<size_t>(Accelerator::kPacket, rays.size() - p0));
                        bool active[Accelerator::kPacket], blocked[Accelerator::kPacket];
                        for (int i = 0; i < n; ++i) {
                            active[i] = (p0 / Accelerator::kPacket + size_t(i)) % 5 != 3;
                            blocked[i] = !active[i];  // must come back false
                        }
                        accel->occludedPacket(&rays[p0], active, blocked, n, q);
                        for (int i = 0; i < n; ++i) {
                            const Ray& r = rays[p0 + size_t(i)];
                            const bool single = active[i] && (q ? accel->occludedFiltered(r, *q) : accel->occluded(r));
                            differ += blocked[i] != single;
                            blockedCount += single;
                            lanes += active[i];
                        }
                    }
                }
                EXPECT_EQ(differ, 0) << "of " << lanes << " rays, " << blockedCount << " blocked";
                EXPECT_GT(blockedCount, 0);
                EXPECT_LT(blockedCount, lanes);
            }
        }
    SPECULA_REQUIRE_OR_SKIP(test::haveModels(),
                            "no shared models at " SPECULA_MODELS_DIR ": only scenes/*.osgt were checked");
    EXPECT_GT(instanced, 0) << "no shared model has shared geometry: the instanced pass checked nothing";
}
