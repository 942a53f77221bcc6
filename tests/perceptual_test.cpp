// SSIM and FLIP (eval/perceptual.h): identity, symmetry, monotonic growth
// along blur and noise series, and small cases worked through the papers'
// steps by hand or by a direct (non-separable, unoptimised) computation here.
#include "eval/perceptual.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "core/base/error.h"

using namespace specula;

namespace {

/// A textured test image: a colour checker with smooth ramps and fixed-seed noise.
Image pattern(int w, int h, unsigned seed = 7) {
    Image img(w, h);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.08f, 0.08f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool check = ((x / 6) + (y / 6)) % 2 == 0;
            float base = check ? 0.75f : 0.2f;
            img.at(x, y) = Vec3(std::clamp(base + 0.2f * float(x) / float(w) + u(rng), 0.f, 1.f),
                                std::clamp(base * 0.8f + u(rng), 0.f, 1.f),
                                std::clamp(0.6f - 0.3f * float(y) / float(h) + u(rng), 0.f, 1.f));
        }
    return img;
}

/// Box blur of radius r (edges clamped), r = 0 the image itself.
Image blur(const Image& a, int r) {
    Image b(a.width, a.height);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            Vec3 s(0.f);
            int n = 0;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    int xx = std::clamp(x + dx, 0, a.width - 1), yy = std::clamp(y + dy, 0, a.height - 1);
                    s = s + a.at(xx, yy);
                    ++n;
                }
            b.at(x, y) = s * (1.f / float(n));
        }
    return b;
}

/// The image plus `amplitude` times one fixed noise field (not clamped here: the metrics clamp).
Image noisy(const Image& a, float amplitude) {
    Image b = a;
    std::mt19937 rng(12345);
    std::normal_distribution<float> n(0.f, 1.f);
    for (auto& p : b.pixels) p = p + Vec3(n(rng), n(rng), n(rng)) * amplitude;
    return b;
}

Image uniform(int w, int h, Vec3 c) {
    Image img(w, h);
    for (auto& p : img.pixels) p = c;
    return img;
}

}  // namespace

TEST(PerceptualSsim, AnImageAgainstItselfIsOne) {
    Image a = pattern(40, 30);
    ErrorMap m = ssimMap(a, a);
    ASSERT_EQ(m.values.size(), a.pixels.size());
    for (float v : m.values) EXPECT_NEAR(v, 1.0, 1e-6);
    EXPECT_NEAR(m.mean(), 1.0, 1e-6);
    EXPECT_THROW(ssimMap(a, Image(40, 31)), Error);
}

TEST(PerceptualFlip, AnImageAgainstItselfIsZero) {
    Image a = pattern(40, 30);
    ErrorMap m = flipMap(a, a);
    ASSERT_EQ(m.values.size(), a.pixels.size());
    for (float v : m.values) EXPECT_EQ(v, 0.f);
    EXPECT_EQ(m.mean(), 0.0);
    EXPECT_THROW(flipMap(a, Image(41, 30)), Error);
}

TEST(PerceptualSsim, IsSymmetric) {
    Image a = pattern(40, 30, 1), b = noisy(blur(a, 1), 0.05f);
    ErrorMap ab = ssimMap(a, b), ba = ssimMap(b, a);
    for (size_t i = 0; i < ab.values.size(); ++i) EXPECT_NEAR(ab.values[i], ba.values[i], 1e-6) << i;
    EXPECT_LT(ab.mean(), 0.99);
}

// Every step of LDR-FLIP treats the two images alike, and both distances it
// takes (HyAB between the filtered colours, the absolute difference of the
// feature magnitudes) are symmetric: the colour part and the whole map are.
TEST(PerceptualFlip, ColourPartAndMapAreSymmetric) {
    Image a = pattern(40, 30, 2), b = noisy(blur(a, 2), 0.04f);
    ErrorMap ab = flipMap(a, b), ba = flipMap(b, a);
    for (size_t i = 0; i < ab.values.size(); ++i) EXPECT_FLOAT_EQ(ab.values[i], ba.values[i]) << i;
    EXPECT_GT(ab.mean(), 0.01);
    // The colour part alone: HyAB and its redistribution.
    const Vec3d x = flip::hunt({50, 20, -30}), y = flip::hunt({60, -10, 5});
    EXPECT_DOUBLE_EQ(flip::hyab(x, y), flip::hyab(y, x));
    EXPECT_DOUBLE_EQ(flip::redistribute(flip::hyab(x, y)), flip::redistribute(flip::hyab(y, x)));
}

