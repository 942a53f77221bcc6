// osgText labels traced as GL draws them (docs/rendering-model.md, "Text"):
// generated labels over a plain back quad, their traced pixels checked
// against the glyph texture's own texels (text colour where the glyph's alpha
// is 1, the back quad where it is 0, the blend in between), a label that
// faces the screen at a size in pixels, and the GL comparison of a scene
// with labels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <osg/Geode>
#include <osgDB/WriteFile>
#include <osgText/Text>

#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/camera.h"
#include "core/render/renderer.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

const osg::Vec4 kTextColor(0.9f, 0.3f, 0.1f, 1.f);
const osg::Vec4 kBackColor(0.2f, 0.6f, 0.4f, 1.f);

osg::ref_ptr<osg::Geode> unlitQuad(float x0, float y0, float x1, float y1, float z, osg::Vec4 color) {
    osg::ref_ptr<osg::Geometry> g = test::makeQuad(x0, y0, x1, y1, z);
    test::setOverallColor(g.get(), color);
    osg::ref_ptr<osg::Geode> geode = test::geodeOf(g.get(), "back");
    test::setUnlit(geode.get());
    return geode;
}

/// The vertices and texture coordinates osgText draws (its public
/// ConstAttributeFunctor), in the text's own coordinates.
struct TextArrays : osg::Drawable::ConstAttributeFunctor {
    std::vector<osg::Vec3> v;
    std::vector<osg::Vec2> tc;
    using osg::Drawable::ConstAttributeFunctor::apply;
    void apply(osg::Drawable::AttributeType t, unsigned n, const osg::Vec3* p) override {
        if (t == osg::Drawable::VERTICES) v.assign(p, p + n);
    }
    void apply(osg::Drawable::AttributeType t, unsigned n, const osg::Vec2* p) override {
        if (t == osg::Drawable::TEXTURE_COORDS_0) tc.assign(p, p + n);
    }
};

/// GL's bilinear lookup (GL 2.1, 3.8.8) of an ALPHA image, CLAMP_TO_EDGE.
double bilinearAlpha(const osg::Image& im, double s, double t) {
    const double u = s * im.s() - 0.5, v = t * im.t() - 0.5;
    const int i0 = int(std::floor(u)), j0 = int(std::floor(v));
    const double a = u - i0, b = v - j0;
    auto texel = [&](int i, int j) {
        i = std::min(std::max(i, 0), im.s() - 1);
        j = std::min(std::max(j, 0), im.t() - 1);
        return *im.data(unsigned(i), unsigned(j)) / 255.0;
    };
    return (1 - a) * (1 - b) * texel(i0, j0) + a * (1 - b) * texel(i0 + 1, j0) + (1 - a) * b * texel(i0, j0 + 1) +
           a * b * texel(i0 + 1, j0 + 1);
}

}  // namespace

