#include "eval/budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/base/error.h"
#include "core/base/image.h"
#include "eval/bench.h"
#include "eval/format.h"
#include "eval/image_compare.h"

namespace specula {

using nlohmann::json;

bool operator==(const BudgetCandidate& a, const BudgetCandidate& b) {
    return a.depth == b.depth && a.spp == b.spp && a.mip == b.mip && a.cullThreshold == b.cullThreshold &&
           a.minWeight == b.minWeight && a.aa == b.aa && a.aaThreshold == b.aaThreshold && a.aaDepth == b.aaDepth;
}

BudgetSpace budgetSpaceFor(const RenderScene& scene, const RenderSettings& base) {
    BudgetSpace sp;
    const bool bounces = scene.features.mirrors || scene.features.dielectrics;
    sp.depths = bounces ? std::vector<int>{0, 1, 2, 4, 8} : std::vector<int>{base.depth};
    sp.minWeights = bounces ? std::vector<float>{0.f, 0.02f} : std::vector<float>{base.minWeight};
    // Fixed patterns at most 2x apart in cost (1.5x above 2 spp), so some candidate comes close to any budget.
    // Up to 32 spp (half the reference's 64), so a large budget on a cheap scene still buys a better image.
    for (int n : {1, 2, 3, 4, 6, 8, 11, 16, 23, 32}) sp.samplings.push_back({AaMode::Fixed, n, 0.1f, 2});
    sp.samplings.push_back({AaMode::Adaptive, 1, 0.1f, 1});
    sp.samplings.push_back({AaMode::Adaptive, 1, 0.03f, 2});
    sp.mips = scene.features.textures ? std::vector<MipMode>{MipMode::Off, MipMode::Trilinear, MipMode::Aniso}
                                      : std::vector<MipMode>{base.mip};
    sp.cullThresholds =
        scene.lights.size() > 1 ? std::vector<float>{0.f, 0.05f} : std::vector<float>{base.cullThreshold};
    return sp;
}

std::vector<BudgetCandidate> budgetCandidates(const BudgetSpace& sp) {
    std::vector<BudgetCandidate> out;
    for (int d : sp.depths)
        for (float w : sp.minWeights) {
            if (w > 0.f && d < 2) continue;
            for (const BudgetSampling& a : sp.samplings)
                for (MipMode m : sp.mips)
                    for (float c : sp.cullThresholds)
                        out.push_back({d, a.spp, m, c, w, a.aa, a.aaThreshold, a.aaDepth});
        }
    return out;
}

RenderSettings applyCandidate(RenderSettings s, const BudgetCandidate& c) {
    s.depth = c.depth;
    s.spp = c.spp;
    s.mip = c.mip;
    s.cullThreshold = c.cullThreshold;
    s.minWeight = c.minWeight;
    s.aa = c.aa;
    s.aaThreshold = c.aaThreshold;
    s.aaDepth = c.aaDepth;
    return s;
}

json candidateJson(const BudgetCandidate& c) {
    return {{"depth", c.depth},
            {"spp", c.spp},
            {"mip", toString(c.mip)},
            {"cull_threshold", c.cullThreshold},
            {"min_weight", c.minWeight},
            {"aa", toString(c.aa)},
            {"aa_threshold", c.aaThreshold},
            {"aa_depth", c.aaDepth}};
}

std::string candidateText(const BudgetCandidate& c) {
    const std::string sampling = c.aa == AaMode::Adaptive
                                     ? "aa adaptive (threshold " + text::fmt("%g", double(c.aaThreshold)) + ", depth " +
                                           std::to_string(c.aaDepth) + ")"
                                     : "spp " + std::to_string(c.spp);
    return "depth " + std::to_string(c.depth) + ", " + sampling + ", mip " + toString(c.mip) + ", cull threshold " +
           text::fmt("%g", double(c.cullThreshold)) + ", min weight " + text::fmt("%g", double(c.minWeight));
}

BudgetChoice chooseWithinBudget(const std::vector<double>& cost, const std::vector<double>& error, double budgetMs) {
    if (cost.empty() || cost.size() != error.size())
        throw Error("budget: " + std::to_string(cost.size()) + " costs for " + std::to_string(error.size()) +
                    " errors (need the same, at least one)");
    BudgetChoice c;
    bool any = false;
    for (size_t i = 0; i < cost.size(); ++i) {
        if (!(cost[i] <= budgetMs)) continue;
        if (!any || error[i] < error[c.index] || (error[i] == error[c.index] && cost[i] < cost[c.index])) c.index = i;
        any = true;
    }
    if (any) return c;
    c.fits = false;
    c.index = 0;
    for (size_t i = 1; i < cost.size(); ++i)
        if (cost[i] < cost[c.index]) c.index = i;
    c.warning = "no candidate is predicted to fit " + text::fmt("%g", budgetMs) + " ms; rendering the cheapest (" +
                text::fmt("%.3g", cost[c.index]) + " ms predicted)";
    return c;
}

namespace {

struct Fnv {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, size_t n) {
        const unsigned char* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) {
            h ^= b[i];
            h *= 1099511628211ull;
        }
    }
    template <class T>
    void pod(const T& v) {
        bytes(&v, sizeof v);
    }
    void f(float v) { pod(v); }
    void v3(const Vec3& v) {
        f(v.x);
        f(v.y);
        f(v.z);
    }
    void v4(const Vec4& v) {
        f(v.x);
        f(v.y);
        f(v.z);
        f(v.w);
    }
    void str(const std::string& s) {
        pod(s.size());
        bytes(s.data(), s.size());
    }
    template <class T>
    void vec(const std::vector<T>& v) {  // vectors of float-only types
        pod(v.size());
        if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
    }
};

