// Mip-mapping from ray cones (core/render/texture_sampling.h): GL's level selection,
// the ray-cone level of detail against the formula, mirrors, anisotropy, and
// a checkerboard receding to the horizon against a 64-sample reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <osg/Texture2D>

#include "core/render/texture_sampling.h"
#include "tests/test_util.h"

using namespace specula;

namespace {

/// A texture whose level k is a constant (k / 10, 0, 0, 1), `levels` levels from 2^(levels-1) square.
Texture levelTexture(int levels, Filter mag = Filter::Linear) {
    auto pyr = std::make_shared<MipPyramid>();
    for (int k = 0; k < levels; ++k) {
        TextureLevel lv;
        lv.width = lv.height = 1 << (levels - 1 - k);
        lv.texels.assign(size_t(lv.width) * size_t(lv.height), Vec4{k / 10.f, 0, 0, 1});
        pyr->levels.push_back(lv);
    }
    Texture t;
    t.pyramid = pyr;
    t.magFilter = mag;
    return t;
}

using test::checkerImage;
using test::floorGeode;
using test::viewFrom;

/// The lod the tracer reported for the first textured hit of a recorded trace.
bool texturedLod(const test::Recorder& rec, float& lod, float& footprint) {
    for (const auto& r : rec.rays)
        if (r.hasLocal && r.local.textured) {
            lod = r.local.lod;
            footprint = r.local.footprint;
            return true;
        }
    return false;
}

}  // namespace

// ---- GL level selection -------------------------------------------------------

TEST(TextureMip, LevelSelectionFollowsGl) {
    Texture t = levelTexture(5);  // 16x16 .. 1x1, level k = k / 10
    // Trilinear: floor(lambda) and the next, blended by frac(lambda).
    EXPECT_NEAR(t.sample({.5f, .5f}, 1.25f, Filter::Linear, MipFilter::Linear).x, 0.75f * .1f + 0.25f * .2f, 1e-6f);
    EXPECT_NEAR(t.sample({.5f, .5f}, 3.5f, Filter::Linear, MipFilter::Linear).x, 0.35f, 1e-6f);
    EXPECT_NEAR(t.sample({.5f, .5f}, 9.f, Filter::Linear, MipFilter::Linear).x, 0.4f, 1e-6f);  // clamps to q = 4
    // Nearest level: 0 up to lambda 1/2, then ceil(lambda + 1/2) - 1.
    EXPECT_NEAR(t.sample({.5f, .5f}, 0.4f, Filter::Linear, MipFilter::Nearest).x, 0.f, 1e-6f);
    EXPECT_NEAR(t.sample({.5f, .5f}, 0.6f, Filter::Linear, MipFilter::Nearest).x, 0.1f, 1e-6f);
    EXPECT_NEAR(t.sample({.5f, .5f}, 1.49f, Filter::Linear, MipFilter::Nearest).x, 0.1f, 1e-6f);
    EXPECT_NEAR(t.sample({.5f, .5f}, 1.51f, Filter::Linear, MipFilter::Nearest).x, 0.2f, 1e-6f);
    // No mip filter: level 0 however far.
    EXPECT_NEAR(t.sample({.5f, .5f}, 3.f, Filter::Linear, MipFilter::None).x, 0.f, 1e-6f);
    // Magnification below lambda c; NaN falls there too.
    int level = -1;
    EXPECT_NEAR(t.sample({.5f, .5f}, -2.f, Filter::Linear, MipFilter::Linear, &level).x, 0.f, 1e-6f);
    EXPECT_EQ(level, 0);
    EXPECT_NEAR(t.sample({.5f, .5f}, std::nanf(""), Filter::Linear, MipFilter::Linear).x, 0.f, 1e-6f);
    // LOD bias and max LOD.
    t.lodBias = 1.f;
    EXPECT_NEAR(t.sample({.5f, .5f}, 1.25f, Filter::Linear, MipFilter::Linear).x, 0.75f * .2f + 0.25f * .3f, 1e-6f);
    t.lodBias = 0.f;
    t.maxLod = 2.f;
    EXPECT_NEAR(t.sample({.5f, .5f}, 3.5f, Filter::Linear, MipFilter::Linear).x, 0.2f, 1e-6f);
}