// A red-orange "H" in the XY plane over a green quad, blended with the
// viewer's default SRC_ALPHA / ONE_MINUS_SRC_ALPHA (the graph sets no
// BlendFunc; the text's state set turns GL_BLEND on), seen straight on and magnified (about 2.5
// pixels per texel, so GL's LINEAR magnification applies). Every pixel is
// predicted here from the ray through its centre, the glyph quad it meets
// (osgText's own vertices and texture coordinates), and the glyph
// texture's texels: alpha 1 gives the text colour, 0 the back quad (the
// shader's discard is the alpha test), and in between the blend.
TEST(TextLabel, GlyphPixelsFollowTheGlyphTexture) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(unlitQuad(-6, -6, 6, 6, -1, kBackColor));
    osg::ref_ptr<osgText::Text> text = new osgText::Text;
    text->setName("label");
    text->setText("H");
    text->setCharacterSize(3.f);
    text->setColor(kTextColor);
    text->setAlignment(osgText::TextBase::CENTER_CENTER);
    osg::ref_ptr<osg::Geode> labels = new osg::Geode;
    labels->setName("labels");
    labels->addDrawable(text.get());
    root->addChild(labels);

    RenderSettings s;
    s.width = s.height = 121;
    s.threads = 2;
    s.headlight = false;
    s.camera.eye = Vec3d{0, 0, 10};
    s.camera.center = Vec3d{0, 0, 0};
    s.camera.up = Vec3{0, 1, 0};
    PreparedScene ps = prepareSceneGraph(root.get(), "text", s);
    EXPECT_TRUE(ps.scene.notTraced.empty()) << ps.scene.notTraced[0].kind;
    ASSERT_GT(ps.scene.triangleCount(), 2u) << "the label's glyph quads are traced";
    ThreadPool pool(s.threads);
    const Image img = renderPrepared(ps, s, pool).image;
    const std::vector<uint8_t> px = toRGB8(img);

    TextArrays arrays;
    text->accept(arrays);
    ASSERT_EQ(arrays.v.size(), 4u);  // one glyph quad: top-left, bottom-left, bottom-right, top-right
    ASSERT_EQ(arrays.tc.size(), 4u);
    osg::Matrix toModel;
    text->computeMatrix(toModel, nullptr);
    const osg::Vec3 lo = arrays.v[1] * toModel, hi = arrays.v[3] * toModel;
    const osg::Vec2 tlo = arrays.tc[1], thi = arrays.tc[3];
    ASSERT_EQ(text->getTextureGlyphQuadMap().size(), 1u);
    const osg::Image& glyphs = *text->getTextureGlyphQuadMap().begin()->first->getImage();
    ASSERT_EQ(glyphs.getPixelFormat(), GLenum(GL_ALPHA));

    const PinholeCamera cam(ps.scene.camera, s.width, s.height);
    int stem = 0, clear = 0, half = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const Vec3 d = cam.direction(x + 0.5f, y + 0.5f);
            const Vec3 p = cam.eye() + d * (-cam.eye().z / d.z);  // on the label's plane z = 0
            double a = 0;
            if (p.x >= lo.x() && p.x <= hi.x() && p.y >= lo.y() && p.y <= hi.y()) {
                const double s01 = (p.x - lo.x()) / (hi.x() - lo.x()), t01 = (p.y - lo.y()) / (hi.y() - lo.y());
                a = bilinearAlpha(glyphs, tlo.x() + s01 * (thi.x() - tlo.x()), tlo.y() + t01 * (thi.y() - tlo.y()));
            }
            stem += a > 0.9;  // the default font's stems are one texel wide: bilinear alpha 1 only on their axis
            clear += a < 1e-9;
            half += a > 0.35 && a < 0.65;
            for (int c = 0; c < 3; ++c) {
                const double want = kTextColor[c] * a + kBackColor[c] * (1 - a);
                EXPECT_NEAR(px[3 * (size_t(y) * s.width + x) + c], 255 * want, 1.5)
                    << "pixel " << x << "," << y << " channel " << c << ", glyph alpha " << a;
            }
        }
    std::printf("[   info   ] %d stem, %d clear, %d half-covered pixels\n", stem, clear, half);
    EXPECT_GT(stem, 20) << "pixels inside the glyph's stems (alpha above 0.9)";
    EXPECT_GT(clear, 5000) << "pixels where the glyph texture is clear";
    EXPECT_GT(half, 10) << "pixels on a half-covered texel";
}

// AxisAlignment SCREEN with CharacterSizeMode SCREEN_COORDS, seen from an
// oblique camera: the glyph quad faces the camera (its edges are
// perpendicular to the view direction) and is as many pixels tall as its
// height in the text's coordinates, where one unit is one pixel.
TEST(TextLabel, ScreenAlignedLabelFacesTheCameraAtItsPixelSize) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(unlitQuad(-3, -3, 3, 3, 0, kBackColor));
    osg::ref_ptr<osgText::Text> text = new osgText::Text;
    text->setText("I");
    text->setCharacterSize(24.f);
    text->setAxisAlignment(osgText::TextBase::SCREEN);
    text->setCharacterSizeMode(osgText::TextBase::SCREEN_COORDS);
    text->setPosition(osg::Vec3(0.5f, 0.2f, 1.f));
    osg::ref_ptr<osg::Geode> labels = new osg::Geode;
    labels->addDrawable(text.get());
    root->addChild(labels);
    TextArrays arrays;
    text->accept(arrays);
    ASSERT_EQ(arrays.v.size(), 4u);
    const double localHeight = arrays.v[0].y() - arrays.v[1].y();

    RenderSettings s;
    s.width = 160;
    s.height = 120;
    s.camera.eye = Vec3d{4, -7, 5};
    s.camera.center = Vec3d{0, 0, 0.5};
    s.camera.up = Vec3{0, 0, 1};
    PreparedScene ps = prepareSceneGraph(root.get(), "screen-text", s);
    ASSERT_EQ(ps.scene.drawables.size(), 2u);
    const DrawableRecord& rec = ps.scene.drawables[1];
    ASSERT_EQ(rec.triangleCount, 2u);
    const auto& t0 = ps.scene.triangles[rec.firstTriangle];  // top-left, bottom-left, bottom-right
    const Vec3 tl = ps.scene.positions[t0[0]], bl = ps.scene.positions[t0[1]], br = ps.scene.positions[t0[2]];
    const PinholeCamera cam(ps.scene.camera, s.width, s.height);
    const Vec3 f = cam.forward();
    EXPECT_NEAR(dot(normalize(tl - bl), f), 0.0, 1e-4) << "the quad's vertical edge faces the camera";
    EXPECT_NEAR(dot(normalize(br - bl), f), 0.0, 1e-4) << "the quad's horizontal edge faces the camera";
    // Its height in pixels: world height over the pixel footprint at its depth.
    const float depth = dot(0.5f * (tl + bl) - cam.eye(), f);
    const double pixels = length(tl - bl) / (cam.pixelSpread() * depth);
    EXPECT_NEAR(pixels, localHeight, 0.01 * localHeight);
}