void side(Fnv& h, const MaterialSide& s) {
    h.v4(s.emission);
    h.v4(s.ambient);
    h.v4(s.diffuse);
    h.v4(s.specular);
    h.f(s.shininess);
}

std::string hex(uint64_t v) {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
    return b;
}

double threadCpuMs() {
    timespec t{};
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0;
    return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

struct Timed {
    double wallMs = 0;
    double cpuMs = 0;  // the workers' thread time over the tiles: what the load does not stretch
};

/// One render as renderImage does it, timed on the wall and in CPU.
Timed timedRender(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s, ThreadPool& pool,
                  Image* image, RayCounts* rays, int repeat = 1) {
    Tracer tracer(scene, accel, s);
    Image img(s.width, s.height);
    const std::vector<TileRect> tiles = centreFirstTiles(s.width, s.height, s.tileSize);
    struct alignas(64) Worker {
        RayCounts rays;
        double cpuMs = 0;
    };
    std::vector<Worker> per(size_t(pool.size()));
    const double t0 = nowSeconds();
    pool.parallelFor(tiles.size(), [&](size_t i, int w) {
        const double c0 = threadCpuMs();
        const TileRect& t = tiles[i];
        for (int k = 0; k < repeat; ++k)
            renderTile(tracer, t, &img.at(t.x0, t.y0), size_t(img.width), per[size_t(w)].rays);
        per[size_t(w)].cpuMs += threadCpuMs() - c0;
    });
    Timed r;
    r.wallMs = (nowSeconds() - t0) * 1e3;
    RayCounts rc;
    for (const Worker& w : per) {
        rc += w.rays;
        r.cpuMs += w.cpuMs;
    }
    if (rays) *rays = rc;
    if (image) *image = std::move(img);
    return r;
}

double secondaryRays(const RayCounts& r) {
    return double(r.reflection + r.refraction + r.transparent);
}

}  // namespace

uint64_t sceneContentHash(const RenderScene& sc) {
    Fnv h;
    h.vec(sc.positions);
    h.vec(sc.normals);
    h.vec(sc.uvs);
    h.vec(sc.colors);
    h.vec(sc.triangles);
    h.vec(sc.triangleMaterial);
    h.pod(sc.materials.size());
    for (const Material& m : sc.materials) {
        side(h, m.front);
        side(h, m.back);
        h.pod(int(m.colorMode));
        h.pod(int(m.lighting) | int(m.twoSided) << 1 | int(m.separateSpecular) << 2 | int(m.castShadow) << 3 |
              int(m.localViewer) << 4);
        h.v4(m.globalAmbient);
        h.pod(m.lightMask);
        h.v3(m.reflective);
        h.f(m.refractiveIndex);
        h.v3(m.transmissive);
        h.pod(m.texture);
        h.pod(int(m.texEnv));
        h.v4(m.texEnvColor);
    }
    h.pod(sc.lights.size());
    for (const Light& l : sc.lights) {
        h.pod(l.lightNum);
        h.pod(int(l.directional) | int(l.headlight) << 1);
        h.v3(l.position);
        h.v3(l.direction);
        h.v3(l.spotDirection);
        for (float v :
             {l.spotExponent, l.spotCutoff, l.constantAttenuation, l.linearAttenuation, l.quadraticAttenuation})
            h.f(v);
        h.v4(l.ambient);
        h.v4(l.diffuse);
        h.v4(l.specular);
    }
    h.pod(sc.textures.size());
    for (const Texture& t : sc.textures) {
        h.str(t.format);
        for (int v : {int(t.baseFormat), int(t.wrapS), int(t.wrapT), int(t.magFilter), int(t.minFilter), int(t.minMip),
                      t.levelCount()})
            h.pod(v);
        h.v4(t.borderColor);
        for (float v : {t.lodBias, t.minLod, t.maxLod, t.maxAnisotropy}) h.f(v);
        for (int i = 0; i < t.levelCount(); ++i) {
            h.pod(t.level(i).width);
            h.pod(t.level(i).height);
            h.vec(t.level(i).texels);
        }
    }
    h.v3(sc.camera.eye);
    h.v3(sc.camera.center);
    h.v3(sc.camera.up);
    h.f(sc.camera.fovyDeg);
    h.v3(sc.background);
    h.pod(sc.origin.x);
    h.pod(sc.origin.y);
    h.pod(sc.origin.z);
    return h.h;
}