TEST(PerceptualMetrics, GrowMonotonicallyAlongABlurSeries) {
    Image a = pattern(48, 36, 3);
    double lastSsim = 1.0, lastFlip = 0.0;
    for (int r = 1; r <= 4; ++r) {
        Image b = blur(a, r);
        double s = ssimMap(b, a).mean(), f = flipMap(b, a).mean();
        EXPECT_LT(s, lastSsim) << "blur radius " << r;
        EXPECT_GT(f, lastFlip) << "blur radius " << r;
        lastSsim = s;
        lastFlip = f;
    }
}

TEST(PerceptualMetrics, GrowMonotonicallyAlongANoiseSeries) {
    Image a = pattern(48, 36, 4);
    double lastSsim = 1.0, lastFlip = 0.0;
    for (float amp : {0.01f, 0.03f, 0.06f, 0.12f, 0.25f}) {
        Image b = noisy(a, amp);
        double s = ssimMap(b, a).mean(), f = flipMap(b, a).mean();
        EXPECT_LT(s, lastSsim) << "noise " << amp;
        EXPECT_GT(f, lastFlip) << "noise " << amp;
        lastSsim = s;
        lastFlip = f;
    }
}

// Uniform images: every window mean is the colour, every variance 0, so
// SSIM = (2ab + C1) / (a^2 + b^2 + C1), C1 = 0.01^2, on each channel.
TEST(PerceptualSsim, UniformImagesByHand) {
    Image a = uniform(5, 4, Vec3(0.5f, 0.5f, 0.5f)), b = uniform(5, 4, Vec3(0.25f, 0.25f, 0.25f));
    const double expected = (2 * 0.5 * 0.25 + 1e-4) / (0.25 + 0.0625 + 1e-4);  // 0.80006
    ErrorMap m = ssimMap(a, b);
    for (float v : m.values) EXPECT_NEAR(v, expected, 1e-6);
    // Per channel mean: one channel at 0.25, two equal (SSIM 1 there).
    Image c = uniform(5, 4, Vec3(0.5f, 0.25f, 0.5f));
    EXPECT_NEAR(ssimMap(a, c).mean(), (2 + expected) / 3, 1e-6);
    // Values outside [0, 1] are clamped first: 1.7 shows as 1, -3 as 0.
    Image d = uniform(5, 4, Vec3(1.7f, -3.f, 0.5f)), e = uniform(5, 4, Vec3(1.f, 0.f, 0.5f));
    EXPECT_NEAR(ssimMap(d, e).mean(), 1.0, 1e-6);
}

// Two pixels, [0, 1] against [1, 0] (grey): pixel 0's window holds itself
// (weight 1) and pixel 1 (weight g = exp(-1 / (2 * 1.5^2))), cut to the
// image and renormalised: w0 = 1 / (1 + g), w1 = g / (1 + g). Then
// mean x = w1, mean y = w0, var x = var y = w0 w1, cov = -w0 w1.
TEST(PerceptualSsim, TwoPixelsByHand) {
    Image a(2, 1), b(2, 1);
    a.at(0, 0) = Vec3(0.f);
    a.at(1, 0) = Vec3(1.f);
    b.at(0, 0) = Vec3(1.f);
    b.at(1, 0) = Vec3(0.f);
    const double g = std::exp(-1.0 / 4.5), w0 = 1 / (1 + g), w1 = g / (1 + g);
    const double c1 = 1e-4, c2 = 9e-4, v = w0 * w1;
    const double expected = (2 * w1 * w0 + c1) * (-2 * v + c2) / ((w0 * w0 + w1 * w1 + c1) * (2 * v + c2));
    ErrorMap m = ssimMap(a, b);
    EXPECT_NEAR(m.values[0], expected, 1e-6);
    EXPECT_NEAR(m.values[1], expected, 1e-6);  // the mirror case
    EXPECT_LT(expected, -0.9);                 // anti-correlated: close to -1
}