TEST(TextureMip, SwitchOverPointCIsHalfForLinearMagWithNearestMipmap) {
    // GL 2.1: c = 0.5 for mag LINEAR with NEAREST_MIPMAP_*. A 2x1 level 0 with texels 0 and 1:
    // the mag filter (LINEAR) blends them at the centre, the min filter (NEAREST) does not.
    auto pyr = std::make_shared<MipPyramid>();
    TextureLevel l0;
    l0.width = 2, l0.height = 1;
    l0.texels = {{0, 0, 0, 1}, {1, 0, 0, 1}};
    TextureLevel l1;
    l1.width = 1, l1.height = 1;
    l1.texels = {{0.5f, 0, 0, 1}};
    pyr->levels = {l0, l1};
    Texture t;
    t.pyramid = pyr;
    t.magFilter = Filter::Linear;
    const Vec2 uv{0.5f, 0.5f};
    EXPECT_NEAR(t.sample(uv, 0.3f, Filter::Nearest, MipFilter::Nearest).x, 0.5f, 1e-6f);  // lambda <= c: LINEAR mag
    EXPECT_NEAR(t.sample(uv, 0.3f, Filter::Nearest, MipFilter::None).x, 1.f, 1e-6f);      // c = 0: NEAREST min
}

// ---- the ray-cone level of detail ---------------------------------------------

namespace {

// A 40 x 40 floor, uv = 4 repeats per unit, a 16x16 texture: 64 texels per unit.
constexpr float kTexelsPerUnit = 64.f;

osg::ref_ptr<osg::Geode> standardFloor() {
    return floorGeode(-20, -20, 20, 20, 4, 4, checkerImage(16, 4).get());
}

float pixelSpread(int size) {
    return 2.f * std::tan(15.f * 3.14159265358979f / 180.f) / float(size);
}

}  // namespace

TEST(TextureMip, HeadOnLodIsLog2OfTheConeWidthInTexels) {
    osg::ref_ptr<osg::Geode> floor = standardFloor();
    test::TraceScene ts(floor.get(), viewFrom({0, 0, 8}, {0, 0, 0}, {0, 1, 0}, 64, MipMode::Trilinear));
    test::Recorder rec;
    ts.towards({0.3f, 0.2f, 0}, &rec);
    float lod = 0, width = 0;
    ASSERT_TRUE(texturedLod(rec, lod, width));
    const float t = rec.rays[0].hit.t;
    // Straight down onto a flat floor: W = spread * t, cos theta ~ 1 (the target is near the centre).
    const float cosT = 8.f / t;
    EXPECT_NEAR(width, pixelSpread(64) * t, 1e-5f);
    EXPECT_NEAR(lod, std::log2(pixelSpread(64) * t / cosT * kTexelsPerUnit), 1e-3f);
}

TEST(TextureMip, MirrorSelectsTheLevelOfTheWholePathLength) {
    // Eye at height 2 looking along +x at a 45-degree mirror 6 units away, which sends the ray
    // straight down onto the floor: 6 + 2 = 8 units in all. Seen directly from 8 units up, the
    // same floor must get the same level.
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->addChild(standardFloor());
    const osg::Vec3 c(6, 0, 2), s1(0, 1, 0), s2 = osg::Vec3(1, 0, -1) / std::sqrt(2.f);
    const osg::Vec3 n = s1 ^ s2;  // (-1, 0, -1) / sqrt 2: faces the eye and the floor
    osg::ref_ptr<osg::Geode> mirror =
        test::geodeOf(test::makeQuad4(c - s1 - s2, c + s1 - s2, c + s1 + s2, c - s1 + s2, n).get(), "mirror");
    mirror->addDescription("Photorealism: Material.reflectiveColor 1 1 1");
    root->addChild(mirror);

    test::TraceScene viaMirror(root.get(), viewFrom({0, 0, 2}, {6, 0, 2}, {0, 0, 1}, 64, MipMode::Trilinear));
    test::Recorder rm;
    viaMirror.towards({6, 0, 2}, &rm);
    float lodMirror = 0, widthMirror = 0;
    ASSERT_TRUE(texturedLod(rm, lodMirror, widthMirror));
    ASSERT_GE(rm.rays.size(), 2u);
    EXPECT_EQ(rm.rays[1].kind, RayKind::Reflection);

    test::TraceScene direct(root.get(), viewFrom({-6, 0, 8}, {-6, 0, 0}, {1, 0, 0}, 64, MipMode::Trilinear));
    test::Recorder rd;
    direct.towards({-6, 0, 0}, &rd);
    float lodDirect = 0, widthDirect = 0;
    ASSERT_TRUE(texturedLod(rd, lodDirect, widthDirect));

    EXPECT_NEAR(widthMirror, widthDirect, 1e-5f);
    EXPECT_NEAR(lodMirror, lodDirect, 1e-3f);
    const float expected = std::log2(pixelSpread(64) * 8.f * kTexelsPerUnit);  // ~ 2.1
    EXPECT_NEAR(lodMirror, expected, 1e-3f);
    // Two levels above what the mirror-to-floor leg alone (2 units) would give.
    EXPECT_NEAR(lodMirror - std::log2(pixelSpread(64) * 2.f * kTexelsPerUnit), 2.f, 1e-3f);
}