double BudgetCostModel::at(MipMode mip, double pixels, const RayCounts& r, bool adaptive) const {
    const double p = double(r.primary), sec = secondaryRays(r);
    return fixed + perPixel * pixels + (adaptive ? perAdaptivePixel * pixels : 0.0) + perPrimary * p +
           perShadow * double(r.shadow) + perSecondary * sec +
           perTexturedRay[mip == MipMode::Gl ? int(MipMode::Trilinear) : int(mip) & 3] * (p + sec);
}

BudgetCostModel fitCostModel(const std::vector<BudgetCostSample>& samples) {
    BudgetCostModel model;
    const size_t n = samples.size();
    if (n == 0) return model;
    auto features = [&](size_t i) {
        const BudgetCostSample& x = samples[i];
        const double p = double(x.rays.primary), sec = secondaryRays(x.rays);
        return std::vector<double>{1.0,
                                   x.pixels,
                                   p,
                                   double(x.rays.shadow),
                                   sec,
                                   x.mip == MipMode::Nearest ? p + sec : 0.0,
                                   x.mip == MipMode::Trilinear ? p + sec : 0.0,
                                   x.mip == MipMode::Aniso ? p + sec : 0.0,
                                   x.adaptive ? x.pixels : 0.0};
    };
    constexpr size_t kAll = 9;  // the features above
    std::vector<bool> used(kAll, false);
    for (size_t i = 0; i < n; ++i) {
        const std::vector<double> f = features(i);
        for (size_t k = 0; k < kAll; ++k) used[k] = used[k] || f[k] != 0.0;
    }
    // One size only: the pixels are the fixed part again.
    bool pixelsVary = false;
    for (size_t i = 1; i < n; ++i) pixelsVary = pixelsVary || samples[i].pixels != samples[0].pixels;
    used[1] = used[1] && pixelsVary;
    std::vector<size_t> cols;
    for (size_t k = 0; k < kAll; ++k)
        if (used[k]) cols.push_back(k);
    const size_t m = cols.size();
    if (m == 0 || m > kAll || n < m) return model;
    // Normal equations, columns scaled to unit size so the pivots compare.
    std::vector<double> scale(m, 0.0);
    for (size_t i = 0; i < n; ++i) {
        const std::vector<double> f = features(i);
        for (size_t a = 0; a < m; ++a) scale[a] = std::max(scale[a], std::fabs(f[cols[a]]));
    }
    std::vector<std::vector<double>> A(m, std::vector<double>(m + 1, 0.0));
    for (size_t i = 0; i < n; ++i) {
        const std::vector<double> f = features(i);
        for (size_t a = 0; a < m; ++a) {
            const double fa = f[cols[a]] / scale[a];
            for (size_t b = 0; b < m; ++b) A[a][b] += fa * f[cols[b]] / scale[b];
            A[a][m] += fa * samples[i].ms;
        }
    }
    for (size_t c = 0; c < m; ++c) {
        size_t piv = c;
        for (size_t r = c + 1; r < m; ++r)
            if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
        if (std::fabs(A[piv][c]) < 1e-9 * double(n)) return model;
        std::swap(A[c], A[piv]);
        for (size_t r = 0; r < m; ++r) {
            if (r == c) continue;
            const double k = A[r][c] / A[c][c];
            for (size_t q = c; q <= m; ++q) A[r][q] -= k * A[c][q];
        }
    }
    std::vector<double> coef(kAll, 0.0);
    for (size_t c = 0; c < m; ++c) {
        coef[cols[c]] = A[c][m] / A[c][c] / scale[c];
        // A negative fixed part is allowed (an affine fit); a negative cost per ray is noise winning.
        if (cols[c] != 0 && coef[cols[c]] < 0) return model;
    }
    model.ok = true;
    model.fixed = coef[0];
    model.perPixel = coef[1];
    model.perPrimary = coef[2];
    model.perShadow = coef[3];
    model.perSecondary = coef[4];
    model.perTexturedRay[int(MipMode::Nearest)] = coef[5];
    model.perTexturedRay[int(MipMode::Trilinear)] = coef[6];
    model.perTexturedRay[int(MipMode::Aniso)] = coef[7];
    model.perAdaptivePixel = coef[8];
    return model;
}