// compare-gl on a generated scene with labels (one in the XY plane, one
// facing the screen at a pixel size) over a lit quad, with no BlendFunc in
// the graph (the viewer's global one applies): OSG's own rendering against
// the traced one, and both draw the labels' colours on as many pixels.
TEST(TextLabel, AgreesWithGl) {
    if (std::getenv("SPECULA_NO_GL")) GTEST_SKIP() << "SPECULA_NO_GL: no GL under the leak checker";
    SPECULA_REQUIRE_OR_SKIP(SPECULA_TEST_HAVE_GUI, "this build has no GL renderer (SPECULA_BUILD_GUI=OFF)");
    test::TempDir dir;
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("root");
    root->addChild(test::geodeOf(test::makeQuad(-4, -3, 4, 3, -0.5f).get(), "floor"));
    osg::ref_ptr<osg::Geode> labels = new osg::Geode;
    labels->setName("labels");
    osg::ref_ptr<osgText::Text> plane = new osgText::Text;
    plane->setText("Specula");
    plane->setCharacterSize(1.6f);
    plane->setColor(osg::Vec4(0.9f, 0.2f, 0.1f, 1.f));
    plane->setAlignment(osgText::TextBase::CENTER_CENTER);
    plane->setPosition(osg::Vec3(0, 0.8f, 0));
    labels->addDrawable(plane.get());
    osg::ref_ptr<osgText::Text> screen = new osgText::Text;
    screen->setText("label");
    screen->setCharacterSize(40.f);
    screen->setCharacterSizeMode(osgText::TextBase::SCREEN_COORDS);
    screen->setAxisAlignment(osgText::TextBase::SCREEN);
    screen->setColor(osg::Vec4(0.1f, 0.2f, 0.9f, 1.f));
    screen->setPosition(osg::Vec3(-1.5f, -1.2f, 0));
    labels->addDrawable(screen.get());
    root->addChild(labels);
    const std::string scene = dir.file("labels.osgt"), prefix = dir.file("labels");
    ASSERT_TRUE(osgDB::writeNodeFile(*root, scene));
    std::string out;
    const int rc =
        test::runSpecula("compare-gl " + test::shellQuote(scene) +
                             " --width 320 --height 240 --threads 2 --json --eye 0,-1,9 --center 0,0,0 --out " +
                             test::shellQuote(prefix),
                         &out);
    ASSERT_EQ(rc, 0) << out;
    const size_t brace = out.find("\n{") != std::string::npos ? out.find("\n{") + 1 : out.find('{');
    ASSERT_NE(brace, std::string::npos) << out;
    const nlohmann::json j = nlohmann::json::parse(out.substr(brace));
    std::printf("[   info   ] labels: coverage mismatch %.3f%%, direct %s px (mean %.2f/255, %.2f%% > 48)\n",
                100 * j["coverage_mismatch"].get<double>(), j["direct_pixels"].dump().c_str(),
                j["direct_mean_abs_diff"].get<double>(), 100 * j["direct_share_over_48"].get<double>());
    EXPECT_EQ(out.find("not traced"), std::string::npos) << out;
    // The GL comparison's tightened tolerances (docs/testing.md); measured 0.000 %, 0.64/255, 0.02 %.
    EXPECT_LT(j["coverage_mismatch"].get<double>(), 0.003);
    EXPECT_GT(j["direct_pixels"].get<double>(), 1000);
    EXPECT_LT(j["direct_mean_abs_diff"].get<double>(), 3.0);
    EXPECT_LT(j["direct_share_over_48"].get<double>(), 0.01);
    // The labels' own pixels: red-orange and blue where each image shows text.
    const std::vector<uint8_t> gl = toRGB8(readImage(prefix + "-gl.png")),
                               tr = toRGB8(readImage(prefix + "-traced.png"));
    ASSERT_EQ(gl.size(), tr.size());
    auto count = [](const std::vector<uint8_t>& im, int channel) {
        int n = 0;
        for (size_t i = 0; i < im.size(); i += 3)
            n += im[i + channel] > 150 && im[i + (channel + 1) % 3] < 110 && im[i + (channel + 2) % 3] < 110;
        return n;
    };
    const int redGl = count(gl, 0), redTr = count(tr, 0), blueGl = count(gl, 2), blueTr = count(tr, 2);
    std::printf("[   info   ] text pixels: red %d GL, %d traced; blue %d GL, %d traced\n", redGl, redTr, blueGl,
                blueTr);
    EXPECT_GT(redGl, 1500);
    EXPECT_GT(blueGl, 300);
    EXPECT_NEAR(redTr, redGl, 0.05 * redGl);
    EXPECT_NEAR(blueTr, blueGl, 0.05 * blueGl);
}