TEST(TextureMip, AnisoTapsAlongTheTiltedFootprint) {
    osg::ref_ptr<osg::Geode> floor = standardFloor();
    // 60 degrees from the normal: the footprint is twice as long as it is wide.
    const float d = 8.f, th = 60.f * 3.14159265358979f / 180.f;
    const Vec3 eye{0, -d * std::sin(th), d * std::cos(th)};
    test::TraceScene ts(floor.get(), viewFrom(eye, {0, 0, 0}, {0, 0, 1}, 64, MipMode::Aniso));
    test::Recorder rec;
    ts.towards({0, 0, 0}, &rec);
    ASSERT_TRUE(rec.rays[0].hasHit);
    const SurfaceHit& sh = rec.rays[0].surface;
    const float w = pixelSpread(64) * rec.rays[0].hit.t;
    TextureLookupInfo aniso, tri;
    sampleTexture(ts.scene(), sh, w, rec.rays[0].ray.dir, MipMode::Aniso, &aniso);
    sampleTexture(ts.scene(), sh, w, rec.rays[0].ray.dir, MipMode::Trilinear, &tri);
    EXPECT_NEAR(aniso.anisotropy, 2.f, 1e-3f);
    EXPECT_EQ(aniso.taps, 2);
    // Each tap filters the minor axis W: the head-on level; trilinear takes the major axis 2W.
    EXPECT_NEAR(aniso.lod, std::log2(w * kTexelsPerUnit), 1e-3f);
    EXPECT_NEAR(tri.lod, std::log2(2.f * w * kTexelsPerUnit), 1e-3f);
    // The recorder saw the tracer's own lookup in aniso mode.
    float lod = 0, width = 0;
    ASSERT_TRUE(texturedLod(rec, lod, width));
    EXPECT_NEAR(lod, aniso.lod, 1e-5f);
}

TEST(TextureMip, AnisoSeesAStretchedUvMapHeadOn) {
    // uv stretched 2:1 (s runs twice as fast as t): a round footprint head-on covers twice as
    // many texels along s. The ellipse comes out of the uv Jacobian, not the view.
    osg::ref_ptr<osg::Geode> floor = floorGeode(-20, -20, 20, 20, 4, 2, checkerImage(16, 4).get());
    test::TraceScene ts(floor.get(), viewFrom({0, 0, 8}, {0, 0, 0}, {0, 1, 0}, 64, MipMode::Aniso));
    test::Recorder rec;
    ts.towards({0, 0, 0}, &rec);
    ASSERT_TRUE(rec.rays[0].hasHit);
    const float w = pixelSpread(64) * rec.rays[0].hit.t;
    TextureLookupInfo info;
    sampleTexture(ts.scene(), rec.rays[0].surface, w, rec.rays[0].ray.dir, MipMode::Aniso, &info);
    EXPECT_NEAR(info.anisotropy, 2.f, 1e-3f);
    EXPECT_EQ(info.taps, 2);
    EXPECT_NEAR(info.lod, std::log2(w * 32.f), 1e-3f);  // minor axis: 32 texels per unit along t
}