std::vector<double> fitRayCosts(const std::vector<BudgetCandidate>& cand, const std::vector<RayCounts>& rays,
                                const std::vector<double>& ms) {
    const size_t n = cand.size();
    if (n == 0 || rays.size() != n || ms.size() != n) return {};
    std::vector<BudgetCostSample> samples;
    for (size_t i = 0; i < n; ++i) samples.push_back({cand[i].mip, 0.0, rays[i], ms[i]});
    const BudgetCostModel model = fitCostModel(samples);
    if (!model.ok) return {};
    std::vector<double> fitted;
    for (size_t i = 0; i < n; ++i) fitted.push_back(std::max(1e-4, model.at(cand[i].mip, 0.0, rays[i])));
    return fitted;
}

RayCounts extrapolateRays(const RayCounts& a, double pixelsA, const RayCounts* b, double pixelsB, double pixels) {
    auto grow = [&](double ca, double cb) {
        double v;
        if (b && pixelsB > pixelsA && ca > 0 && cb > 0) {
            // Between the two sizes the count grew as pixels^e; assumed to go on so.
            const double e = std::clamp(std::log(cb / ca) / std::log(pixelsB / pixelsA), 0.0, 1.25);
            v = cb * std::pow(pixels / pixelsB, e);
        } else if (b && pixelsB > 0) {
            v = cb * pixels / pixelsB;
        } else {
            v = pixelsA > 0 ? ca * pixels / pixelsA : 0.0;
        }
        return std::max(0.0, v);
    };
    auto whole = [](double v) { return uint64_t(std::llround(v)); };
    RayCounts r;
    const double pa = double(a.primary), pb = b ? double(b->primary) : 0.0;
    if (b && pa > pixelsA && pb > pixelsB)
        r.primary = whole(pixels + grow(pa - pixelsA, pb - pixelsB));
    else
        r.primary = whole(grow(pa, pb));
    r.shadow = whole(grow(double(a.shadow), b ? double(b->shadow) : 0.0));
    r.reflection = whole(grow(double(a.reflection), b ? double(b->reflection) : 0.0));
    r.refraction = whole(grow(double(a.refraction), b ? double(b->refraction) : 0.0));
    r.transparent = whole(grow(double(a.transparent), b ? double(b->transparent) : 0.0));
    return r;
}

std::vector<double> BudgetCalibration::predictedMs() const {
    return fullCpuMs;
}

double BudgetProbe::wallPerCpu() const {
    if (!(modelCpuMs > 0) || runs == 0) return 0;
    // The frame with every tile twice costs one more probe's CPU: the difference is the wall per CPU
    // ms, free of what a frame costs whatever its work (waking the workers, waiting for the last tile).
    const double k = doubleWallMs > 0 ? (doubleWallMs - wallMs) / modelCpuMs : (wallMs - dispatchMs) / modelCpuMs;
    // Wall time cannot fall below the CPU time spread over every thread. A probe that seems faster
    // (its second pass finds the tiles in cache; the model overpredicts the CPU by up to a quarter)
    // is held there, which errs towards finishing under the budget.
    return std::max(1.0 / std::max(1, threads), k);
}

double BudgetProbe::fixedWallMs() const {
    if (!(modelCpuMs > 0) || runs == 0) return 0;
    return doubleWallMs > 0 ? std::max(0.0, wallMs - wallPerCpu() * modelCpuMs) : dispatchMs;
}

