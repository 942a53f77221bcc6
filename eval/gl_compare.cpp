#include "eval/gl_compare.h"

#include <algorithm>
#include <cstdlib>

#include "core/base/error.h"
#include "core/inspect/aov.h"
#include "core/render/tracer.h"

namespace specula {

namespace {

/// Watches one pixel's trace for the effects that make it not direct: a
/// mirror or dielectric, or a light shadowed or tinted, at any surface the
/// camera sees directly or through blended layers (the primary ray and the
/// transparent rays that go on from its hits). Secondary rays can only
/// start at such surfaces.
class EffectRecorder final : public TraceRecorder {
public:
    bool hitSomething = false, effect = false;
    int beginRay(int parent, RayKind kind, const Ray&, Vec3, int) override {
        const int id = m_next++;
        if (parent < 0 || (kind == RayKind::Transparent && seen(parent))) m_seen.push_back(id);
        if (kind == RayKind::Reflection || kind == RayKind::Refraction) effect = true;
        return id;
    }
    void hit(int rayId, const Hit&, const SurfaceHit& sh) override {
        if (!seen(rayId)) return;
        hitSomething = true;
        if (sh.material && (sh.material->isMirror() || sh.material->refractiveIndex > 0)) effect = true;
    }
    void light(int rayId, const LightTerm& term) override {
        if (!seen(rayId)) return;
        const bool tinted = term.transmission.x < 1 || term.transmission.y < 1 || term.transmission.z < 1;
        if (term.shadow == LightTerm::Shadow::Blocked || (term.shadow == LightTerm::Shadow::Lit && tinted))
            effect = true;
    }
    void local(int, const LocalTerms&) override {}
    void endRay(int, Vec3) override {}

private:
    bool seen(int id) const { return std::find(m_seen.begin(), m_seen.end(), id) != m_seen.end(); }
    int m_next = 0;
    std::vector<int> m_seen;  // the primary rays and the transparent rays along their blend stacks
};

}  // namespace

TracedPixelClasses classifyTracedPixels(const RenderScene& scene, const Accelerator& accel,
                                        const RenderSettings& settings, ThreadPool& pool) {
    TracedPixelClasses c;
    c.width = settings.width;
    c.height = settings.height;
    const size_t n = size_t(c.width) * size_t(c.height);
    c.coverage.assign(n, 0);
    c.direct.assign(n, 0);
    Tracer tracer(scene, accel, settings);
    // Coverage as GL's depth buffer has it: the camera ray's query the
    // tracer makes (alpha-tested fragments and culled faces write no depth;
    // blended ones do, even fully transparent). The filter is the one the
    // tracer asks for every ray, the camera's included (null: none needed).
    const HitFilter* filter = tracer.shadowFilter();
    const HitQuery cameraQuery{filter, 0.f, tracer.camera().pixelSpread(), true};
    pool.parallelFor(size_t(c.height), [&](size_t row, int) {
        const int y = int(row);
        for (int x = 0; x < c.width; ++x) {
            const size_t i = size_t(y) * size_t(c.width) + size_t(x);
            Hit hit;
            const Ray ray = tracer.primaryRay(x, y);
            c.coverage[i] =
                (filter ? accel.intersectFiltered(ray, hit, cameraQuery) : accel.intersect(ray, hit)) ? 1 : 0;
            if (!c.coverage[i]) continue;
            EffectRecorder rec;
            RayCounts counts;
            tracer.tracePixel(x, y, counts, &rec);
            c.direct[i] = rec.hitSomething && !rec.effect ? 1 : 0;
        }
    });
    return c;
}

GlComparison compareWithGl(const std::vector<uint8_t>& glRgb, const std::vector<uint8_t>& glCoverage,
                           const Image& traced, const TracedPixelClasses& classes) {
    const size_t n = size_t(traced.width) * size_t(traced.height);
    if (glRgb.size() != 3 * n || glCoverage.size() != n || classes.coverage.size() != n || classes.direct.size() != n)
        throw Error("compare-gl: the GL image and the traced image differ in size");
    GlComparison c;
    c.width = traced.width;
    c.height = traced.height;
    c.heatMap = Image(traced.width, traced.height);
    size_t mismatch = 0, strong = 0, directStrong = 0;
    double sum = 0, directSum = 0;
    for (size_t i = 0; i < n; ++i) {
        const bool g = glCoverage[i] != 0, t = classes.coverage[i] != 0;
        if (g != t) {
            ++mismatch;
            c.heatMap.pixels[i] = Vec3(0, 1, 1);
            continue;
        }
        if (!g) {
            c.heatMap.pixels[i] = Vec3(0.25f, 0.25f, 0.25f);
            continue;
        }
        const Vec3 v = traced.pixels[i];
        const int d[3] = {std::abs(int(toByte(v.x)) - int(glRgb[3 * i])),
                          std::abs(int(toByte(v.y)) - int(glRgb[3 * i + 1])),
                          std::abs(int(toByte(v.z)) - int(glRgb[3 * i + 2]))};
        const int most = std::max({d[0], d[1], d[2]});
        const double mean = (d[0] + d[1] + d[2]) / 3.0;
        ++c.bothCovered;
        sum += mean;
        strong += most > kGlStrongDifference;
        if (classes.direct[i]) {
            ++c.direct;
            directSum += mean;
            directStrong += most > kGlStrongDifference;
        }
        c.heatMap.pixels[i] = heatColor(std::min(1.f, float(most) / (2.f * kGlStrongDifference)));
    }
    c.coverageMismatch = n ? double(mismatch) / double(n) : 0;
    if (c.bothCovered) {
        c.meanAbsDiff = sum / double(c.bothCovered);
        c.shareStrong = double(strong) / double(c.bothCovered);
    }
    if (c.direct) {
        c.directMeanAbsDiff = directSum / double(c.direct);
        c.directShareStrong = double(directStrong) / double(c.direct);
    }
    return c;
}

nlohmann::json glComparisonJson(const GlComparison& c) {
    return {
        {"width", c.width},
        {"height", c.height},
        {"coverage_mismatch", c.coverageMismatch},
        {"both_covered_pixels", c.bothCovered},
        {"mean_abs_diff", c.meanAbsDiff},
        {"share_over_48", c.shareStrong},
        {"direct_pixels", c.direct},
        {"direct_mean_abs_diff", c.directMeanAbsDiff},
        {"direct_share_over_48", c.directShareStrong},
    };
}

}  // namespace specula