// Uniform images: the filters sum to one, so the filtered colour is the
// colour, and both feature detectors answer 0 (their weights sum to 0):
// FLIP is the redistributed HyAB distance of the two colours' Hunt-adjusted
// L*a*b*. Black against white: L* 0 and 100, a* = b* = 0, HyAB 100. The
// largest distance is green against blue: their CIE L*a*b* (sRGB, D65) are
// (87.735, -86.183, 83.179) and (32.297, 79.188, -107.860), Hunt-adjusted
// (87.735, -75.612, 72.977) and (32.297, 25.575, -34.836): HyAB 55.438 +
// 147.860 = 203.30. With q_c 0.7: e = 100^0.7 = 25.119, cmax = 203.30^0.7 =
// 41.275, knee p_c cmax = 16.510; e is above it, so FLIP = 0.95 + (25.119 -
// 16.510) / (41.275 - 16.510) * 0.05 = 0.96738.
TEST(PerceptualFlip, UniformImagesByHand) {
    EXPECT_NEAR(flip::maxColourDistance(), 203.30, 0.05);
    ErrorMap bw = flipMap(uniform(6, 5, Vec3(0.f)), uniform(6, 5, Vec3(1.f)));
    for (float v : bw.values) EXPECT_NEAR(v, 0.96738, 1e-4);
    // Greys sRGB 0.5 and 0.6: linear Y 0.21404 and 0.31855, L* = 116 Y^(1/3) - 16 = 53.389 and 63.223;
    // e = 9.834^0.7 = 4.9534, below the knee: FLIP = 0.95 / 16.510 * 4.9534 = 0.28502.
    ErrorMap greys = flipMap(uniform(6, 5, Vec3(0.5f)), uniform(6, 5, Vec3(0.6f)));
    for (float v : greys.values) EXPECT_NEAR(v, 0.28502, 1e-4);
}

TEST(PerceptualFlip, FiltersFollowThePaper) {
    const double ppd = 67.0206;
    EXPECT_NEAR(pixelsPerDegree(0.7, 0.7, 3840), ppd, 1e-3);
    for (int c = 0; c < 3; ++c) {
        flip::SeparableFilter f = flip::csfFilter(c, ppd);
        // r = ceil(3 sqrt(0.04 / (2 pi^2)) * 67.02) = ceil(9.05) = 10, for every channel.
        EXPECT_EQ(f.radius(), 10);
        double sum = 0;
        for (int y = -10; y <= 10; ++y)
            for (int x = -10; x <= 10; ++x) sum += f.at(x, y);
        EXPECT_NEAR(sum, 1.0, 1e-12);
    }
    for (bool point : {false, true}) {
        flip::SeparableFilter f = flip::featureFilter(point, ppd);
        // sd = 0.5 * 0.082 * 67.02 = 2.748, r = ceil(3 sd) = 9.
        ASSERT_EQ(f.radius(), 9);
        double pos = 0, neg = 0;
        for (int y = -9; y <= 9; ++y)
            for (int x = -9; x <= 9; ++x) (f.at(x, y) > 0 ? pos : neg) += f.at(x, y);
        EXPECT_NEAR(pos, 1.0, 1e-12);
        EXPECT_NEAR(neg, -1.0, 1e-12);
        // The point detector is the second derivative: negative at the centre; the edge one odd in x.
        if (point)
            EXPECT_LT(f.at(0, 0), 0);
        else
            EXPECT_NEAR(f.at(3, 1), -f.at(-3, 1), 1e-15);
    }
}