std::vector<double> predictWallMs(const std::vector<double>& cpuMs, const BudgetProbe& probe) {
    const double k = probe.wallPerCpu(), f = probe.fixedWallMs();
    std::vector<double> w;
    for (double c : cpuMs) w.push_back(k > 0 ? f + c * k : c);
    return w;
}

std::string budgetCacheDir() {
    std::string base;
    if (const char* d = std::getenv("SPECULA_CACHE_DIR"); d && *d) return std::string(d) + "/budget";
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        base = x;
    else if (const char* home = std::getenv("HOME"); home && *home)
        base = std::string(home) + "/.cache";
    else
        base = "/tmp";
    return base + "/specula/budget";
}

std::string budgetCacheKey(const RenderScene& scene, const RenderSettings& s, int threads, const BudgetSpace& sp) {
    const MachineInfo m = machineInfo();
    std::ostringstream k;
    k << "v3;scene=" << hex(sceneContentHash(scene)) << ";size=" << s.width << "x" << s.height << ";threads=" << threads
      << ";accel=" << toString(s.accel) << ";specular=" << toString(s.specular) << ";fresnel=" << toString(s.fresnel)
      << ";lighting=" << toString(s.lighting) << ";viewer=" << toString(s.viewer) << ";texgen=" << toString(s.texgen)
      << ";glass=" << toString(s.glassShadows) << ";tile=" << s.tileSize << ";cull=" << s.cullExact << s.cullSpotCone
      << s.cullBackFacing << ";depths=";
    for (int d : sp.depths) k << d << ",";
    k << ";weights=";
    for (float w : sp.minWeights) k << text::fmt("%.9g", double(w)) << ",";
    k << ";sampling=";
    for (const BudgetSampling& a : sp.samplings)
        k << toString(a.aa) << "/" << a.spp << "/" << text::fmt("%.9g", double(a.aaThreshold)) << "/" << a.aaDepth
          << ",";
    k << ";mip=";
    for (MipMode mm : sp.mips) k << toString(mm) << ",";
    k << ";thresholds=";
    for (float t : sp.cullThresholds) k << text::fmt("%.9g", double(t)) << ",";
    k << ";machine=" << m.cpu << "/" << m.cores;
    return k.str();
}

