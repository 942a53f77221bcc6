// `specula bench --culling`: the rays and time each culling rule saves.
#include "eval/bench_culling.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/base/thread_pool.h"
#include "core/render/renderer.h"
#include "core/scene/loader.h"
#include "eval/format.h"
#include "eval/perceptual.h"

namespace specula {

using text::fmt;

namespace {

struct Config {
    CullingRow row;
    std::vector<double> times;
    Image image;
};

std::string fmtSeconds(double v) {
    return fmt(v < 0.01 ? "%.5f" : "%.4f", v);
}

std::string fmtError(const ImageError& e, bool identical8) {
    if (identical8 && e.maxError == 0) return "identical";
    return "RMSE " + fmt("%.5f", e.rmse) + ", max " + fmt("%.4f", e.maxError) + ", " +
           fmt("%.2f", 100 * e.fracOver1_255) + "% > 1/255, SSIM " + fmt("%.4f", e.ssim) + ", FLIP " +
           fmt("%.4f", e.flip);
}

std::string fmtThreshold(float t) {
    return fmt("%g", double(t));
}

}  // namespace

CullingReport runCullingBench(const CullingOptions& opt) {
    if (opt.repeat < 1) throw Error("bench --culling: --repeat must be at least 1");
    for (float t : opt.thresholds)
        if (!(t > 0.f && t <= 1.f))
            throw Error("bench --culling: threshold " + fmtThreshold(t) + " is out of range (0, 1]");
    opt.base.validate();

    CullingReport rep;
    rep.machine = machineInfo();
    rep.scene = opt.scene;
    rep.repeat = opt.repeat;
    rep.command = opt.command;
    auto say = [&](const std::string& s) {
        if (opt.progress) opt.progress(s);
    };

    osg::ref_ptr<osg::Node> root = loadSceneFile(opt.scene);
    RenderSettings base = opt.base;
    PreparedScene ps = prepareSceneGraph(root.get(), opt.scene, base);
    ThreadPool pool(base.threads);
    rep.threads = pool.size();

    std::vector<Config> configs;
    auto add = [&](const std::string& label, bool exactOn, bool spot, bool back, float threshold) {
        Config c;
        c.row.label = label;
        c.row.settings = base;
        c.row.settings.cullExact = exactOn;
        c.row.settings.cullSpotCone = spot;
        c.row.settings.cullBackFacing = back;
        c.row.settings.cullThreshold = threshold;
        c.row.exact = threshold == 0.f;
        configs.push_back(std::move(c));
    };
    add("no culling", false, true, true, 0.f);
    add("spot cone only", true, true, false, 0.f);
    add("back-facing only", true, false, true, 0.f);
    add("exact rules (default)", true, true, true, 0.f);
    for (float t : opt.thresholds) add("exact + threshold " + fmtThreshold(t), true, true, true, t);
    for (float w : opt.minWeights) {
        if (!(w > 0.f && w <= 1.f))
            throw Error("bench --culling: min weight " + fmtThreshold(w) + " is out of range (0, 1]");
        add("exact + min weight " + fmtThreshold(w), true, true, true, 0.f);
        configs.back().row.settings.minWeight = w;
        configs.back().row.exact = false;
    }

    rep.loadBefore = loadAverage();
    // One unmeasured render each: its image and ray counts (and the warm-up).
    for (Config& c : configs) {
        RenderOutcome o = renderPrepared(ps, c.row.settings, pool);
        c.image = std::move(o.image);
        c.row.rays = o.rays;
        say(opt.scene + ": warm-up " + c.row.label);
    }
    for (int rep_i = 0; rep_i < opt.repeat; ++rep_i)
        for (Config& c : configs) {
            RenderOutcome o = renderPrepared(ps, c.row.settings, pool);
            c.times.push_back(o.renderSeconds);
            say(opt.scene + ": run " + std::to_string(rep_i + 1) + "/" + std::to_string(opt.repeat) + " " +
                c.row.label + ": render " + fmtSeconds(o.renderSeconds) + " s");
        }
    rep.loadAfter = loadAverage();

    const Config& none = configs.front();
    const std::vector<uint8_t> none8 = toRGB8(none.image);
    const double noneMedian = benchStat(none.times).median;
    for (Config& c : configs) {
        c.row.render = benchStat(c.times);
        c.row.raysSaved = double(none.row.rays.shadow) - double(c.row.rays.shadow);
        c.row.secondsSaved = noneMedian - c.row.render.median;
        c.row.error = compareImagesPerceptual(c.image, none.image);
        c.row.identical8 = toRGB8(c.image) == none8;
        rep.rows.push_back(c.row);
    }
    return rep;
}

std::string cullingMarkdown(const CullingReport& r) {
    std::ostringstream o;
    o << "### " << r.scene << " — culling rules, " << (r.rows.empty() ? 0 : r.rows[0].settings.width) << "×"
      << (r.rows.empty() ? 0 : r.rows[0].settings.height) << ", depth "
      << (r.rows.empty() ? 0 : r.rows[0].settings.depth) << ", " << r.threads
      << (r.threads == 1 ? " thread" : " threads") << "\n\n";
    o << "Machine: " << r.machine.cpu << ", " << r.machine.cores << " hardware threads; load average "
      << fmt("%.2f", r.loadBefore) << " before, " << fmt("%.2f", r.loadAfter) << " after. The scene is prepared once; "
      << "each configuration rendered once unmeasured, then " << r.repeat
      << " times, interleaved; render seconds as median (min–max).\n";
    if (!r.command.empty()) o << "Command: `" << r.command << "`\n";
    o << "\n| configuration | render [s] | shadow rays | shadow rays saved | time saved [s] | "
         "skipped: spot cone / back-facing / threshold | image against no culling |\n"
         "|---|---:|---:|---:|---:|---:|---|\n";
    for (const CullingRow& row : r.rows) {
        const double base = r.rows.front().rays.shadow;
        o << "| " << row.label << " | " << fmtSeconds(row.render.median) << " (" << fmtSeconds(row.render.min) << "–"
          << fmtSeconds(row.render.max) << ") | " << row.rays.shadow << " | " << fmt("%.0f", row.raysSaved) << " ("
          << fmt("%.1f", base > 0 ? 100 * row.raysSaved / base : 0) << "%) | " << fmtSeconds(row.secondsSaved) << " ("
          << fmt("%.1f", r.rows.front().render.median > 0 ? 100 * row.secondsSaved / r.rows.front().render.median : 0)
          << "%) | " << row.rays.culledSpotCone << " / " << row.rays.culledBackFacing << " / "
          << row.rays.culledThreshold << " | " << fmtError(row.error, row.identical8) << " |\n";
    }
    o << "\n- Exact rules skip shadow rays whose answer cannot change the pixel (a light outside its spot cone, a "
         "light behind the surface): their rows must read `identical`. The threshold drops a light whose "
         "unshadowed diffuse + specular stays below it — an approximation; its error is measured here.\n"
         "- Saved = the no-culling row minus the row (time saved is of the render median; noise can make "
         "small savings negative).\n";
    return o.str();
}

std::string cullingCsv(const CullingReport& r) {
    std::ostringstream o;
    o << "scene,configuration,exact,cull_exact,cull_spot_cone,cull_back_facing,cull_threshold,threads,width,height,"
         "depth,render_median_s,render_min_s,render_max_s,shadow_rays,shadow_rays_saved,seconds_saved,"
         "culled_spot_cone,culled_back_facing,culled_threshold,identical_8bit,rmse,psnr,max_error,frac_over_1_255,ssim,"
         "flip\n";
    for (const CullingRow& row : r.rows) {
        const RenderSettings& s = row.settings;
        o << '"' << r.scene << "\",\"" << row.label << "\"," << (row.exact ? 1 : 0) << ',' << (s.cullExact ? 1 : 0)
          << ',' << (s.cullSpotCone ? 1 : 0) << ',' << (s.cullBackFacing ? 1 : 0) << ',' << s.cullThreshold << ','
          << r.threads << ',' << s.width << ',' << s.height << ',' << s.depth << ',' << row.render.median << ','
          << row.render.min << ',' << row.render.max << ',' << row.rays.shadow << ',' << row.raysSaved << ','
          << row.secondsSaved << ',' << row.rays.culledSpotCone << ',' << row.rays.culledBackFacing << ','
          << row.rays.culledThreshold << ',' << (row.identical8 ? 1 : 0) << ',' << row.error.rmse << ','
          << (std::isfinite(row.error.psnr) ? fmt("%.4f", row.error.psnr) : std::string("inf")) << ','
          << row.error.maxError << ',' << row.error.fracOver1_255 << ',' << row.error.ssim << ',' << row.error.flip
          << '\n';
    }
    return o.str();
}

nlohmann::json cullingJson(const CullingReport& r) {
    using nlohmann::json;
    json rows = json::array();
    for (const CullingRow& row : r.rows) {
        const RenderSettings& s = row.settings;
        json j;
        j["label"] = row.label;
        j["settings"] = {{"accel", toString(s.accel)},
                         {"threads", r.threads},
                         {"width", s.width},
                         {"height", s.height},
                         {"depth", s.depth},
                         {"cull_exact", s.cullExact},
                         {"cull_spot_cone", s.cullSpotCone},
                         {"cull_back_facing", s.cullBackFacing},
                         {"cull_threshold", s.cullThreshold}};
        j["exact"] = row.exact;
        j["render_s"] = statJson(row.render);
        j["rays"] = raysJson(row.rays);
        j["shadow_rays_culled"] = {{"spot_cone", row.rays.culledSpotCone},
                                   {"back_facing", row.rays.culledBackFacing},
                                   {"threshold", row.rays.culledThreshold}};
        j["min_weight_cut"] = {
            {"min_weight", s.minWeight}, {"rays", row.rays.cutMinWeight}, {"error_bound_sum", row.rays.cutBound()}};
        j["shadow_rays_saved"] = row.raysSaved;
        j["seconds_saved"] = row.secondsSaved;
        j["identical_8bit"] = row.identical8;
        j["rmse"] = row.error.rmse;
        j["psnr"] = std::isfinite(row.error.psnr) ? json(row.error.psnr) : json(nullptr);
        j["max_error"] = row.error.maxError;
        j["frac_over_1_255"] = row.error.fracOver1_255;
        j["ssim"] = std::isfinite(row.error.ssim) ? json(row.error.ssim) : json(nullptr);
        j["flip"] = std::isfinite(row.error.flip) ? json(row.error.flip) : json(nullptr);
        rows.push_back(j);
    }
    return {{"scene", r.scene},
            {"machine", {{"cpu", r.machine.cpu}, {"cores", r.machine.cores}}},
            {"threads", r.threads},
            {"repeat", r.repeat},
            {"load_average", {{"before", r.loadBefore}, {"after", r.loadAfter}}},
            {"command", r.command},
            {"rows", rows}};
}

}  // namespace specula
