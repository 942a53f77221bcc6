#include "core/render/specular_models.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <utility>

#include "core/render/light_terms.h"
#include "core/render/tracer.h"

namespace specula {

namespace {

// The tracer's power rule (glPow), in double.
double lightingPow(double base, double e) {
    if (e == 0.0) return 1.0;
    if (base <= 0.0) return 0.0;
    return std::pow(base, e);
}

float maxRgb(const Vec4& c) {
    return std::max({c.x, c.y, c.z});
}

}  // namespace

namespace {

double meanDifferenceQuadrature(double n) {
    // Midpoints in cos(elevation) and azimuth: equal solid angle per cell.
    // The integrand depends on the view azimuth only through cos(phi) and
    // sin(phi)^2, so the azimuths in (pi, 2 pi) repeat those in (0, pi).
    constexpr int kL = 32, kCos = 32, kPhi = 64, kHalf = kPhi / 2;
    constexpr double kPi = 3.14159265358979323846;
    static const auto azimuths = [] {
        std::array<std::pair<double, double>, kHalf> t{};
        for (int k = 0; k < kHalf; ++k) {
            const double phi = 2.0 * kPi * (k + 0.5) / kPhi;
            t[size_t(k)] = {std::cos(phi), std::sin(phi)};
        }
        return t;
    }();
    double sum = 0.0;
    for (int i = 0; i < kL; ++i) {
        const double lz = (i + 0.5) / kL, lx = std::sqrt(1.0 - lz * lz);  // L = (lx, 0, lz), N = (0, 0, 1)
        const double rx = -lx, rz = lz;                                   // R = 2 (N.L) N - L
        for (int j = 0; j < kCos; ++j) {
            const double vz = (j + 0.5) / kCos, vr = std::sqrt(1.0 - vz * vz);
            for (const auto& [c, s] : azimuths) {
                const double vx = vr * c, vy = vr * s;
                const double phong = lightingPow(rx * vx + rz * vz, n);
                const double hx = lx + vx, hy = vy, hz = lz + vz;
                const double blinn = lightingPow(hz / std::sqrt(hx * hx + hy * hy + hz * hz), n);
                sum += std::fabs(phong - blinn);
            }
        }
    }
    return sum / (double(kL) * kCos * kHalf);
}

}  // namespace

double phongBlinnMeanDifference(float shininess) {
    if (!(shininess > 0.f) || !std::isfinite(shininess)) return 0.0;  // x^0 = 1 in both forms
    // Kept for the process: a bench or an editing session prepares the same
    // scene again and again, and each value costs about 65,000 powers.
    static std::mutex mutex;
    static std::map<float, double> known;
    constexpr size_t kKeepAtMost = 4096;
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto it = known.find(shininess); it != known.end()) return it->second;
    }
    const double d = meanDifferenceQuadrature(shininess);
    std::lock_guard<std::mutex> lock(mutex);
    if (known.size() < kKeepAtMost) known.emplace(shininess, d);
    return d;
}

namespace {

double sideDifference(const RenderScene& scene, const Material& m, const MaterialSide& side) {
    if (!m.lighting) return 0.0;
    float lightSpecular = 0.f;
    for (const Light& l : scene.lights)
        if (lightEnabled(m, l)) lightSpecular = std::max(lightSpecular, maxRgb(l.specular));
    const float specular = colorModeTakes(m.colorMode).specular ? 1.f : maxRgb(side.specular);
    const double strength = double(specular) * lightSpecular;
    if (!(strength > 0.0)) return 0.0;
    return strength * phongBlinnMeanDifference(side.shininess);
}

}  // namespace

std::vector<std::string> specularModelWarnings(const RenderScene& scene, SpecularModel model) {
    if (model != SpecularModel::Phong) return {};
    // Per material: the larger of its lit sides' differences, and that side.
    struct Difference {
        double value = -1.0;  // not yet worked out
        const MaterialSide* side = nullptr;
    };
    std::vector<Difference> materialDiff(scene.materials.size());
    auto differenceOf = [&](uint32_t mi) -> const Difference& {
        Difference& d = materialDiff[mi];
        if (d.value < 0.0) {
            const Material& m = scene.materials[mi];
            d = {sideDifference(scene, m, m.front), &m.front};
            if (m.twoSided) {
                const double back = sideDifference(scene, m, m.back);
                if (back > d.value) d = {back, &m.back};
            }
        }
        return d;
    };
    size_t count = 0;
    double worst = 0.0;
    const DrawableRecord* worstAt = nullptr;
    const MaterialSide* worstSide = nullptr;
    for (const DrawableRecord& d : scene.drawables) {
        const bool instanced = d.instance != DrawableRecord::kNotInstanced && d.instance < scene.instances.size();
        if (!instanced && d.triangleCount == 0) continue;  // points and lines light as GL does too, but are few
        const uint32_t mi = instanced ? scene.instances[d.instance].material : d.material;
        if (mi >= materialDiff.size()) continue;
        const Difference& diff = differenceOf(mi);
        if (!(diff.value > kPhongBlinnWarnAbove)) continue;
        ++count;
        if (diff.value > worst) worst = diff.value, worstAt = &d, worstSide = diff.side;
    }
    if (!count) return {};
    const MaterialSide& side = *worstSide;
    char figures[160];
    std::snprintf(figures, sizeof figures,
                  "%.0f/255 on average over light and view directions (shininess %g, specular %.2f", worst * 255.0,
                  double(side.shininess), double(maxRgb(side.specular)));
    return {"differs from GL (phong-specular): " + std::to_string(count) +
            (count == 1 ? " drawable's" : " drawables'") +
            " highlights are drawn with the reflection vector (--specular phong, the default), the GL view draws "
            "GL's half-vector form; they differ by up to " +
            figures + ", at " + worstAt->pathString() + "); --specular blinn draws them as the GL view does"};
}

}  // namespace specula