namespace {

json raysCacheJson(const RayCounts& r) {
    json j = raysJson(r);
    j["transparent"] = r.transparent;
    return j;
}

RayCounts raysFromJson(const json& ry) {
    RayCounts rc;
    rc.primary = ry.at("primary");
    rc.shadow = ry.at("shadow");
    rc.reflection = ry.at("reflection");
    rc.refraction = ry.at("refraction");
    rc.transparent = ry.at("transparent");
    return rc;
}

json modelJson(const BudgetCostModel& m) {
    return {
        {"ok", m.ok},
        {"fixed_ms", m.fixed},
        {"per_pixel_ms", m.perPixel},
        {"per_primary_ms", m.perPrimary},
        {"per_shadow_ms", m.perShadow},
        {"per_secondary_ms", m.perSecondary},
        {"per_textured_ray_ms", {m.perTexturedRay[0], m.perTexturedRay[1], m.perTexturedRay[2], m.perTexturedRay[3]}},
        {"per_adaptive_pixel_ms", m.perAdaptivePixel}};
}

json calibrationJson(const BudgetCalibration& c) {
    json rows = json::array();
    for (size_t i = 0; i < c.candidates.size(); ++i) {
        json r = candidateJson(c.candidates[i]);
        r["low_ms"] = c.lowMs[i];
        r["model_ms"] = c.modelMs.size() == c.lowMs.size() ? json(c.modelMs[i]) : json(nullptr);
        r["rmse"] = c.error[i];
        r["rays"] = raysCacheJson(c.rays[i]);
        r["half_ms"] = c.halfMs[i];
        r["half_rays"] = raysCacheJson(c.halfRays[i]);
        r["full_cpu_ms"] = c.fullCpuMs[i];
        rows.push_back(r);
    }
    return {{"key", c.key},
            {"seconds", c.seconds},
            {"low_width", c.lowWidth},
            {"low_height", c.lowHeight},
            {"half_width", c.halfWidth},
            {"half_height", c.halfHeight},
            {"fixed_ms", c.fixedMs},
            {"pixel_ratio", c.pixelRatio},
            {"model", modelJson(c.model)},
            {"candidates", rows}};
}

bool readCalibration(const std::string& file, const std::string& key, BudgetCalibration& c) {
    std::ifstream in(file);
    if (!in) return false;
    try {
        json j = json::parse(in);
        if (j.at("key").get<std::string>() != key) return false;
        c.seconds = j.at("seconds");
        c.lowWidth = j.at("low_width");
        c.lowHeight = j.at("low_height");
        c.halfWidth = j.at("half_width");
        c.halfHeight = j.at("half_height");
        c.fixedMs = j.at("fixed_ms");
        c.pixelRatio = j.at("pixel_ratio");
        const json& m = j.at("model");
        c.model.ok = m.at("ok");
        c.model.fixed = m.at("fixed_ms");
        c.model.perPixel = m.at("per_pixel_ms");
        c.model.perPrimary = m.at("per_primary_ms");
        c.model.perShadow = m.at("per_shadow_ms");
        c.model.perSecondary = m.at("per_secondary_ms");
        for (int k = 0; k < 4; ++k) c.model.perTexturedRay[k] = m.at("per_textured_ray_ms").at(size_t(k));
        c.model.perAdaptivePixel = m.at("per_adaptive_pixel_ms");
        for (const json& r : j.at("candidates")) {
            BudgetCandidate k;
            k.depth = r.at("depth");
            k.spp = r.at("spp");
            k.mip = parseMip(r.at("mip").get<std::string>(), "budget cache");
            k.cullThreshold = r.at("cull_threshold");
            k.minWeight = r.at("min_weight");
            k.aa = parseAa(r.at("aa").get<std::string>(), "budget cache");
            k.aaThreshold = r.at("aa_threshold");
            k.aaDepth = r.at("aa_depth");
            c.candidates.push_back(k);
            c.lowMs.push_back(r.at("low_ms"));
            if (!r.at("model_ms").is_null()) c.modelMs.push_back(r.at("model_ms"));
            c.error.push_back(r.at("rmse"));
            c.rays.push_back(raysFromJson(r.at("rays")));
            c.halfMs.push_back(r.at("half_ms"));
            c.halfRays.push_back(raysFromJson(r.at("half_rays")));
            c.fullCpuMs.push_back(r.at("full_cpu_ms"));
        }
    } catch (const std::exception&) {
        return false;  // unreadable or from another version: measured again and replaced
    }
    return !c.candidates.empty() && (c.modelMs.empty() || c.modelMs.size() == c.candidates.size());
}

double loadAverage1() {
    std::ifstream in("/proc/loadavg");
    double v = -1;
    if (!(in >> v)) return -1;
    return v;
}

}  // namespace

