// The time budget (eval/budget.h): the choice among candidates as a pure
// function of predicted costs and errors (a synthetic cost model and error
// table), the calibration cache (hit, miss, invalidated when the scene
// changes), and `render --budget-ms` reporting its fields. A budget run's
// measured time against its budget is printed, never asserted.
#include "eval/budget.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "tests/test_util.h"

using namespace specula;
using nlohmann::json;

namespace {

/// A synthetic candidate: its ray counts and an error that falls with
/// samples and bounces, as a real table does.
struct Synthetic {
    int depth, spp;
    double primary, secondary;
};

std::vector<Synthetic> syntheticTable() {
    std::vector<Synthetic> t;
    for (int d : {0, 1, 2, 4})
        for (int n : {1, 2, 4, 8, 16}) t.push_back({d, n, 1000.0 * n, 1000.0 * n * (d == 0 ? 0.3 : 0.3 + 0.5 * d)});
    return t;
}

/// Cost model: microseconds per primary and per secondary ray, plus a fixed part.
std::vector<double> syntheticCost(const std::vector<Synthetic>& t) {
    std::vector<double> c;
    for (const Synthetic& s : t) c.push_back(0.5 + 0.002 * s.primary + 0.003 * s.secondary);
    return c;
}

std::vector<double> syntheticError(const std::vector<Synthetic>& t) {
    std::vector<double> e;
    for (const Synthetic& s : t) e.push_back(0.1 / std::sqrt(double(s.spp)) + 0.05 / (1.0 + s.depth));
    return e;
}

}  // namespace

TEST(BudgetChoice, PicksTheLeastErrorWithinTheBudget) {
    const auto t = syntheticTable();
    const auto cost = syntheticCost(t), err = syntheticError(t);
    for (double budget : {3.5, 10.0, 25.0, 60.0, 200.0}) {
        BudgetChoice c = chooseWithinBudget(cost, err, budget);
        ASSERT_TRUE(c.fits) << budget;
        EXPECT_TRUE(c.warning.empty());
        EXPECT_LE(cost[c.index], budget);
        for (size_t i = 0; i < cost.size(); ++i)
            if (cost[i] <= budget) {
                EXPECT_LE(err[c.index], err[i]) << "budget " << budget << ", candidate " << i;
            }
    }
    // Everything fits: the least error of all (depth 4, spp 16).
    BudgetChoice all = chooseWithinBudget(cost, err, 1e9);
    EXPECT_EQ(t[all.index].depth, 4);
    EXPECT_EQ(t[all.index].spp, 16);
}

TEST(BudgetChoice, TooSmallABudgetGivesTheCheapestWithAWarning) {
    const auto t = syntheticTable();
    const auto cost = syntheticCost(t), err = syntheticError(t);
    BudgetChoice c = chooseWithinBudget(cost, err, 3.3);  // the cheapest costs 3.4 ms
    EXPECT_FALSE(c.fits);
    EXPECT_NE(c.warning.find("no candidate"), std::string::npos) << c.warning;
    for (size_t i = 0; i < cost.size(); ++i) EXPECT_LE(cost[c.index], cost[i]);
    EXPECT_EQ(t[c.index].depth, 0);
    EXPECT_EQ(t[c.index].spp, 1);
}

TEST(BudgetChoice, MoreBudgetNeverChoosesAWorseError) {
    const auto t = syntheticTable();
    const auto cost = syntheticCost(t), err = syntheticError(t);
    double lastErr = 1e300;
    int changes = 0;
    for (double budget = 3.4; budget < 150; budget *= 1.07) {
        BudgetChoice c = chooseWithinBudget(cost, err, budget);
        ASSERT_TRUE(c.fits) << budget;
        EXPECT_LE(err[c.index], lastErr) << "budget " << budget;
        if (err[c.index] < lastErr) ++changes;
        lastErr = err[c.index];
    }
    EXPECT_GE(changes, 5) << "the sweep should move through several choices";
}

