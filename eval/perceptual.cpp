#include "eval/perceptual.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace specula {

namespace {

const double kPi = 3.14159265358979323846;

void checkSizes(const Image& a, const Image& b, const char* who) {
    if (a.width != b.width || a.height != b.height)
        throw Error(std::string(who) + ": image sizes differ (" + std::to_string(a.width) + "x" +
                    std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
}

/// The value the display shows: clamped, non-finite as 1 (compareImages' rule).
double display(float v) {
    return std::isfinite(v) ? std::clamp(double(v), 0.0, 1.0) : 1.0;
}

/// Mirrors an index into [0, n): -1 -> 0, -2 -> 1, n -> n-1, repeating for
/// kernels wider than the image.
int reflect(int i, int n) {
    const int period = 2 * n;
    int m = i % period;
    if (m < 0) m += period;
    return m < n ? m : period - 1 - m;
}

/// The window-weighted mean of `v` around every pixel, the window cut to
/// the image and renormalised (separable: the cut window is a rectangle).
std::vector<double> windowMean(const std::vector<double>& v, int w, int h, const std::vector<double>& g) {
    const int r = int(g.size() / 2);
    std::vector<double> tmp(v.size()), out(v.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0, n = 0;
            for (int d = -r; d <= r; ++d) {
                int xx = x + d;
                if (xx < 0 || xx >= w) continue;
                s += g[size_t(d + r)] * v[size_t(y) * size_t(w) + size_t(xx)];
                n += g[size_t(d + r)];
            }
            tmp[size_t(y) * size_t(w) + size_t(x)] = s / n;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double s = 0, n = 0;
            for (int d = -r; d <= r; ++d) {
                int yy = y + d;
                if (yy < 0 || yy >= h) continue;
                s += g[size_t(d + r)] * tmp[size_t(yy) * size_t(w) + size_t(x)];
                n += g[size_t(d + r)];
            }
            out[size_t(y) * size_t(w) + size_t(x)] = s / n;
        }
    return out;
}

}  // namespace

double ErrorMap::mean() const {
    if (values.empty()) return 0;
    double s = 0;
    for (float v : values) s += v;
    return s / double(values.size());
}

ErrorMap ssimMap(const Image& a, const Image& b, const SsimParams& p) {
    checkSizes(a, b, "ssim");
    const int w = a.width, h = a.height;
    const size_t n = a.pixels.size();
    ErrorMap m{w, h, std::vector<float>(n, 0.f)};
    if (n == 0) return m;
    std::vector<double> g(size_t(2 * p.radius + 1));
    for (int d = -p.radius; d <= p.radius; ++d) g[size_t(d + p.radius)] = std::exp(-d * d / (2 * p.sigma * p.sigma));
    const double c1 = (p.k1 * p.range) * (p.k1 * p.range), c2 = (p.k2 * p.range) * (p.k2 * p.range);
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (int c = 0; c < 3; ++c) {
        for (size_t i = 0; i < n; ++i) {
            x[i] = display(a.pixels[i][c]);
            y[i] = display(b.pixels[i][c]);
            xx[i] = x[i] * x[i];
            yy[i] = y[i] * y[i];
            xy[i] = x[i] * y[i];
        }
        std::vector<double> mx = windowMean(x, w, h, g), my = windowMean(y, w, h, g), mxx = windowMean(xx, w, h, g),
                            myy = windowMean(yy, w, h, g), mxy = windowMean(xy, w, h, g);
        for (size_t i = 0; i < n; ++i) {
            double vx = mxx[i] - mx[i] * mx[i], vy = myy[i] - my[i] * my[i], cxy = mxy[i] - mx[i] * my[i];
            double s =
                ((2 * mx[i] * my[i] + c1) * (2 * cxy + c2)) / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
            m.values[i] += float(s / 3.0);
        }
    }
    return m;
}

double pixelsPerDegree(double distanceMetres, double widthMetres, int pixels) {
    return distanceMetres * (double(pixels) / widthMetres) * (kPi / 180.0);
}

namespace flip {

double srgbToLinear(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

Vec3d linearRgbToXyz(const Vec3d& c) {
    return {0.4124564 * c.x + 0.3575761 * c.y + 0.1804375 * c.z, 0.2126729 * c.x + 0.7151522 * c.y + 0.0721750 * c.z,
            0.0193339 * c.x + 0.1191920 * c.y + 0.9503041 * c.z};
}

namespace {
Vec3d xyzToLinearRgb(const Vec3d& c) {
    return {3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z, -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z,
            0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z};
}
/// The reference white: XYZ of linear RGB (1, 1, 1).
Vec3d white() {
    return linearRgbToXyz({1, 1, 1});
}
}  // namespace

Vec3d xyzToYcxcz(const Vec3d& c) {
    const Vec3d wp = white();
    double x = c.x / wp.x, y = c.y / wp.y, z = c.z / wp.z;
    return {116 * y - 16, 500 * (x - y), 200 * (y - z)};
}

Vec3d ycxczToXyz(const Vec3d& c) {
    const Vec3d wp = white();
    double y = (c.x + 16) / 116, x = c.y / 500 + y, z = y - c.z / 200;
    return {x * wp.x, y * wp.y, z * wp.z};
}

Vec3d xyzToLab(const Vec3d& c) {
    const Vec3d wp = white();
    const double d = 6.0 / 29.0;
    auto f = [d](double t) { return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0; };
    double fx = f(c.x / wp.x), fy = f(c.y / wp.y), fz = f(c.z / wp.z);
    return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

Vec3d hunt(const Vec3d& lab) {
    return {lab.x, 0.01 * lab.x * lab.y, 0.01 * lab.x * lab.z};
}

double hyab(const Vec3d& a, const Vec3d& b) {
    double da = a.y - b.y, db = a.z - b.z;
    return std::fabs(a.x - b.x) + std::sqrt(da * da + db * db);
}

double maxColourDistance() {
    Vec3d green = hunt(xyzToLab(linearRgbToXyz({0, 1, 0})));
    Vec3d blue = hunt(xyzToLab(linearRgbToXyz({0, 0, 1})));
    return hyab(green, blue);
}

double redistribute(double hyabDistance, const FlipParams& p) {
    const double cmax = std::pow(maxColourDistance(), p.qc);
    const double e = std::pow(hyabDistance, p.qc), knee = p.pc * cmax;
    return e < knee ? p.pt / knee * e : p.pt + (e - knee) / (cmax - knee) * (1 - p.pt);
}

int SeparableFilter::radius() const {
    return terms.empty() ? 0 : int(terms[0].kx.size() / 2);
}

double SeparableFilter::at(int dx, int dy) const {
    const int r = radius();
    if (std::abs(dx) > r || std::abs(dy) > r) return 0;
    double s = 0;
    for (const Term& t : terms) s += t.weight * t.kx[size_t(dx + r)] * t.ky[size_t(dy + r)];
    return s;
}

SeparableFilter csfFilter(int channel, double ppd) {
    // The paper's CSFs in the frequency domain are sums of Gaussians
    // a * exp(-b f^2); in the spatial domain a * sqrt(pi / b) * exp(-pi^2 x^2 / b), x in degrees.
    struct Ab {
        double a1, b1, a2, b2;
    };
    const Ab table[3] = {{1, 0.0047, 0, 0}, {1, 0.0053, 0, 0}, {34.1, 0.04, 13.5, 0.025}};
    if (channel < 0 || channel > 2) throw Error("flip: no CSF channel " + std::to_string(channel));
    const double bMax = 0.04;  // the widest of all channels: one radius for all
    const int r = int(std::ceil(3 * std::sqrt(bMax / (2 * kPi * kPi)) * ppd));
    const double dx = 1.0 / ppd;
    const Ab& c = table[channel];
    SeparableFilter f;
    double total = 0;
    for (auto [a, b] : {std::pair{c.a1, c.b1}, std::pair{c.a2, c.b2}}) {
        if (a == 0) continue;
        SeparableFilter::Term t{a * std::sqrt(kPi / b), {}, {}};
        double sum = 0;
        for (int i = -r; i <= r; ++i) {
            double x = i * dx;
            t.kx.push_back(std::exp(-kPi * kPi * x * x / b));
            sum += t.kx.back();
        }
        t.ky = t.kx;
        total += t.weight * sum * sum;
        f.terms.push_back(t);
    }
    for (auto& t : f.terms) t.weight /= total;
    return f;
}

SeparableFilter featureFilter(bool point, double ppd) {
    const double w = 0.082;  // degrees: the peak-to-trough width of the human edge detector
    const double sd = 0.5 * w * ppd;
    const int r = int(std::ceil(3 * sd));
    std::vector<double> g, hx;
    double gSum = 0, pos = 0, neg = 0;
    for (int i = -r; i <= r; ++i) {
        double gi = std::exp(-double(i * i) / (2 * sd * sd));
        double h = point ? (i * i / (sd * sd) - 1) * gi : -i * gi;
        g.push_back(gi);
        hx.push_back(h);
        gSum += gi;
        (h > 0 ? pos : neg) += std::fabs(h);
    }
    // The sign of a 2D weight h(x) g(y) is the sign of h(x): normalising the
    // positive and the negative parts separately keeps the filter separable.
    for (double& h : hx) h = h > 0 ? h / pos : h / neg;
    for (double& gi : g) gi /= gSum;
    SeparableFilter f;
    f.terms.push_back({1.0, hx, g});
    return f;
}

std::vector<double> convolve(const std::vector<double>& img, int w, int h, const SeparableFilter& f) {
    std::vector<double> out(img.size(), 0.0), tmp(img.size());
    const int r = f.radius();
    for (const auto& t : f.terms) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double s = 0;
                for (int d = -r; d <= r; ++d)
                    s += t.kx[size_t(d + r)] * img[size_t(y) * size_t(w) + size_t(reflect(x + d, w))];
                tmp[size_t(y) * size_t(w) + size_t(x)] = s;
            }
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double s = 0;
                for (int d = -r; d <= r; ++d)
                    s += t.ky[size_t(d + r)] * tmp[size_t(reflect(y + d, h)) * size_t(w) + size_t(x)];
                out[size_t(y) * size_t(w) + size_t(x)] += t.weight * s;
            }
    }
    return out;
}

}  // namespace flip

