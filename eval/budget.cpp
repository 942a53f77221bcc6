#include "eval/budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
    sp.samplings = {{AaMode::Fixed, 1, 0.1f, 2},
                    {AaMode::Fixed, 4, 0.1f, 2},
                    {AaMode::Fixed, 16, 0.1f, 2},
                    {AaMode::Adaptive, 1, 0.1f, 1},
                    {AaMode::Adaptive, 1, 0.03f, 2}};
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

/// Fastest of `runs` renders, in milliseconds; the first run's image and rays are kept.
double renderMs(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s, ThreadPool& pool, int runs,
                Image* image, RayCounts* rays) {
    double best = 1e300;
    Tracer tracer(scene, accel, s);
    for (int i = 0; i < runs; ++i) {
        Image img(s.width, s.height);
        RayCounts rc;
        const double t0 = nowSeconds();
        renderImage(tracer, pool, s.tileSize, img, rc);
        best = std::min(best, (nowSeconds() - t0) * 1e3);
        if (i == 0) {
            if (image) *image = std::move(img);
            if (rays) *rays = rc;
        }
    }
    return best;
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
        h.pod(int(m.lighting) | int(m.twoSided) << 1 | int(m.separateSpecular) << 2 | int(m.castShadow) << 3);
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
        for (float v : {t.lodBias, t.minLod, t.maxLod}) h.f(v);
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

std::vector<double> fitRayCosts(const std::vector<BudgetCandidate>& cand, const std::vector<RayCounts>& rays,
                                const std::vector<double>& ms) {
    const size_t n = cand.size();
    if (n == 0 || rays.size() != n || ms.size() != n) return {};
    auto features = [&](size_t i) {
        const RayCounts& r = rays[i];
        const double p = double(r.primary), sec = double(r.reflection + r.refraction);
        return std::vector<double>{1.0,
                                   p,
                                   double(r.shadow),
                                   sec,
                                   cand[i].mip == MipMode::Nearest ? p + sec : 0.0,
                                   cand[i].mip == MipMode::Trilinear ? p + sec : 0.0,
                                   cand[i].mip == MipMode::Aniso ? p + sec : 0.0};
    };
    const size_t kAll = features(0).size();
    std::vector<bool> used(kAll, false);
    for (size_t i = 0; i < n; ++i) {
        const std::vector<double> f = features(i);
        for (size_t k = 0; k < kAll; ++k) used[k] = used[k] || f[k] != 0.0;
    }
    std::vector<size_t> cols;
    for (size_t k = 0; k < kAll; ++k)
        if (used[k]) cols.push_back(k);
    const size_t m = cols.size();
    if (m == 0 || m > kAll || n < m) return {};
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
            A[a][m] += fa * ms[i];
        }
    }
    for (size_t c = 0; c < m; ++c) {
        size_t piv = c;
        for (size_t r = c + 1; r < m; ++r)
            if (std::fabs(A[r][c]) > std::fabs(A[piv][c])) piv = r;
        if (std::fabs(A[piv][c]) < 1e-9 * double(n)) return {};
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
        if (cols[c] != 0 && coef[cols[c]] < 0) return {};
    }
    std::vector<double> fitted;
    for (size_t i = 0; i < n; ++i) {
        const std::vector<double> f = features(i);
        double t = 0;
        for (size_t k = 0; k < kAll; ++k) t += coef[k] * f[k];
        fitted.push_back(std::max(1e-4, t));
    }
    return fitted;
}

