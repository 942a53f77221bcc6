// --texgen vertex: the view-dependent texgen modes evaluated at the vertices
// from the camera's eye and interpolated, as GL's vertex stage does, for
// camera rays only; the "differs from GL (texgen-per-hit)" warning that names
// coarse drawables under the default (docs/rendering-model.md, "Per hit, not
// per vertex"). The GL comparison is tests/gui/x_texgen_vertex_gl_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <osg/TexGen>
#include <osg/Texture2D>
#include <osgDB/WriteFile>

#include "core/render/texgen_difference.h"
#include "core/render/tracer.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

constexpr int kGrid = 32;

/// A kGrid x kGrid NEAREST texture whose texel (x, y) is ((x + 1/2) / kGrid,
/// (y + 1/2) / kGrid, 0.5): the colour names the texel.
osg::ref_ptr<osg::Texture2D> gridTexture() {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(kGrid, kGrid, 1, GL_RGB, GL_UNSIGNED_BYTE);
    for (int y = 0; y < kGrid; ++y)
        for (int x = 0; x < kGrid; ++x) {
            unsigned char* p = img->data(unsigned(x), unsigned(y));
            p[0] = (unsigned char)std::lround((x + 0.5) / kGrid * 255);
            p[1] = (unsigned char)std::lround((y + 0.5) / kGrid * 255);
            p[2] = 128;
        }
    osg::ref_ptr<osg::Texture2D> t = new osg::Texture2D(img.get());
    t->setFilter(osg::Texture::MIN_FILTER, osg::Texture::NEAREST);
    t->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
    t->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    t->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    return t;
}

/// The grid texel's index along one coordinate, or -1 within 5 % of a texel
/// of its edge (where float rounding may pick either).
int texelIndex(double c) {
    const double f = c * kGrid;
    const double frac = f - std::floor(f);
    if (frac < 0.05 || frac > 0.95) return -1;
    return std::clamp(int(std::floor(f)), 0, kGrid - 1);
}

/// An unlit quad over [-1, 1]^2 at z = 0, sphere-mapped with gridTexture (REPLACE).
osg::ref_ptr<osg::Geode> sphereMappedQuad() {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(-1, -1, 1, 1, 0);
    g->setTexCoordArray(0, nullptr);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "quad");
    test::setUnlit(geode.get());
    test::mapWithTexgen(geode->getOrCreateStateSet(), gridTexture().get(), osg::TexGen::SPHERE_MAP);
    return geode;
}

}  // namespace

// Seen head-on from (0, 0, 1), the quad's corners (+-1, +-1, 0) have eye-space
// u = (+-1, +-1, -1) / sqrt 3 and n = (0, 0, 1), so r = (+-1, +-1, 1) / sqrt 3
// and every corner has the same m = 2 sqrt(2/3 + (1/sqrt 3 + 1)^2): the
// corners' coordinates are 1/2 +- a with a = (1/sqrt 3) / m, affine in (x, y),
// so GL's interpolation gives s = 1/2 + a x, t = 1/2 + a y whichever diagonal
// splits the quad. Per hit, u at each point gives the true (non-affine) map.
TEST(TexgenVertex, SphereMapOnAQuadIsItsCornersCoordinatesInterpolated) {
    const int n = 48;
    RenderSettings s = test::topView(n);
    s.texgen = TexgenAt::Vertex;
    osg::ref_ptr<osg::Geode> quad = sphereMappedQuad();
    test::TraceScene vertex(quad.get(), s);
    s.texgen = TexgenAt::Hit;
    test::TraceScene hit(quad.get(), s);
    const double a = (1 / std::sqrt(3.0)) / (2 * std::sqrt(2.0 / 3 + std::pow(1 / std::sqrt(3.0) + 1, 2)));
    int checked = 0, apart = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double x = (i + 0.5) / n * 2 - 1, y = 1 - (j + 0.5) / n * 2;
            const int si = texelIndex(0.5 + a * x), ti = texelIndex(0.5 + a * y);
            const Vec3 got = vertex.pixel(i, j);
            if (si >= 0 && ti >= 0) {
                EXPECT_EQ(int(std::lround(got.x * 255)), int(std::lround((si + 0.5) / kGrid * 255)))
                    << "pixel " << i << "," << j;
                EXPECT_EQ(int(std::lround(got.y * 255)), int(std::lround((ti + 0.5) / kGrid * 255)))
                    << "pixel " << i << "," << j;
                ++checked;
            }
            const Vec3 other = hit.pixel(i, j);
            apart += std::fabs(other.x - got.x) + std::fabs(other.y - got.y) > 0.5f / kGrid;
        }
    EXPECT_GT(checked, n * n / 2);
    // Per hit the map bulges away from the affine one inside the quad: many
    // pixels read another texel.
    EXPECT_GT(apart, n * n / 10) << "per hit and per vertex should differ inside the quad";
    // The OSG accelerators' hits shade through the same code: the same image.
    for (AccelKind accel : {AccelKind::KdTree, AccelKind::None}) {
        RenderSettings o = s;
        o.texgen = TexgenAt::Vertex;
        o.accel = accel;
        test::TraceScene other(quad.get(), o);
        int differing = 0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) differing += !(other.pixel(i, j) == vertex.pixel(i, j));
        EXPECT_EQ(differing, 0) << toString(accel);
    }
}