BudgetCalibration calibrateBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                                  ThreadPool& pool, const std::string& cacheDir) {
    const BudgetSpace space = budgetSpaceFor(scene, s);
    BudgetCalibration c;
    c.key = budgetCacheKey(scene, s, pool.size(), space);
    Fnv kh;
    kh.str(c.key);
    c.file = cacheDir + "/calibration-" + hex(kh.h) + ".json";
    {
        BudgetCalibration read;
        if (readCalibration(c.file, c.key, read) && read.candidates == budgetCandidates(space)) {
            read.key = c.key;
            read.file = c.file;
            read.cached = true;
            return read;
        }
    }
    const double t0 = nowSeconds();
    c.candidates = budgetCandidates(space);
    auto sized = [&](double divisor) {
        RenderSettings r = s;
        r.width = std::min(s.width, std::max(16, int(std::lround(s.width / divisor))));
        r.height = std::min(s.height, std::max(16, int(std::lround(s.height / divisor))));
        return r;
    };
    const RenderSettings low = sized(4.0), half = sized(2.0);
    c.lowWidth = low.width;
    c.lowHeight = low.height;
    const double fullPixels = double(s.width) * s.height, lowPixels = double(low.width) * low.height;
    const double halfPixels = double(half.width) * half.height;
    // A second size only between the low one and the full one.
    const bool twoSizes = halfPixels > lowPixels && halfPixels < fullPixels;
    if (twoSizes) {
        c.halfWidth = half.width;
        c.halfHeight = half.height;
    }
    // The reference: more samples and bounces than any candidate, the best filter.
    RenderSettings ref = low;
    ref.spp = 64;  // no candidate's pattern: a 16-spp reference would favour the 16-spp candidates
    ref.depth = std::max(8, *std::max_element(space.depths.begin(), space.depths.end()));
    if (scene.features.textures) ref.mip = MipMode::Aniso;
    ref.cullThreshold = 0;
    ref.minWeight = 0;
    ref.aa = AaMode::Fixed;
    Image refImage;
    (void)timedRender(scene, accel, ref, pool, &refImage, nullptr);  // also warms the caches
    std::vector<BudgetCostSample> samples;
    for (const BudgetCandidate& k : c.candidates) {
        Image img;
        RayCounts rc;
        const Timed t = timedRender(scene, accel, applyCandidate(low, k), pool, &img, &rc);
        c.lowMs.push_back(t.cpuMs);
        c.error.push_back(compareImages(img, refImage).rmse);
        c.rays.push_back(rc);
        const bool adaptive = k.aa == AaMode::Adaptive;
        samples.push_back({k.mip, lowPixels, rc, t.cpuMs, adaptive});
        // Adaptive antialiasing's samples do not grow with the pixels: a second size measures how
        // they do. The 1-spp candidates there too separate the cost per pixel from the fixed part.
        RayCounts hr;
        double hms = -1;
        if (twoSizes && (adaptive || k.spp == 1)) {
            hms = timedRender(scene, accel, applyCandidate(half, k), pool, nullptr, &hr).cpuMs;
            samples.push_back({k.mip, halfPixels, hr, hms, adaptive});
        }
        c.halfMs.push_back(hms);
        c.halfRays.push_back(hr);
    }
    // One timed run each is noisy; the fit over all of them is not.
    c.model = fitCostModel(samples);
    if (c.model.ok) {
        // The fitted cost model is linear in the pixels and rays, so it can be asked at the full size.
        for (size_t i = 0; i < c.candidates.size(); ++i)
            c.modelMs.push_back(std::max(
                1e-4, c.model.at(c.candidates[i].mip, lowPixels, c.rays[i], c.candidates[i].aa == AaMode::Adaptive)));
    }
    c.fixedMs = c.model.ok ? c.model.fixed : 0;
    c.pixelRatio = fullPixels / lowPixels;
    for (size_t i = 0; i < c.candidates.size(); ++i) {
        const bool second = c.halfMs[i] >= 0;
        const RayCounts full = extrapolateRays(c.rays[i], lowPixels, second ? &c.halfRays[i] : nullptr,
                                               second ? halfPixels : 0.0, fullPixels);
        double ms;
        if (c.model.ok) {
            ms = c.model.at(c.candidates[i].mip, fullPixels, full, c.candidates[i].aa == AaMode::Adaptive);
        } else {
            // No usable fit: the measured time scaled as the rays are.
            const double lowRays = double(c.rays[i].total()), fullRays = double(full.total());
            ms = lowRays > 0 ? c.lowMs[i] * fullRays / lowRays : c.lowMs[i] * c.pixelRatio;
        }
        c.fullCpuMs.push_back(std::max(1e-3, ms));
    }
    c.seconds = nowSeconds() - t0;
    std::error_code ec;
    std::filesystem::create_directories(cacheDir, ec);
    if (ec) throw Error("budget cache " + cacheDir + ": cannot create the folder (" + ec.message() + ")");
    writeTextFileAtomic(c.file, calibrationJson(c).dump(1) + "\n");
    return c;
}