TEST(BudgetChoice, TiesAreDecidedTheSameWayEveryTime) {
    // Equal errors: the cheaper wins; equal error and cost: the lower index.
    const std::vector<double> cost{5, 3, 3, 4, 9};
    const std::vector<double> err{0.2, 0.1, 0.1, 0.1, 0.05};
    for (int rep = 0; rep < 3; ++rep) {
        BudgetChoice c = chooseWithinBudget(cost, err, 6);
        EXPECT_TRUE(c.fits);
        EXPECT_EQ(c.index, 1u);
    }
    // Several equally cheap when none fits: the lowest index.
    BudgetChoice none = chooseWithinBudget({7, 2, 2, 8}, {0.1, 0.3, 0.2, 0.0}, 1);
    EXPECT_FALSE(none.fits);
    EXPECT_EQ(none.index, 1u);
    EXPECT_THROW(chooseWithinBudget({}, {}, 5), Error);
    EXPECT_THROW(chooseWithinBudget({1, 2}, {0.1}, 5), Error);
}

TEST(BudgetSpace, VariesOnlyWhatTheSceneUses) {
    RenderScene plain;  // no mirrors, no textures, one light
    plain.lights.resize(1);
    RenderSettings base;
    base.depth = 3;
    BudgetSpace sp = budgetSpaceFor(plain, base);
    EXPECT_EQ(sp.depths, std::vector<int>{3});
    EXPECT_EQ(sp.mips.size(), 1u);
    EXPECT_EQ(sp.cullThresholds.size(), 1u);
    EXPECT_EQ(sp.minWeights.size(), 1u);
    EXPECT_EQ(budgetCandidates(sp).size(), sp.samplings.size());
    plain.features.mirrors = true;
    plain.features.textures = true;
    plain.lights.resize(3);
    sp = budgetSpaceFor(plain, base);
    EXPECT_GT(sp.depths.size(), 1u);
    EXPECT_GT(sp.mips.size(), 1u);
    EXPECT_GT(sp.cullThresholds.size(), 1u);
    EXPECT_GT(sp.minWeights.size(), 1u);
    // Depths below 2 get no positive min weight.
    size_t shallow = 0;
    for (int d : sp.depths) shallow += d < 2;
    const size_t rest = sp.samplings.size() * sp.mips.size() * sp.cullThresholds.size();
    EXPECT_EQ(budgetCandidates(sp).size(),
              (sp.depths.size() * sp.minWeights.size() - shallow * (sp.minWeights.size() - 1)) * rest);
    bool adaptive = false;
    for (const BudgetCandidate& c : budgetCandidates(sp)) adaptive |= c.aa == AaMode::Adaptive;
    EXPECT_TRUE(adaptive);
    // Fixed patterns from 1 to 32 spp (below the reference's 64), each at most twice the one before: a budget between
    // two of them is not left half spent for want of a candidate.
    std::vector<int> fixedSpp;
    for (const BudgetSampling& a : sp.samplings)
        if (a.aa == AaMode::Fixed) fixedSpp.push_back(a.spp);
    ASSERT_GE(fixedSpp.size(), 5u);
    EXPECT_EQ(fixedSpp.front(), 1);
    EXPECT_EQ(fixedSpp.back(), 32);
    for (size_t i = 1; i < fixedSpp.size(); ++i) {
        EXPECT_GT(fixedSpp[i], fixedSpp[i - 1]);
        EXPECT_LE(fixedSpp[i], 2 * fixedSpp[i - 1]);
    }
}