namespace {

/// A 16x16 RGB image of fixed pseudo-random bytes: every texel differs from its
/// neighbours, so a bilinear lookup moves with any shift of its position.
osg::ref_ptr<osg::Image> noiseImage() {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(16, 16, 1, GL_RGB, GL_UNSIGNED_BYTE);
    img->setInternalTextureFormat(GL_RGB);
    uint32_t x = 12345;
    for (int t = 0; t < 16; ++t)
        for (int s = 0; s < 16; ++s)
            for (int c = 0; c < 3; ++c) {
                x = x * 1664525u + 1013904223u;  // Numerical Recipes' LCG
                img->data(s, t)[c] = (unsigned char)(x >> 24);
            }
    return img;
}

/// GL 2.1's LINEAR filter on a REPEAT-wrapped level (section 3.8.8), written out
/// here in double: texel centres at (i + 0.5) / size.
osg::Vec3d bilinearRepeat(const TextureLevel& lv, double u, double v) {
    const double x = u * lv.width - 0.5, y = v * lv.height - 0.5;
    const double x0 = std::floor(x), y0 = std::floor(y), a = x - x0, b = y - y0;
    auto texel = [&](double i, double j) {
        const int s = int(((long(i) % lv.width) + lv.width) % lv.width);
        const int t = int(((long(j) % lv.height) + lv.height) % lv.height);
        const Vec4& c = lv.texels[size_t(t) * size_t(lv.width) + size_t(s)];
        return osg::Vec3d(c.x, c.y, c.z);
    };
    return texel(x0, y0) * ((1 - a) * (1 - b)) + texel(x0 + 1, y0) * (a * (1 - b)) + texel(x0, y0 + 1) * ((1 - a) * b) +
           texel(x0 + 1, y0 + 1) * (a * b);
}

/// The mean of bilinear lookups at centre + major * ((k + 0.5) / n - 0.5), k < n (uv units).
osg::Vec3d tapMean(const TextureLevel& lv, osg::Vec2d centre, osg::Vec2d major, int n) {
    osg::Vec3d sum;
    for (int k = 0; k < n; ++k) {
        const double f = (k + 0.5) / n - 0.5;
        sum += bilinearRepeat(lv, centre.x() + major.x() * f, centre.y() + major.y() * f);
    }
    return sum / n;
}

double maxAbs(osg::Vec3d d) {
    return std::max({std::fabs(d.x()), std::fabs(d.y()), std::fabs(d.z())});
}

}  // namespace

TEST(TextureMip, AnisoTapPositionsAlongTheMajorAxis) {
    // One texel per world unit (uv = xy / 16 on a 16-texel texture). The view comes
    // in along the diagonal x = y, tilted so that 1 / cos(theta) = 3.5: the footprint
    // of a cone of width W is W across and 3.5 W along the diagonal, so aniso takes
    // ceil(3.5) = 4 taps spread over the 3.5 W long axis, each at lambda = log2(3.5 W / 4).
    // W = 0.8 texel keeps lambda below 0, so every tap is a LINEAR magnification lookup on
    // level 0 and the expected colour is four bilinear lookups written out here.
    osg::ref_ptr<osg::Image> img = noiseImage();
    osg::ref_ptr<osg::Geode> floor = floorGeode(-20, -20, 20, 20, 1.f / 16, 1.f / 16, img.get());
    const double cosT = 1 / 3.5, sinT = std::sqrt(1 - cosT * cosT), d = 6;
    const Vec3 target{8.3f, 7.9f, 0};  // uv near (0.52, 0.49), away from any texel centre
    const Vec3 eye =
        target + Vec3(float(-d * sinT / std::sqrt(2.0)), float(-d * sinT / std::sqrt(2.0)), float(d * cosT));
    test::TraceScene ts(floor.get(), viewFrom(eye, target, {0, 0, 1}, 64, MipMode::Aniso));
    test::Recorder rec;
    ts.towards(target, &rec);
    ASSERT_TRUE(rec.rays[0].hasHit);
    const SurfaceHit& sh = rec.rays[0].surface;
    const Vec3 dir = rec.rays[0].ray.dir;
    const float w = 0.8f;
    TextureLookupInfo info;
    const Vec4 got = sampleTexture(ts.scene(), sh, w, dir, MipMode::Aniso, &info);
    ASSERT_EQ(info.taps, 4);
    EXPECT_NEAR(info.anisotropy, 3.5f, 1e-3f);
    ASSERT_LT(info.lod, 0.f) << "the taps must be magnified lookups for the expected values below";
    EXPECT_NEAR(info.lod, std::log2(3.5 * 0.8 / 4), 1e-3);

    // The major axis: the ray's direction projected into the floor, W / cos(theta) long, in uv.
    const double dz = std::fabs(dir.z), len = std::hypot(double(dir.x), double(dir.y));
    const double along = w / dz / 16;  // world units -> uv (one texel per unit, 16 texels)
    const osg::Vec2d major(dir.x / len * along, dir.y / len * along);
    const osg::Vec2d minor(-major.y() / 3.5, major.x() / 3.5);
    const osg::Vec2d centre(sh.uv.x, sh.uv.y);
    const TextureLevel& lv = ts.scene().textures[size_t(sh.material->texture)].level(0);
    const osg::Vec3d want = tapMean(lv, centre, major, 4);
    const osg::Vec3d have(got.x, got.y, got.z);
    EXPECT_LT(maxAbs(have - want), 2e-5) << "got (" << got.x << ", " << got.y << ", " << got.z << "), want ("
                                         << want.x() << ", " << want.y() << ", " << want.z() << ")";

    // The expected value tells tap placements apart: all taps at the centre, spread
    // along the minor axis, over half or twice the length, or shifted by half a step.
    const double wrongs[] = {
        maxAbs(want - bilinearRepeat(lv, centre.x(), centre.y())),
        maxAbs(want - tapMean(lv, centre, minor * 3.5, 4)),
        maxAbs(want - tapMean(lv, centre, major * 0.5, 4)),
        maxAbs(want - tapMean(lv, centre, major * 2.0, 4)),
        maxAbs(want - tapMean(lv, centre + major * (0.5 / 4), major, 4)),
    };
    for (double e : wrongs) EXPECT_GT(e, 5e-3);
}