// Only camera rays are evaluated at the vertices: GL draws no bounces, and a
// mirror's reflected rays keep the true reflection (the mirror image's eye
// frame) as under --texgen hit.
TEST(TexgenVertex, OnlyCameraRaysAreEvaluatedAtTheVertices) {
    RenderSettings s = test::topView(8);
    s.texgen = TexgenAt::Vertex;
    osg::ref_ptr<osg::Geode> quad = sphereMappedQuad();
    test::TraceScene ts(quad.get(), s);
    ASSERT_NE(ts.tracer().texgenEye(true), nullptr);
    EXPECT_EQ(*ts.tracer().texgenEye(true), Vec3(0, 0, 1)) << "the camera's eye";
    EXPECT_EQ(ts.tracer().texgenEye(false), nullptr);
    s.texgen = TexgenAt::Hit;
    test::TraceScene perHit(quad.get(), s);
    EXPECT_EQ(perHit.tracer().texgenEye(true), nullptr);
    // A scene without texgen pays nothing for the setting.
    s.texgen = TexgenAt::Vertex;
    osg::ref_ptr<osg::Geometry> plain = test::makeQuad(-1, -1, 1, 1, 0);
    test::TraceScene untextured(test::geodeOf(plain.get()).get(), s);
    EXPECT_EQ(untextured.tracer().texgenEye(true), nullptr);
}

// The warning names a coarse sphere- or cube-mapped ball under the default
// and nothing under --texgen vertex; a fine ball (64 x 32 cells) and a ball
// without texgen are not named.
TEST(TexgenVertex, CoarseTexgenIsNamedUnderHitOnly) {
    RenderSettings s = test::viewDownZ(128, 96);
    for (osg::TexGen::Mode mode : {osg::TexGen::SPHERE_MAP, osg::TexGen::REFLECTION_MAP}) {
        test::TraceScene coarse(test::texgenBall(mode).get(), s);
        const RenderScene& scene = coarse.scene();
        const double figure = texgenDifference(scene, scene.drawables.at(0), s.mip, s.width, s.height);
        EXPECT_GT(figure, kTexgenWarnAbove) << int(mode);
        const std::vector<std::string> w = texgenWarnings(scene, TexgenAt::Hit, s.mip, s.width, s.height);
        ASSERT_EQ(w.size(), 1u) << int(mode);
        EXPECT_NE(w[0].find("differs from GL (texgen-per-hit): 1 drawable's"), std::string::npos) << w[0];
        EXPECT_NE(w[0].find("ball"), std::string::npos) << w[0];
        EXPECT_NE(w[0].find("--texgen vertex"), std::string::npos) << w[0];
        EXPECT_TRUE(texgenWarnings(scene, TexgenAt::Vertex, s.mip, s.width, s.height).empty());
        // The render's own warnings carry it.
        bool carried = false;
        for (const std::string& line : coarse.warnings()) carried |= line.find("texgen-per-hit") != std::string::npos;
        EXPECT_TRUE(carried) << int(mode);

        test::TraceScene fine(test::texgenBall(mode, 64, 32).get(), s);
        const double fineFigure =
            texgenDifference(fine.scene(), fine.scene().drawables.at(0), s.mip, s.width, s.height);
        EXPECT_LT(fineFigure, kTexgenWarnAbove / 4) << int(mode);
        EXPECT_LT(fineFigure, figure / 8) << int(mode);
        EXPECT_TRUE(texgenWarnings(fine.scene(), TexgenAt::Hit, s.mip, s.width, s.height).empty());
    }
    osg::ref_ptr<osg::Geometry> plain = test::makeSphere({0, 0, 0}, 1.2f, 8, 4);
    test::TraceScene untextured(test::geodeOf(plain.get()).get(), s);
    EXPECT_EQ(texgenDifference(untextured.scene(), untextured.scene().drawables.at(0), s.mip, s.width, s.height), 0.0);
}

// The flag end to end: the CLI prints the warning under the default, not
// under --texgen vertex, and refuses a value it does not know.
TEST(TexgenVertex, TheCliFlagDrawsPerVertexAndSilencesTheWarning) {
    test::TempDir dir;
    const std::string scene = dir.file("ball.osgt");
    ASSERT_TRUE(osgDB::writeNodeFile(*test::texgenBall(osg::TexGen::SPHERE_MAP), scene));
    const std::string common = "render " + test::shellQuote(scene) + " --width 64 --height 48 --threads 1 --out ";
    std::string out, err;
    ASSERT_EQ(test::runSpeculaSplit(common + test::shellQuote(dir.file("hit.png")), &out, &err), 0) << err;
    EXPECT_NE(err.find("differs from GL (texgen-per-hit)"), std::string::npos) << err;
    ASSERT_EQ(test::runSpeculaSplit(common + test::shellQuote(dir.file("vertex.png")) + " --texgen vertex", &out, &err),
              0)
        << err;
    EXPECT_EQ(err.find("texgen-per-hit"), std::string::npos) << err;
    EXPECT_NE(test::readFileBytes(dir.file("hit.png")), test::readFileBytes(dir.file("vertex.png")));
    // info and inspect say it too, under the same settings.
    for (const std::string& verb : {"info " + test::shellQuote(scene) + " --width 64 --height 48",
                                    "inspect " + test::shellQuote(scene) + " --width 64 --height 48 --pixel 32,24"}) {
        ASSERT_EQ(test::runSpeculaSplit(verb, &out, &err), 0) << verb << ": " << err;
        EXPECT_NE((out + err).find("differs from GL (texgen-per-hit)"), std::string::npos) << verb;
        ASSERT_EQ(test::runSpeculaSplit(verb + " --texgen vertex", &out, &err), 0) << verb << ": " << err;
        EXPECT_EQ((out + err).find("texgen-per-hit"), std::string::npos) << verb;
    }
    EXPECT_NE(test::runSpeculaSplit(common + test::shellQuote(dir.file("bad.png")) + " --texgen pixel", &out, &err), 0);
    EXPECT_NE(err.find("--texgen: 'pixel' is not one of hit, vertex"), std::string::npos) << err;
    EXPECT_FALSE(test::fileExists(dir.file("bad.png")));
}