// A 7x6 image pair at a low pixels-per-degree (so the filters are 5x5),
// computed here directly from the paper's formulas: 2D kernels built and
// normalised in 2D, direct convolution with mirrored borders, the colour
// transforms written out again. The implementation must agree to float precision.
TEST(PerceptualFlip, SmallImageAgainstADirectComputation) {
    const double ppd = 11.0, pi = 3.14159265358979323846;
    const int w = 7, h = 6;
    Image ref = pattern(w, h, 21), test = noisy(blur(ref, 1), 0.1f);
    test.at(3, 2) = Vec3(1.f, 1.f, 0.9f);  // a firefly: a point feature

    auto lin = [](double v) {
        v = std::clamp(v, 0.0, 1.0);
        return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    };
    const double M[3][3] = {
        {0.4124564, 0.3575761, 0.1804375}, {0.2126729, 0.7151522, 0.0721750}, {0.0193339, 0.1191920, 0.9503041}};
    const double W[3] = {M[0][0] + M[0][1] + M[0][2], M[1][0] + M[1][1] + M[1][2], M[2][0] + M[2][1] + M[2][2]};
    auto toXyz = [&](const double* rgb, double* xyz) {
        for (int i = 0; i < 3; ++i) xyz[i] = M[i][0] * rgb[0] + M[i][1] * rgb[1] + M[i][2] * rgb[2];
    };
    // The inverse of M by Cramer's rule (not the implementation's constants).
    double inv[3][3];
    {
        double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                     M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
                inv[i][j] = (M[r0][c0] * M[r1][c1] - M[r0][c1] * M[r1][c0]) / det;
            }
    }
    auto lab = [&](const double* xyz, double* out) {
        auto f = [](double t) {
            const double d = 6.0 / 29.0;
            return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
        };
        double fx = f(xyz[0] / W[0]), fy = f(xyz[1] / W[1]), fz = f(xyz[2] / W[2]);
        out[0] = 116 * fy - 16;
        out[1] = 0.01 * out[0] * 500 * (fx - fy);  // Hunt-adjusted
        out[2] = 0.01 * out[0] * 200 * (fy - fz);
    };
    auto mirror = [](int i, int n) {
        while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
        return i;
    };
    using Plane = std::vector<double>;
    auto conv2d = [&](const Plane& img, const std::vector<std::vector<double>>& k) {
        int r = int(k.size() / 2);
        Plane out(img.size());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double s = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx)
                        s += k[size_t(dy + r)][size_t(dx + r)] * img[size_t(mirror(y + dy, h) * w + mirror(x + dx, w))];
                out[size_t(y * w + x)] = s;
            }
        return out;
    };
    // CSF kernels: sum of a sqrt(pi/b) exp(-pi^2 d^2 / b), d in degrees, normalised to 1.
    const double ab[3][4] = {{1, 0.0047, 0, 1}, {1, 0.0053, 0, 1}, {34.1, 0.04, 13.5, 0.025}};
    const int rc = int(std::ceil(3 * std::sqrt(0.04 / (2 * pi * pi)) * ppd));
    std::vector<std::vector<double>> csf[3];
    for (int c = 0; c < 3; ++c) {
        csf[c].assign(size_t(2 * rc + 1), std::vector<double>(size_t(2 * rc + 1)));
        double sum = 0;
        for (int y = -rc; y <= rc; ++y)
            for (int x = -rc; x <= rc; ++x) {
                double d2 = (x * x + y * y) / (ppd * ppd);
                double v = ab[c][0] * std::sqrt(pi / ab[c][1]) * std::exp(-pi * pi * d2 / ab[c][1]) +
                           ab[c][2] * std::sqrt(pi / ab[c][3]) * std::exp(-pi * pi * d2 / ab[c][3]);
                csf[c][size_t(y + rc)][size_t(x + rc)] = v;
                sum += v;
            }
        for (auto& row : csf[c])
            for (double& v : row) v /= sum;
    }
    // Feature kernels along x (edge: -x g, point: (x^2/sd^2 - 1) g), positive part to 1, negative to -1.
    const double sd = 0.5 * 0.082 * ppd;
    const int rf = int(std::ceil(3 * sd));
    auto featureKernel = [&](bool point, bool transpose) {
        std::vector<std::vector<double>> k(size_t(2 * rf + 1), std::vector<double>(size_t(2 * rf + 1)));
        double pos = 0, neg = 0;
        for (int y = -rf; y <= rf; ++y)
            for (int x = -rf; x <= rf; ++x) {
                double g = std::exp(-(x * x + y * y) / (2 * sd * sd));
                double v = point ? (x * x / (sd * sd) - 1) * g : -x * g;
                k[size_t(y + rf)][size_t(x + rf)] = v;
                (v > 0 ? pos : neg) += std::fabs(v);
            }
        for (auto& row : k)
            for (double& v : row) v = v > 0 ? v / pos : v / neg;
        if (transpose)
            for (int y = 0; y < 2 * rf + 1; ++y)
                for (int x = 0; x < y; ++x) std::swap(k[size_t(y)][size_t(x)], k[size_t(x)][size_t(y)]);
        return k;
    };
    struct Prepared {
        std::vector<std::array<double, 3>> hunt;
        Plane edge, point;
    };
    auto prepare = [&](const Image& img) {
        Plane ycc[3];
        for (auto& p : ycc) p.resize(size_t(w * h));
        Plane yn(size_t(w * h));
        for (size_t i = 0; i < img.pixels.size(); ++i) {
            double rgb[3] = {lin(img.pixels[i].x), lin(img.pixels[i].y), lin(img.pixels[i].z)}, xyz[3];
            toXyz(rgb, xyz);
            ycc[0][i] = 116 * xyz[1] / W[1] - 16;
            ycc[1][i] = 500 * (xyz[0] / W[0] - xyz[1] / W[1]);
            ycc[2][i] = 200 * (xyz[1] / W[1] - xyz[2] / W[2]);
            yn[i] = xyz[1] / W[1];  // (Y + 16) / 116
        }
        Prepared p;
        for (bool point : {false, true}) {
            Plane fx = conv2d(yn, featureKernel(point, false)), fy = conv2d(yn, featureKernel(point, true));
            Plane mag(fx.size());
            for (size_t i = 0; i < mag.size(); ++i) mag[i] = std::hypot(fx[i], fy[i]);
            (point ? p.point : p.edge) = mag;
        }
        Plane f[3];
        for (int c = 0; c < 3; ++c) f[c] = conv2d(ycc[c], csf[c]);
        for (size_t i = 0; i < f[0].size(); ++i) {
            double yr = (f[0][i] + 16) / 116;
            double xyz[3] = {(f[1][i] / 500 + yr) * W[0], yr * W[1], (yr - f[2][i] / 200) * W[2]}, rgb[3], back[3];
            for (int k = 0; k < 3; ++k)
                rgb[k] = std::clamp(inv[k][0] * xyz[0] + inv[k][1] * xyz[1] + inv[k][2] * xyz[2], 0.0, 1.0);
            toXyz(rgb, back);
            std::array<double, 3> l;
            lab(back, l.data());
            p.hunt.push_back(l);
        }
        return p;
    };
    Prepared pr = prepare(ref), pt = prepare(test);
    double green[3] = {0, 1, 0}, blue[3] = {0, 0, 1}, gx[3], bx[3], gl[3], bl[3];
    toXyz(green, gx);
    toXyz(blue, bx);
    lab(gx, gl);
    lab(bx, bl);
    const double cmax = std::pow(std::fabs(gl[0] - bl[0]) + std::hypot(gl[1] - bl[1], gl[2] - bl[2]), 0.7);

    FlipParams params;
    params.ppd = ppd;
    ErrorMap m = flipMap(test, ref, params);
    ASSERT_EQ(m.values.size(), size_t(w * h));
    double maxFeature = 0;
    for (size_t i = 0; i < m.values.size(); ++i) {
        const auto &a = pr.hunt[i], &b = pt.hunt[i];
        double e = std::pow(std::fabs(a[0] - b[0]) + std::hypot(a[1] - b[1], a[2] - b[2]), 0.7);
        double colour = e < 0.4 * cmax ? 0.95 / (0.4 * cmax) * e : 0.95 + (e - 0.4 * cmax) / (0.6 * cmax) * 0.05;
        double feature = std::pow(
            std::max(std::fabs(pr.edge[i] - pt.edge[i]), std::fabs(pr.point[i] - pt.point[i])) / std::sqrt(2.0), 0.5);
        maxFeature = std::max(maxFeature, feature);
        EXPECT_NEAR(m.values[i], std::pow(colour, 1 - feature), 2e-6) << "pixel " << i;
    }
    EXPECT_GT(maxFeature, 0.2);  // the features did take part
}