// ---- the checkerboard to the horizon -------------------------------------------

namespace {

double rmse(const Image& a, const Image& b) {
    double sum = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        Vec3 d = a.pixels[i] - b.pixels[i];
        sum += double(dot(d, d));
    }
    return std::sqrt(sum / double(3 * a.pixels.size()));
}

/// A deterministic hash of (x, y, k) to [0, 1).
float jitter(uint32_t x, uint32_t y, uint32_t k) {
    uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ k * 0xcb1ab31fu;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return float(h >> 8) * (1.f / 16777216.f);
}

}  // namespace

TEST(TextureMip, CheckerboardToTheHorizonFiltersBetterWithEachMode) {
    // 512 x 512 (per the issue). A 2000-unit floor, one 64x64 repeat per unit (4x4 squares of
    // 16 texels), eye 1 unit up looking slightly down, 60-degree field of view.
    const int size = 512;
    osg::ref_ptr<osg::Geode> floor = floorGeode(-1000, -1, 1000, 2000, 1, 1, checkerImage(64, 16).get());
    RenderSettings s = viewFrom({0, 0, 1}, {0, 10, -1}, {0, 0, 1}, size, MipMode::Off);
    s.camera.fovyDeg = 60;
    s.threads = 0;
    s.depth = 0;
    PreparedScene ps = prepareSceneGraph(floor.get(), "checkerboard", s);
    ThreadPool pool(s.threads);

    // Reference: 8 x 8 jittered samples per pixel at level 0 (mip off), each with its own cone.
    Image ref(size, size);
    {
        Tracer tracer(ps.scene, *ps.accel, s);
        const float spread = tracer.camera().pixelSpread() / 8.f;
        pool.parallelFor(size_t(size), [&](size_t row, int) {
            RayCounts counts;
            const int y = int(row);
            for (int x = 0; x < size; ++x) {
                Vec3 sum(0.f);
                for (int j = 0; j < 8; ++j)
                    for (int i = 0; i < 8; ++i) {
                        const uint32_t k = uint32_t(j * 8 + i);
                        Ray ray;
                        ray.origin = tracer.camera().eye();
                        ray.dir = tracer.camera().direction(float(x) + (float(i) + jitter(x, y, 2 * k)) / 8.f,
                                                            float(y) + (float(j) + jitter(x, y, 2 * k + 1)) / 8.f);
                        sum += tracer.trace(ray, RayCone{0.f, spread}, 0, counts);
                    }
                ref.at(x, y) = sum * (1.f / 64.f);
            }
        });
    }
    double err[4];
    const MipMode modes[4] = {MipMode::Off, MipMode::Nearest, MipMode::Trilinear, MipMode::Aniso};
    for (int m = 0; m < 4; ++m) {
        RenderSettings sm = s;
        sm.mip = modes[m];
        err[m] = rmse(renderPrepared(ps, sm, pool).image, ref);
    }
    std::printf(
        "checkerboard %dx%d, RMSE against 64 samples/pixel at level 0: off %.4f  nearest %.4f  "
        "trilinear %.4f  aniso %.4f\n",
        size, size, err[0], err[1], err[2], err[3]);
    EXPECT_LT(err[2], err[0]) << "trilinear must beat no mip-mapping";
    EXPECT_LT(err[3], err[2]) << "aniso must beat trilinear";
}