std::vector<double> BudgetCalibration::predictedMs() const {
    std::vector<double> p;
    for (double t : modelMs.size() == lowMs.size() ? modelMs : lowMs)
        p.push_back(std::max(1e-3, fixedMs + (t - fixedMs) * pixelRatio));
    return p;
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
    k << "v2;scene=" << hex(sceneContentHash(scene)) << ";size=" << s.width << "x" << s.height << ";threads=" << threads
      << ";accel=" << toString(s.accel) << ";specular=" << toString(s.specular) << ";fresnel=" << toString(s.fresnel)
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

json calibrationJson(const BudgetCalibration& c) {
    json rows = json::array();
    for (size_t i = 0; i < c.candidates.size(); ++i) {
        json r = candidateJson(c.candidates[i]);
        r["low_ms"] = c.lowMs[i];
        r["model_ms"] = c.modelMs.size() == c.lowMs.size() ? json(c.modelMs[i]) : json(nullptr);
        r["rmse"] = c.error[i];
        r["rays"] = raysJson(c.rays[i]);
        rows.push_back(r);
    }
    return {
        {"key", c.key},          {"seconds", c.seconds},        {"low_width", c.lowWidth}, {"low_height", c.lowHeight},
        {"fixed_ms", c.fixedMs}, {"pixel_ratio", c.pixelRatio}, {"candidates", rows}};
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
        c.fixedMs = j.at("fixed_ms");
        c.pixelRatio = j.at("pixel_ratio");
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
            RayCounts rc;
            const json& ry = r.at("rays");
            rc.primary = ry.at("primary");
            rc.shadow = ry.at("shadow");
            rc.reflection = ry.at("reflection");
            rc.refraction = ry.at("refraction");
            c.rays.push_back(rc);
        }
    } catch (const std::exception&) {
        return false;  // unreadable or from another version: measured again and replaced
    }
    return !c.candidates.empty();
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
    RenderSettings low = s;
    low.width = std::min(s.width, std::max(16, int(std::lround(s.width / 4.0))));
    low.height = std::min(s.height, std::max(16, int(std::lround(s.height / 4.0))));
    c.lowWidth = low.width;
    c.lowHeight = low.height;
    // The reference: more samples and bounces than any candidate, the best filter.
    RenderSettings ref = low;
    ref.spp = 16;
    ref.depth = std::max(8, *std::max_element(space.depths.begin(), space.depths.end()));
    if (scene.features.textures) ref.mip = MipMode::Aniso;
    ref.cullThreshold = 0;
    ref.minWeight = 0;
    ref.aa = AaMode::Fixed;
    Image refImage;
    (void)renderMs(scene, accel, ref, pool, 1, &refImage, nullptr);
    for (const BudgetCandidate& k : c.candidates) {
        Image img;
        RayCounts rc;
        c.lowMs.push_back(renderMs(scene, accel, applyCandidate(low, k), pool, 1, &img, &rc));
        c.error.push_back(compareImages(img, refImage).rmse);
        c.rays.push_back(rc);
    }
    // One timed run each is noisy; the fit over all candidates is not.
    c.modelMs = fitRayCosts(c.candidates, c.rays, c.lowMs);
    const std::vector<double>& lowFit = c.modelMs.empty() ? c.lowMs : c.modelMs;
    // One full-size render of the cheapest candidate fits the fixed part F.
    const size_t cheapest = size_t(std::min_element(lowFit.begin(), lowFit.end()) - lowFit.begin());
    c.pixelRatio = double(s.width) * s.height / (double(low.width) * low.height);
    if (c.pixelRatio > 1.0) {
        const double fullMs =
            renderMs(scene, accel, applyCandidate(s, c.candidates[cheapest]), pool, 3, nullptr, nullptr);
        c.fixedMs = (c.pixelRatio * lowFit[cheapest] - fullMs) / (c.pixelRatio - 1.0);
    }
    c.seconds = nowSeconds() - t0;
    std::error_code ec;
    std::filesystem::create_directories(cacheDir, ec);
    if (ec) throw Error("budget cache " + cacheDir + ": cannot create the folder (" + ec.message() + ")");
    writeTextFileAtomic(c.file, calibrationJson(c).dump(1) + "\n");
    return c;
}

BudgetResult chooseForBudget(const RenderScene& scene, const Accelerator& accel, const RenderSettings& s,
                             ThreadPool& pool, double budgetMs, const std::string& cacheDir) {
    BudgetResult r;
    r.budgetMs = budgetMs;
    r.calibration = calibrateBudget(scene, accel, s, pool, cacheDir);
    const std::vector<double> predicted = r.calibration.predictedMs();
    r.choice = chooseWithinBudget(predicted, r.calibration.error, budgetMs);
    r.chosen = r.calibration.candidates[r.choice.index];
    r.predictedMs = predicted[r.choice.index];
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
                               {"error_metric", "rmse against spp 16, depth >= 8, aniso at the low resolution"}};
}

std::string budgetLine(const BudgetResult& r) {
    return "budget " + text::fmt("%g", r.budgetMs) + " ms: chose " + candidateText(r.chosen) + "; predicted " +
           text::fmt("%.2f", r.predictedMs) + " ms, RMSE " + text::fmt("%.4g", r.predictedError) + "; measured " +
           text::fmt("%.2f", r.measuredMs) + " ms (calibration " +
           (r.calibration.cached ? std::string("cached") : text::fmt("%.2f s", r.calibration.seconds)) + ", " +
           std::to_string(r.calibration.candidates.size()) + " candidates, " + r.calibration.file + ")";
}

}  // namespace specula