BudgetResult chooseForBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                             ThreadPool& pool, double budgetMs, const std::string& cacheDir, int previewScale) {
    BudgetResult r;
    r.budgetMs = budgetMs;
    r.calibration = calibrateBudget(scene, accel, s, pool, cacheDir);
    const std::vector<double> cpu = r.calibration.predictedMs();
    // The probe: the cheapest candidate at the full size, as the load is now. Short renders
    // are scheduled differently on a busy machine, so it runs for at least ~90 ms.
    BudgetProbe& p = r.probe;
    p.threads = pool.size();
    std::vector<double> dispatch;
    for (int i = 0; i < 7; ++i) {
        const double t0 = nowSeconds();
        pool.parallelFor(size_t(pool.size()), [](size_t, int) {});
        dispatch.push_back((nowSeconds() - t0) * 1e3);
    }
    std::nth_element(dispatch.begin(), dispatch.begin() + 3, dispatch.end());
    p.dispatchMs = dispatch[3];
    p.candidate = size_t(std::min_element(cpu.begin(), cpu.end()) - cpu.begin());
    p.modelCpuMs = cpu[p.candidate];
    const RenderSettings probe = applyCandidate(s, r.calibration.candidates[p.candidate]);
    // Runs of the frame once and with every tile twice, alternated; the median of each: one run
    // that another process interrupted does not stand for the load.
    std::vector<double> once, twice, cpus;
    double total = 0;
    while (p.runs < 5 || (total < 90.0 && p.runs < 12)) {
        const Timed a = timedRender(scene, accel, probe, pool, nullptr, nullptr, 1);
        const Timed b = timedRender(scene, accel, probe, pool, nullptr, nullptr, 2);
        once.push_back(a.wallMs);
        twice.push_back(b.wallMs);
        cpus.push_back(a.cpuMs);
        total += a.wallMs + b.wallMs;
        ++p.runs;
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    p.wallMs = median(once);
    p.doubleWallMs = median(twice);
    p.cpuMs = median(cpus);
    r.loadAverage = loadAverage1();
    std::vector<double> predicted = predictWallMs(cpu, p);
    if (previewScale > 1) {
        // The preview costs what the candidate cost at the calibration's low size, scaled to the preview's pixels.
        const BudgetCalibration& c = r.calibration;
        const double previewPixels =
            double((s.width + previewScale - 1) / previewScale) * double((s.height + previewScale - 1) / previewScale);
        const double lowPixels = double(c.lowWidth) * c.lowHeight;
        std::vector<double> preview;
        for (double ms : c.lowMs) preview.push_back(ms * previewPixels / lowPixels);
        const std::vector<double> previewWall = predictWallMs(preview, p);
        for (size_t i = 0; i < predicted.size(); ++i) predicted[i] += previewWall[i];
    }
    r.choice = chooseWithinBudget(predicted, r.calibration.error, budgetMs);
    r.chosen = r.calibration.candidates[r.choice.index];
    r.predictedMs = predicted[r.choice.index];
    r.predictedCpuMs = cpu[r.choice.index];
    r.predictedError = r.calibration.error[r.choice.index];
    r.settings = applyCandidate(s, r.chosen);
    return r;
}

void addBudgetJson(json& j, const BudgetResult& r) {
    j["budget_ms"] = r.budgetMs;
    j["predicted_ms"] = r.predictedMs;
    j["measured_ms"] = r.measuredMs;
    j["predicted_error"] = r.predictedError;
    j["chosen"] = candidateJson(r.chosen);
    j["budget_fits"] = r.choice.fits;
    j["budget_warning"] = r.choice.warning;
    j["budget_calibration"] = {{"file", r.calibration.file},
                               {"cached", r.calibration.cached},
                               {"seconds", r.calibration.seconds},
                               {"low_width", r.calibration.lowWidth},
                               {"low_height", r.calibration.lowHeight},
                               {"candidates", r.calibration.candidates.size()},
                               {"fixed_ms", r.calibration.fixedMs},
                               {"error_metric", "rmse against spp 16, depth >= 8, aniso at the low resolution"},
                               {"half_width", r.calibration.halfWidth},
                               {"half_height", r.calibration.halfHeight},
                               {"time", "cpu ms of the workers"}};
    j["predicted_cpu_ms"] = r.predictedCpuMs;
    j["measured_cpu_ms"] = r.measuredCpuMs;
    j["budget_probe"] = {{"candidate", candidateJson(r.calibration.candidates[r.probe.candidate])},
                         {"runs", r.probe.runs},
                         {"wall_ms", r.probe.wallMs},
                         {"cpu_ms", r.probe.cpuMs},
                         {"model_cpu_ms", r.probe.modelCpuMs},
                         {"dispatch_ms", r.probe.dispatchMs},
                         {"double_wall_ms", r.probe.doubleWallMs},
                         {"fixed_wall_ms", r.probe.fixedWallMs()},
                         {"wall_per_cpu", r.probe.wallPerCpu()}};
    j["load_average"] = r.loadAverage;
}

std::string budgetLine(const BudgetResult& r) {
    return "budget " + text::fmt("%g", r.budgetMs) + " ms: chose " + candidateText(r.chosen) + "; predicted " +
           text::fmt("%.2f", r.predictedMs) + " ms, RMSE " + text::fmt("%.4g", r.predictedError) + "; measured " +
           text::fmt("%.2f", r.measuredMs) + " ms" +
           (r.choice.fits ? std::string() : " (nothing is predicted to fit: the cheapest was rendered)") +
           " (calibration " +
           (r.calibration.cached ? std::string("cached") : text::fmt("%.2f s", r.calibration.seconds)) + ", " +
           std::to_string(r.calibration.candidates.size()) + " candidates, " + r.calibration.file + "; probe " +
           text::fmt("%.3f", r.probe.wallPerCpu()) + " wall ms per CPU ms, load " + text::fmt("%.2f", r.loadAverage) +
           ")";
}

}  // namespace specula