namespace {

/// What FLIP keeps of one image: Hunt-adjusted L*a*b* of its filtered
/// colour, and the edge and point feature magnitudes of its achromatic channel.
struct FlipImage {
    std::vector<Vec3d> hunt;
    std::vector<double> edge, point;
};

FlipImage flipPrepare(const Image& img, const FlipParams& p) {
    using namespace flip;
    const int w = img.width, h = img.height;
    const size_t n = img.pixels.size();
    std::vector<double> ch[3];
    for (auto& c : ch) c.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const Vec3& v = img.pixels[i];
        Vec3d lin{srgbToLinear(display(v.x)), srgbToLinear(display(v.y)), srgbToLinear(display(v.z))};
        Vec3d ycc = xyzToYcxcz(linearRgbToXyz(lin));
        ch[0][i] = ycc.x;
        ch[1][i] = ycc.y;
        ch[2][i] = ycc.z;
    }
    FlipImage out;
    // Features on the unfiltered achromatic channel, normalised to [0, 1].
    std::vector<double> yNorm(n);
    for (size_t i = 0; i < n; ++i) yNorm[i] = (ch[0][i] + 16) / 116;
    auto magnitude = [&](bool point) {
        SeparableFilter fx = featureFilter(point, p.ppd), fy = fx;
        std::swap(fy.terms[0].kx, fy.terms[0].ky);
        std::vector<double> gx = convolve(yNorm, w, h, fx), gy = convolve(yNorm, w, h, fy);
        for (size_t i = 0; i < n; ++i) gx[i] = std::sqrt(gx[i] * gx[i] + gy[i] * gy[i]);
        return gx;
    };
    out.edge = magnitude(false);
    out.point = magnitude(true);
    std::vector<double> f[3];
    for (int c = 0; c < 3; ++c) f[c] = convolve(ch[c], w, h, csfFilter(c, p.ppd));
    out.hunt.resize(n);
    for (size_t i = 0; i < n; ++i) {
        Vec3d rgb = xyzToLinearRgb(ycxczToXyz({f[0][i], f[1][i], f[2][i]}));
        rgb = {std::clamp(rgb.x, 0.0, 1.0), std::clamp(rgb.y, 0.0, 1.0), std::clamp(rgb.z, 0.0, 1.0)};
        out.hunt[i] = hunt(xyzToLab(linearRgbToXyz(rgb)));
    }
    return out;
}

}  // namespace

