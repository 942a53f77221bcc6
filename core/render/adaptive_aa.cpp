#include "core/render/adaptive_aa.h"

#include <algorithm>
#include <unordered_map>
#include <vector>

namespace specula {

namespace {

struct Corner {
    Vec3 color;
    int32_t object = -1;
};

/// The samples of one block, traced on first use.
class Lattice {
public:
    Lattice(const Tracer& tracer, RayCounts& counts, size_t expected)
        : m_tracer(tracer),
          m_counts(counts),
          m_steps(1 << tracer.settings().aaDepth),
          m_cone{0.f, tracer.camera().pixelSpread()} {
        m_cache.reserve(expected);
    }
    int steps() const { return m_steps; }

    const Corner& at(int X, int Y) {
        const uint64_t key = (uint64_t(uint32_t(Y)) << 32) | uint32_t(X);
        auto [it, fresh] = m_cache.try_emplace(key);
        if (fresh) {
            Corner& c = it->second;
            c.color = m_tracer.traceSample(latticeRay(m_tracer, X, Y, m_steps), m_cone, m_counts, c.object);
        }
        return it->second;
    }

private:
    const Tracer& m_tracer;
    RayCounts& m_counts;
    int m_steps;
    RayCone m_cone;
    std::unordered_map<uint64_t, Corner> m_cache;
};

float clamp01(float v) {
    return v < 0.f ? 0.f : (v > 1.f ? 1.f : v);
}

/// Whether the square with these corners is subdivided.
bool differ(const Corner* const c[4], float threshold) {
    if (threshold <= 0.f) return true;  // a zero threshold asks for full supersampling
    if (c[0]->object != c[1]->object || c[0]->object != c[2]->object || c[0]->object != c[3]->object) return true;
    for (int ch = 0; ch < 3; ++ch) {
        float lo = clamp01(c[0]->color[ch]), hi = lo;
        for (int i = 1; i < 4; ++i) {
            const float v = clamp01(c[i]->color[ch]);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (hi - lo > threshold) return true;
    }
    return false;
}

/// A no-op visitor: the render needs only the value.
struct NoVisit {
    void operator()(int, int, float) {}
};

/// The value of the square at lattice point (X, Y), `side` steps wide,
/// `level` subdivisions below the pixel; `visit(X, Y, w)` is told each leaf
/// corner's share `w` of the pixel (`share` is the square's).
template <class Visit>
Vec3 square(Lattice& L, int X, int Y, int side, int level, int depth, float threshold, float share, Visit& visit) {
    const Corner* c[4] = {&L.at(X, Y), &L.at(X + side, Y), &L.at(X, Y + side), &L.at(X + side, Y + side)};
    if (level < depth && differ(c, threshold)) {
        const int h = side / 2;
        const float q = share * 0.25f;
        Vec3 sum = square(L, X, Y, h, level + 1, depth, threshold, q, visit);
        sum += square(L, X + h, Y, h, level + 1, depth, threshold, q, visit);
        sum += square(L, X, Y + h, h, level + 1, depth, threshold, q, visit);
        sum += square(L, X + h, Y + h, h, level + 1, depth, threshold, q, visit);
        return sum * 0.25f;
    }
    visit(X, Y, share * 0.25f);
    visit(X + side, Y, share * 0.25f);
    visit(X, Y + side, share * 0.25f);
    visit(X + side, Y + side, share * 0.25f);
    return (c[0]->color + c[1]->color + c[2]->color + c[3]->color) * 0.25f;
}

}  // namespace

Ray latticeRay(const Tracer& tracer, int X, int Y, int steps) {
    Ray r;
    r.origin = tracer.camera().eye();
    // steps is a power of two: X / steps is exact.
    r.dir = tracer.camera().direction(float(X) / float(steps), float(Y) / float(steps));
    r.tnear = 0;
    return r;
}

void adaptiveSpan(const Tracer& tracer, int x0, int x1, int y0, int y1, Vec3* out, size_t stride, RayCounts& counts) {
    if (stride == 0) stride = size_t(x1 - x0);
    const RenderSettings& s = tracer.settings();
    Lattice L(tracer, counts, size_t(x1 - x0 + 1) * size_t(y1 - y0 + 1) * 2);
    NoVisit none;
    const int n = L.steps();
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            out[size_t(y - y0) * stride + size_t(x - x0)] =
                square(L, x * n, y * n, n, 0, s.aaDepth, s.aaThreshold, 1.f, none);
}

Vec3 adaptivePixel(const Tracer& tracer, int x, int y, RayCounts& counts, TraceRecorder* rec) {
    const RenderSettings& s = tracer.settings();
    if (!rec) {
        Vec3 c;
        adaptiveSpan(tracer, x, x + 1, y, y + 1, &c, 1, counts);
        return c;
    }
    // First the value and each corner's share, then the corners again with the recorder.
    RayCounts scratch;
    Lattice L(tracer, scratch, 16);
    std::vector<std::pair<uint64_t, float>> shares;  // in first-use order
    std::unordered_map<uint64_t, size_t> where;
    auto visit = [&](int X, int Y, float w) {
        const uint64_t key = (uint64_t(uint32_t(Y)) << 32) | uint32_t(X);
        auto [it, fresh] = where.try_emplace(key, shares.size());
        if (fresh)
            shares.push_back({key, w});
        else
            shares[it->second].second += w;
    };
    const int n = L.steps();
    const Vec3 color = square(L, x * n, y * n, n, 0, s.aaDepth, s.aaThreshold, 1.f, visit);
    const RayCone cone{0.f, tracer.camera().pixelSpread()};
    for (const auto& [key, w] : shares) {
        const Ray ray = latticeRay(tracer, int(uint32_t(key)), int(key >> 32), n);
        const int id = rec->beginRay(-1, RayKind::Primary, ray, Vec3(w), s.depth);
        int32_t object = -1;
        (void)tracer.traceSample(ray, cone, counts, object, rec, id);
    }
    return color;
}

}  // namespace specula