TEST(BudgetCache, HitMissAndInvalidatedWhenTheSceneChanges) {
    test::TempDir dir;
    RenderSettings s;
    s.width = 64;
    s.height = 40;
    s.threads = 2;
    PreparedScene ps = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    ThreadPool pool(2);
    BudgetCalibration first = calibrateBudget(ps.scene, *ps.accel, s, pool, dir.path());
    EXPECT_FALSE(first.cached);
    EXPECT_GT(first.seconds, 0);
    EXPECT_TRUE(std::filesystem::exists(first.file));
    EXPECT_EQ(first.lowWidth, 16);
    ASSERT_EQ(first.candidates.size(), first.lowMs.size());
    ASSERT_EQ(first.candidates.size(), first.error.size());
    ASSERT_GT(first.candidates.size(), 10u);
    // Measured errors: more samples at depth 8, aniso, no threshold come closer to the reference.
    auto errorOf = [&](int spp) {
        for (size_t i = 0; i < first.candidates.size(); ++i)
            if (first.candidates[i] == BudgetCandidate{8, spp, MipMode::Aniso, 0.f, 0.f}) return first.error[i];
        ADD_FAILURE() << "no candidate depth 8, spp " << spp;
        return 0.0;
    };
    EXPECT_LT(errorOf(16), errorOf(1));
    for (double ms : first.predictedMs()) EXPECT_GT(ms, 0);
    // Adaptive and 1-spp candidates were measured at a second size too.
    ASSERT_EQ(first.halfWidth, 32);
    ASSERT_EQ(first.halfMs.size(), first.candidates.size());
    for (size_t i = 0; i < first.candidates.size(); ++i) {
        const bool adaptive = first.candidates[i].aa == AaMode::Adaptive;
        EXPECT_EQ(first.halfMs[i] >= 0, adaptive || first.candidates[i].spp == 1) << candidateText(first.candidates[i]);
        if (adaptive) {
            EXPECT_GT(first.halfRays[i].primary, first.rays[i].primary);
        }
    }

    BudgetCalibration again = calibrateBudget(ps.scene, *ps.accel, s, pool, dir.path());
    EXPECT_TRUE(again.cached);
    EXPECT_EQ(again.file, first.file);
    EXPECT_EQ(again.candidates, first.candidates);
    EXPECT_EQ(again.lowMs, first.lowMs);
    EXPECT_EQ(again.error, first.error);
    EXPECT_EQ(again.predictedMs(), first.predictedMs());
    EXPECT_EQ(again.halfMs, first.halfMs);
    EXPECT_EQ(again.model.perPrimary, first.model.perPrimary);

    // Another size is another key.
    RenderSettings bigger = s;
    bigger.width = 80;
    EXPECT_FALSE(calibrateBudget(ps.scene, *ps.accel, bigger, pool, dir.path()).cached);

    // An edited light: the scene's content changed, the cache is not used.
    const uint64_t before = sceneContentHash(ps.scene);
    ps.scene.lights.back().diffuse = {0.1f, 0.9f, 0.2f, 1};
    EXPECT_NE(sceneContentHash(ps.scene), before);
    BudgetCalibration edited = calibrateBudget(ps.scene, *ps.accel, s, pool, dir.path());
    EXPECT_FALSE(edited.cached);
    EXPECT_NE(edited.key, first.key);
    EXPECT_NE(edited.file, first.file);
    EXPECT_TRUE(calibrateBudget(ps.scene, *ps.accel, s, pool, dir.path()).cached);

    // A damaged cache file is measured again and replaced.
    { std::ofstream(first.file, std::ios::trunc) << "{ not json"; }
    PreparedScene fresh = prepareSceneFile(test::sourcePath("scenes/mirror-lights.osgt"), s);
    BudgetCalibration repaired = calibrateBudget(fresh.scene, *fresh.accel, s, pool, dir.path());
    EXPECT_FALSE(repaired.cached);
    EXPECT_EQ(repaired.key, first.key);
    EXPECT_TRUE(calibrateBudget(fresh.scene, *fresh.accel, s, pool, dir.path()).cached);
}