ErrorMap flipMap(const Image& test, const Image& reference, const FlipParams& p) {
    checkSizes(test, reference, "flip");
    if (!(p.ppd > 0)) throw Error("flip: pixels per degree must be positive");
    const size_t n = test.pixels.size();
    ErrorMap m{test.width, test.height, std::vector<float>(n, 0.f)};
    if (n == 0) return m;
    FlipImage t = flipPrepare(test, p), r = flipPrepare(reference, p);
    for (size_t i = 0; i < n; ++i) {
        double colour = flip::redistribute(flip::hyab(r.hunt[i], t.hunt[i]), p);
        double feature = std::max(std::fabs(r.edge[i] - t.edge[i]), std::fabs(r.point[i] - t.point[i]));
        feature = std::pow(feature / std::sqrt(2.0), p.qf);
        m.values[i] = float(std::pow(colour, 1 - feature));
    }
    return m;
}

}  // namespace specula

namespace specula {

ImageError compareImagesPerceptual(const Image& test, const Image& reference, ErrorMap* flipOut) {
    ImageError e = compareImages(test, reference);  // checks the sizes
    e.ssim = ssimMap(test, reference).mean();
    ErrorMap f = flipMap(test, reference);
    e.flip = f.mean();
    if (flipOut) *flipOut = std::move(f);
    return e;
}

std::vector<std::pair<float, Vec3>> heatStops() {
    return {{0.00f, {0.00f, 0.00f, 0.02f}},
            {0.25f, {0.32f, 0.07f, 0.48f}},
            {0.50f, {0.72f, 0.21f, 0.47f}},
            {0.75f, {0.99f, 0.53f, 0.38f}},
            {1.00f, {0.99f, 0.99f, 0.75f}}};
}

Image heatMapImage(const ErrorMap& m) {
    const auto stops = heatStops();
    Image img(m.width, m.height);
    for (size_t i = 0; i < m.values.size(); ++i) {
        float v = std::isfinite(m.values[i]) ? std::clamp(m.values[i], 0.f, 1.f) : 1.f;
        size_t k = 1;
        while (k + 1 < stops.size() && v > stops[k].first) ++k;
        float t = (v - stops[k - 1].first) / (stops[k].first - stops[k - 1].first);
        img.pixels[i] = stops[k - 1].second * (1 - t) + stops[k].second * t;
    }
    return img;
}

}  // namespace specula