// ---- --mip gl: each texture's own min filter ------------------------------------

TEST(TextureMip, GlModeIsTheModeThatMatchesEachTexturesOwnMinFilter) {
    // A receding floor (levels from 0 to past the smallest) rendered under
    // --mip gl is bit for bit the render under the mode that is the texture's
    // own min filter, and differs from the others: gl imposes nothing.
    struct Case {
        osg::Texture::FilterMode filter;
        MipMode same;
        MipMode other;
    };
    const Case cases[] = {
        {osg::Texture::LINEAR, MipMode::Off, MipMode::Trilinear},
        {osg::Texture::NEAREST, MipMode::Off, MipMode::Nearest},
        {osg::Texture::LINEAR_MIPMAP_NEAREST, MipMode::Nearest, MipMode::Trilinear},
        {osg::Texture::NEAREST_MIPMAP_NEAREST, MipMode::Nearest, MipMode::Off},
        {osg::Texture::LINEAR_MIPMAP_LINEAR, MipMode::Trilinear, MipMode::Nearest},
    };
    for (const Case& c : cases) {
        osg::ref_ptr<osg::Geode> floor = floorGeode(-20, -2, 20, 60, 1, 1, checkerImage(64, 4).get());
        auto* tex =
            dynamic_cast<osg::Texture2D*>(floor->getStateSet()->getTextureAttribute(0, osg::StateAttribute::TEXTURE));
        ASSERT_NE(tex, nullptr);
        tex->setFilter(osg::Texture::MIN_FILTER, c.filter);
        // Every accelerator: the filter is the texture's, whichever finds the hit.
        for (AccelKind accel : {AccelKind::Embree, AccelKind::KdTree, AccelKind::None}) {
            auto render = [&](MipMode m) {
                RenderSettings s = viewFrom({0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, 64, m);
                s.accel = accel;
                return test::renderGraph(floor.get(), s);
            };
            const Image gl = render(MipMode::Gl), same = render(c.same), other = render(c.other);
            size_t differ = 0, differOther = 0;
            for (int y = 0; y < gl.height; ++y)
                for (int x = 0; x < gl.width; ++x) {
                    differ += std::memcmp(&gl.at(x, y), &same.at(x, y), sizeof(Vec3)) != 0;
                    differOther += std::memcmp(&gl.at(x, y), &other.at(x, y), sizeof(Vec3)) != 0;
                }
            EXPECT_EQ(differ, 0u) << toString(accel) << ", min filter " << int(c.filter) << " against --mip "
                                  << toString(c.same);
            EXPECT_GT(differOther, 64u) << toString(accel) << ", min filter " << int(c.filter) << " against --mip "
                                        << toString(c.other);
        }
    }
    EXPECT_EQ(parseMip("gl", "--mip"), MipMode::Gl);
    EXPECT_STREQ(toString(MipMode::Gl), "gl");
}

// ---- The mip-filter warning --------------------------------------------------------

#include "core/render/mip_difference.h"

TEST(MipFilterWarning, NamesMinifiedTexturesAnImposedModeFiltersOtherwiseThanTheirOwn) {
    // The receding checker floor: minified with LINEAR_MIPMAP_LINEAR, it is
    // named under off (level 0 against GL's trilinear), not under
    // trilinear or gl; with min filter LINEAR it is named under trilinear,
    // not under off. Seen head-on from close by it is magnified: nothing differs.
    auto scene = [](osg::Texture::FilterMode filter, Vec3 eye, Vec3 center, Vec3 up, RenderScene& out) {
        osg::ref_ptr<osg::Geode> floor = floorGeode(-20, -2, 20, 60, 1, 1, checkerImage(64, 4).get());
        auto* tex =
            dynamic_cast<osg::Texture2D*>(floor->getStateSet()->getTextureAttribute(0, osg::StateAttribute::TEXTURE));
        tex->setFilter(osg::Texture::MIN_FILTER, filter);
        PreparedScene ps = prepareSceneGraph(floor.get(), "floor", viewFrom(eye, center, up, 64, MipMode::Off));
        out = std::move(ps.scene);
    };
    RenderScene far, linear, near;
    scene(osg::Texture::LINEAR_MIPMAP_LINEAR, {0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, far);
    scene(osg::Texture::LINEAR, {0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, linear);
    scene(osg::Texture::LINEAR_MIPMAP_LINEAR, {0.3f, 0.2f, 0.5f}, {0.3f, 0.2f, 0}, {0, 1, 0}, near);
    const DrawableRecord& d = far.drawables.at(0);
    const double off = mipFilterDifference(far, d, MipMode::Off, 64, 64);
    std::printf(
        "[   info   ] receding checker: off %.1f/255; LINEAR under trilinear %.1f/255; "
        "head-on from close by %.2f/255\n",
        off * 255, mipFilterDifference(linear, linear.drawables.at(0), MipMode::Trilinear, 64, 64) * 255,
        mipFilterDifference(near, near.drawables.at(0), MipMode::Off, 64, 64) * 255);
    EXPECT_GT(off, kMipFilterWarnAbove);
    EXPECT_EQ(mipFilterDifference(far, d, MipMode::Trilinear, 64, 64), 0.0);
    EXPECT_EQ(mipFilterDifference(far, d, MipMode::Gl, 64, 64), 0.0);
    EXPECT_GT(mipFilterDifference(linear, linear.drawables.at(0), MipMode::Trilinear, 64, 64), kMipFilterWarnAbove);
    EXPECT_EQ(mipFilterDifference(linear, linear.drawables.at(0), MipMode::Off, 64, 64), 0.0);
    EXPECT_LT(mipFilterDifference(near, near.drawables.at(0), MipMode::Off, 64, 64), 1.0 / 255);

    const std::vector<std::string> w = mipFilterWarnings(far, MipMode::Off, 64, 64);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("differs from GL (mip-filter)"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("floor"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("LINEAR_MIPMAP_LINEAR"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("--mip gl"), std::string::npos) << w[0];
    EXPECT_TRUE(mipFilterWarnings(far, MipMode::Gl, 64, 64).empty());
    EXPECT_TRUE(mipFilterWarnings(near, MipMode::Off, 64, 64).empty());
}

TEST(MipFilterWarning, TheFigureFollowsTheRendersOwnDifference) {
    // What the figure estimates, measured: the mean over the floor's pixels of
    // the largest channel of |render under off - render under gl| (unlit,
    // REPLACE-like MODULATE with white: the texel is the colour). The estimate
    // ignores occlusion and samples 16 points a triangle; within a factor of 2.
    osg::ref_ptr<osg::Geode> floor = floorGeode(-20, -2, 20, 60, 1, 1, checkerImage(64, 4).get());
    const RenderSettings off = viewFrom({0, -4, 1.5f}, {0, 10, 0}, {0, 0, 1}, 64, MipMode::Off);
    RenderSettings gl = off;
    gl.mip = MipMode::Gl;
    const Image a = test::renderGraph(floor.get(), off), b = test::renderGraph(floor.get(), gl);
    PreparedScene ps = prepareSceneGraph(floor.get(), "floor", off);
    double sum = 0;
    int n = 0;
    const Vec3 bg = ps.scene.background;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        if (a.pixels[i] == bg && b.pixels[i] == bg) continue;
        const Vec3 d = a.pixels[i] - b.pixels[i];
        sum += std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
        ++n;
    }
    ASSERT_GT(n, 500);
    const double measured = sum / n;
    const double figure = mipFilterDifference(ps.scene, ps.scene.drawables.at(0), MipMode::Off, 64, 64);
    std::printf("[   info   ] floor: rendered %.1f/255 over %d pixels, figure %.1f/255\n", measured * 255, n,
                figure * 255);
    EXPECT_GT(figure, 0.5 * measured);
    EXPECT_LT(figure, 2.0 * measured);
}