TEST(BudgetCli, RenderReportsPredictedAndMeasured) {
    test::TempDir dir;
    const std::string env = "SPECULA_CACHE_DIR=" + dir.path();
    for (const char* scene : {"scenes/mirror-lights.osgt", "scenes/glass.osgt", "scenes/cornell-box.osgt"}) {
        for (const char* budget : {"2", "40"}) {
            const std::string out = dir.file("b.png"), timings = dir.file("b.json");
            std::string text;
            int rc = test::runSpecula(std::string("render ") + test::sourcePath(scene) +
                                          " --width 96 --height 60 --threads 2 --quiet --budget-ms " + budget +
                                          " --out " + out + " --timings " + timings,
                                      &text, env);
            ASSERT_EQ(rc, 0) << text;
            EXPECT_NE(text.find("budget " + std::string(budget) + " ms: chose depth"), std::string::npos) << text;
            std::ifstream in(timings);
            json j = json::parse(in);
            for (const char* k : {"budget_ms", "predicted_ms", "measured_ms", "predicted_error"})
                ASSERT_TRUE(j.contains(k) && j[k].is_number()) << k;
            EXPECT_EQ(j["budget_ms"].get<double>(), std::stod(budget));
            EXPECT_GT(j["predicted_ms"].get<double>(), 0);
            EXPECT_GT(j["measured_ms"].get<double>(), 0);
            EXPECT_GE(j["predicted_error"].get<double>(), 0);
            ASSERT_TRUE(j["chosen"].is_object());
            for (const char* k :
                 {"depth", "spp", "mip", "cull_threshold", "min_weight", "aa", "aa_threshold", "aa_depth"})
                EXPECT_TRUE(j["chosen"].contains(k)) << k;
            // The render used the chosen settings.
            EXPECT_EQ(j["settings"]["depth"], j["chosen"]["depth"]);
            EXPECT_EQ(j["settings"]["spp"], j["chosen"]["spp"]);
            if (j["settings"].contains("aa")) {
                EXPECT_EQ(j["settings"]["aa"], j["chosen"]["aa"]);
            }
            EXPECT_TRUE(j["budget_calibration"]["file"].is_string());
            // The load probe and the CPU the model predicted and the render used.
            EXPECT_GT(j["budget_probe"]["wall_per_cpu"].get<double>(), 0);
            EXPECT_GE(j["budget_probe"]["runs"].get<int>(), 5);
            EXPECT_GT(j["predicted_cpu_ms"].get<double>(), 0);
            EXPECT_GT(j["measured_cpu_ms"].get<double>(), 0);
            const json& probe = j["budget_probe"];
            EXPECT_NEAR(j["predicted_ms"].get<double>(),
                        probe["fixed_wall_ms"].get<double>() +
                            j["predicted_cpu_ms"].get<double>() * probe["wall_per_cpu"].get<double>(),
                        1e-6 * j["predicted_ms"].get<double>());
            EXPECT_TRUE(j.contains("load_average"));
            // Reported, not asserted: timing on a shared machine is no test.
            std::cout << "[budget] " << scene << " 96x60 budget " << budget << " ms: predicted " << j["predicted_ms"]
                      << " ms, measured " << j["measured_ms"] << " ms, fits " << j["budget_fits"] << "\n";
        }
    }
    std::string text;
    EXPECT_EQ(test::runSpecula(
                  "render " + test::sourcePath("scenes/glass.osgt") + " --budget-ms -3 --out " + dir.file("x.png"),
                  &text, env),
              1)
        << text;
    EXPECT_NE(text.find("--budget-ms"), std::string::npos) << text;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(BudgetCostFit, RecoversTheCostPerRayOfASyntheticModel) {
    // Times made from known costs per ray and a fixed part: the fit gives them back.
    std::vector<BudgetCandidate> cand;
    std::vector<RayCounts> rays;
    std::vector<double> ms;
    for (int d : {0, 1, 2})
        for (int n : {1, 2, 4})
            for (MipMode m : {MipMode::Off, MipMode::Aniso}) {
                cand.push_back({d, n, m, 0.f});
                RayCounts r;
                r.primary = uint64_t(1000 * n);
                r.shadow = uint64_t(700 * n + 13 * d);
                r.reflection = uint64_t(300 * n * d);
                rays.push_back(r);
                const double sec = double(r.reflection);
                ms.push_back(0.2 + 1e-4 * r.primary + 2e-4 * r.shadow + 3e-4 * sec +
                             (m == MipMode::Aniso ? 5e-5 * (r.primary + sec) : 0.0));
            }
    std::vector<double> fit = fitRayCosts(cand, rays, ms);
    ASSERT_EQ(fit.size(), ms.size());
    for (size_t i = 0; i < ms.size(); ++i) EXPECT_NEAR(fit[i], ms[i], 1e-6 * ms[i]) << i;
    // A negative cost per ray is refused: the fit is then not used.
    std::vector<double> backwards = ms;
    for (size_t i = 0; i < ms.size(); ++i) backwards[i] = 10.0 - 1e-3 * double(rays[i].primary);
    EXPECT_TRUE(fitRayCosts(cand, rays, backwards).empty());
}

namespace {

/// A synthetic renderer's rays at `pixels`: fixed sampling grows with the
/// area; adaptive antialiasing's refined samples grow as pixels^0.6 (edges).
RayCounts syntheticRays(bool adaptive, int depth, double pixels) {
    RayCounts r;
    const double primary = pixels + (adaptive ? 40.0 * std::pow(pixels, 0.6) : 0.0);
    r.primary = uint64_t(std::llround(primary));
    r.shadow = uint64_t(std::llround(0.5 * pixels + (0.3 + 0.02 * depth * depth) * primary));
    r.reflection = uint64_t(std::llround(0.3 * depth * primary));
    return r;
}

/// Its CPU milliseconds: a fixed part, a cost per pixel and per ray.
double syntheticCpu(const RayCounts& r, double pixels, MipMode mip, bool adaptive) {
    return 0.3 + 2e-5 * pixels + (adaptive ? 7e-5 * pixels : 0.0) + 1e-4 * double(r.primary) + 2e-4 * double(r.shadow) +
           3e-4 * double(r.reflection) + (mip == MipMode::Aniso ? 6e-5 * double(r.primary + r.reflection) : 0.0);
}

}  // namespace

TEST(BudgetCostFit, RecoversTheCostPerPixelFromTwoSizes) {
    const double low = 32 * 19, half = 64 * 38, full = 128 * 76;
    std::vector<BudgetCostSample> samples;
    for (bool adaptive : {false, true})
        for (int d : {0, 1, 4})
            for (MipMode m : {MipMode::Off, MipMode::Aniso})
                for (double px : {low, half}) {
                    if (!adaptive && d != 0 && px == half) continue;  // as the calibration: a few at the second size
                    const RayCounts r = syntheticRays(adaptive, d, px);
                    samples.push_back({m, px, r, syntheticCpu(r, px, m, adaptive), adaptive});
                }
    const BudgetCostModel model = fitCostModel(samples);
    ASSERT_TRUE(model.ok);
    EXPECT_NEAR(model.fixed, 0.3, 1e-6);
    EXPECT_NEAR(model.perPixel, 2e-5, 1e-9);
    EXPECT_NEAR(model.perPrimary, 1e-4, 1e-9);
    EXPECT_NEAR(model.perShadow, 2e-4, 1e-9);
    EXPECT_NEAR(model.perSecondary, 3e-4, 1e-9);
    EXPECT_NEAR(model.perTexturedRay[int(MipMode::Aniso)], 6e-5, 1e-9);
    EXPECT_NEAR(model.perAdaptivePixel, 7e-5, 1e-9);
    // Asked at a size it never saw, it gives the synthetic cost there.
    for (bool adaptive : {false, true}) {
        const RayCounts r = syntheticRays(adaptive, 4, full);
        EXPECT_NEAR(model.at(MipMode::Aniso, full, r, adaptive), syntheticCpu(r, full, MipMode::Aniso, adaptive), 1e-6);
    }
    // A negative cost per ray is refused.
    std::vector<BudgetCostSample> backwards = samples;
    for (BudgetCostSample& x : backwards) x.ms = 50.0 - 1e-3 * double(x.rays.primary);
    EXPECT_FALSE(fitCostModel(backwards).ok);
}

TEST(BudgetRays, AdaptiveSamplesGrowByTheirOwnExponent) {
    const double low = 128 * 76, half = 255 * 151, full = 510 * 302;
    // Fixed sampling from one size: in proportion to the pixels.
    const RayCounts fixedLow = syntheticRays(false, 2, low);
    const RayCounts fixedFull = extrapolateRays(fixedLow, low, nullptr, 0, full);
    EXPECT_NEAR(double(fixedFull.primary), full, 1.0);
    EXPECT_NEAR(double(fixedFull.reflection), double(fixedLow.reflection) * full / low, 1.0);
    EXPECT_NEAR(double(fixedFull.shadow), double(fixedLow.shadow) * full / low, 1.0);
    // Adaptive: a pure power law between the sizes is followed to the full size; for the
    // primaries, the ones beyond one per pixel.
    RayCounts a, b;
    a.primary = uint64_t(low) + 1000;
    b.primary = uint64_t(half + std::llround(1000 * std::pow(half / low, 0.6)));
    a.shadow = 800;
    b.shadow = 800 * 4;  // grows with the area
    a.refraction = 0;    // none at either size stays none
    const RayCounts f = extrapolateRays(a, low, &b, half, full);
    EXPECT_NEAR(double(f.primary), full + 1000 * std::pow(full / low, 0.6), 2.0);
    EXPECT_NEAR(double(f.shadow), 800.0 * 4 * std::pow(full / half, std::log(4.0) / std::log(half / low)), 2.0);
    EXPECT_EQ(f.refraction, 0u);
    // The synthetic adaptive renderer: its full-size rays from the two low sizes, within 0.1 %,
    // where scaling the quarter size by the pixels (the old model) is far off.
    const RayCounts ql = syntheticRays(true, 2, low), qh = syntheticRays(true, 2, half);
    const RayCounts truth = syntheticRays(true, 2, full);
    const RayCounts two = extrapolateRays(ql, low, &qh, half, full);
    EXPECT_NEAR(double(two.primary), double(truth.primary), 1e-3 * double(truth.primary));
    const RayCounts linear = extrapolateRays(ql, low, nullptr, 0, full);
    EXPECT_GT(std::fabs(double(linear.primary) - double(truth.primary)), 0.1 * double(truth.primary));
}

TEST(BudgetProbe, TheLoadNowScalesThePredictionsAndTheChoice) {
    const auto t = syntheticTable();
    const auto cpu = syntheticCost(t), err = syntheticError(t);
    BudgetProbe idle, busy;
    idle.modelCpuMs = busy.modelCpuMs = cpu[0];
    idle.runs = busy.runs = 3;
    idle.threads = busy.threads = 2;
    // A frame costs 0.02 ms whatever its work on the idle machine, 0.5 ms on the busy one (waking
    // the workers, waiting for the last tile); the frame with every tile twice costs one more frame's CPU.
    idle.wallMs = 0.02 + 0.5 * cpu[0];  // two threads on an idle machine
    idle.doubleWallMs = 0.02 + 1.0 * cpu[0];
    busy.wallMs = 0.5 + 2.0 * cpu[0];  // other processes take three quarters of the cores
    busy.doubleWallMs = 0.5 + 4.0 * cpu[0];
    EXPECT_NEAR(idle.wallPerCpu(), 0.5, 1e-12);
    EXPECT_NEAR(busy.wallPerCpu(), 2.0, 1e-12);
    EXPECT_NEAR(idle.fixedWallMs(), 0.02, 1e-12);
    EXPECT_NEAR(busy.fixedWallMs(), 0.5, 1e-12);
    // Without the doubled frame, the empty dispatch stands for the fixed part.
    BudgetProbe single = busy;
    single.doubleWallMs = 0;
    single.dispatchMs = 0.5;
    EXPECT_NEAR(single.wallPerCpu(), 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(single.fixedWallMs(), 0.5);
    const std::vector<double> wIdle = predictWallMs(cpu, idle), wBusy = predictWallMs(cpu, busy);
    for (size_t i = 0; i < cpu.size(); ++i) {
        EXPECT_NEAR(wIdle[i], 0.02 + 0.5 * cpu[i], 1e-9);
        EXPECT_NEAR(wBusy[i], 0.5 + 2.0 * cpu[i], 1e-9);
    }
    // A probe that went faster than two threads can is held at what two threads can.
    BudgetProbe odd = idle;
    odd.doubleWallMs = odd.wallMs + 0.05 * cpu[0];
    EXPECT_DOUBLE_EQ(odd.wallPerCpu(), 0.5);
    // The same budget buys less on the busy machine: a cheaper, worse choice, still within it.
    const double budget = 30;
    const BudgetChoice ci = chooseWithinBudget(wIdle, err, budget), cb = chooseWithinBudget(wBusy, err, budget);
    ASSERT_TRUE(ci.fits);
    ASSERT_TRUE(cb.fits);
    EXPECT_LE(wBusy[cb.index], budget);
    EXPECT_LT(cpu[cb.index], cpu[ci.index]);
    EXPECT_GT(err[cb.index], err[ci.index]);
    // And a budget the busy machine cannot meet says so.
    EXPECT_FALSE(chooseWithinBudget(wBusy, err, 0.9 * wBusy[0]).fits);
    // No probe: the CPU prediction stands.
    EXPECT_EQ(predictWallMs(cpu, BudgetProbe{}), cpu);
}