TEST(PerceptualHeatMap, RampEndsAndOrder) {
    ErrorMap m{3, 1, {0.f, 0.5f, 1.f}};
    Image img = heatMapImage(m);
    auto stops = heatStops();
    EXPECT_EQ(img.at(0, 0).x, stops.front().second.x);
    EXPECT_EQ(img.at(2, 0).z, stops.back().second.z);
    auto lum = [](Vec3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; };
    EXPECT_LT(lum(img.at(0, 0)), lum(img.at(1, 0)));
    EXPECT_LT(lum(img.at(1, 0)), lum(img.at(2, 0)));
}

TEST(PerceptualCompare, FillsTheMeansOfTheMaps) {
    ErrorMap m{2, 2, {0.f, 0.5f, 1.f, 0.25f}};
    EXPECT_DOUBLE_EQ(m.mean(), 0.4375);
    Image a = pattern(24, 16, 5), b = noisy(a, 0.05f);
    ErrorMap flipOut;
    ImageError e = compareImagesPerceptual(b, a, &flipOut);
    ErrorMap s = ssimMap(b, a), f = flipMap(b, a);
    double ssum = 0, fsum = 0;
    for (size_t i = 0; i < s.values.size(); ++i) ssum += s.values[i], fsum += f.values[i];
    EXPECT_NEAR(e.ssim, ssum / double(s.values.size()), 1e-9);
    EXPECT_NEAR(e.flip, fsum / double(f.values.size()), 1e-9);
    EXPECT_EQ(flipOut.values, f.values);
    EXPECT_EQ(e.rmse, compareImages(b, a).rmse);
    EXPECT_TRUE(std::isnan(compareImages(b, a).flip));  // the plain comparison leaves them out
}
