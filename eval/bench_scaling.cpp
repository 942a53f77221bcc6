// The scaling study of `specula bench --scaling` (see eval/bench.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/LightSource>
#include <osg/Material>
#include <sstream>

#include "core/base/error.h"
#include "eval/bench.h"
#include "eval/format.h"

namespace specula {

using text::fmt;

ScalingOptions ScalingOptions::quick() {
    ScalingOptions o;
    o.triangles = {1000, 4000};
    o.resolutions = {{64, 64}, {96, 54}};
    o.threads = {1, 2};
    o.repeat = 1;
    return o;
}

namespace {

osg::ref_ptr<osg::Material> material(osg::Vec4 diffuse, osg::Vec4 specular, float shininess) {
    osg::ref_ptr<osg::Material> m = new osg::Material;
    m->setColorMode(osg::Material::OFF);
    m->setAmbient(osg::Material::FRONT_AND_BACK, diffuse * 0.3f);
    m->setDiffuse(osg::Material::FRONT_AND_BACK, diffuse);
    m->setSpecular(osg::Material::FRONT_AND_BACK, specular);
    m->setShininess(osg::Material::FRONT_AND_BACK, shininess);
    return m;
}

osg::ref_ptr<osg::LightSource> light(int num, osg::Vec4 position, osg::StateSet* enableOn) {
    osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
    ls->getLight()->setLightNum(num);
    ls->getLight()->setPosition(position);
    ls->getLight()->setDiffuse({0.7f, 0.7f, 0.7f, 1});
    ls->getLight()->setSpecular({0.5f, 0.5f, 0.5f, 1});
    ls->getLight()->setAmbient({0.05f, 0.05f, 0.05f, 1});
    ls->setStateSetModes(*enableOn, osg::StateAttribute::ON);
    return ls;
}

std::string resolutionLabel(int w, int h) {
    return std::to_string(w) + "×" + std::to_string(h);
}

/// Fits and local slopes of one series, sorted by x.
struct Series {
    std::vector<double> x, y;
    void sortByX() {
        std::vector<size_t> idx(x.size());
        for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
        std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return x[a] < x[b]; });
        std::vector<double> xs, ys;
        for (size_t i : idx) {
            xs.push_back(x[i]);
            ys.push_back(y[i]);
        }
        x = xs;
        y = ys;
    }
    std::vector<double> localSlopes() const {
        std::vector<double> s;
        for (size_t i = 1; i < x.size(); ++i)
            if (x[i] > x[i - 1] && y[i] > 0 && y[i - 1] > 0)
                s.push_back(std::log(y[i] / y[i - 1]) / std::log(x[i] / x[i - 1]));
        return s;
    }
};

std::string countLabel(double n) {
    if (n >= 0.9995e6) return fmt("%.3gM", n / 1e6);
    if (n >= 0.9995e3) return fmt("%.3gk", n / 1e3);
    return fmt("%.0f", n);
}

}  // namespace

osg::ref_ptr<osg::Node> makeScalingScene(size_t triangles) {
    // A rippled wall of g x g cells (2 g^2 triangles) facing the home camera,
    // which looks along +Y; a mirror floor beneath it; two point lights in
    // front, so every image has primary, shadow and reflection rays.
    const int g = std::max(1, int(std::lround(std::sqrt(double(triangles) / 2.0))));
    const float halfW = 5.f, halfH = 3.f, amp = 0.25f;
    const float kx = 6.f * 3.14159265f / (2 * halfW), kz = 4.f * 3.14159265f / (2 * halfH);
    osg::ref_ptr<osg::Geometry> wall = new osg::Geometry;
    auto* v = new osg::Vec3Array;
    auto* n = new osg::Vec3Array;
    v->reserve(size_t(g + 1) * size_t(g + 1));
    n->reserve(v->capacity());
    for (int j = 0; j <= g; ++j)
        for (int i = 0; i <= g; ++i) {
            float x = -halfW + 2 * halfW * float(i) / float(g), z = -halfH + 2 * halfH * float(j) / float(g);
            float y = amp * std::sin(kx * x) * std::cos(kz * z);
            v->push_back({x, y, z});
            // y = f(x, z): the normal of the surface y - f = 0, facing -Y (the camera).
            float dx = amp * kx * std::cos(kx * x) * std::cos(kz * z);
            float dz = -amp * kz * std::sin(kx * x) * std::sin(kz * z);
            osg::Vec3 nn(dx, -1.f, dz);
            nn.normalize();
            n->push_back(nn);
        }
    wall->setVertexArray(v);
    wall->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
    auto* idx = new osg::DrawElementsUInt(GL_TRIANGLES);
    idx->reserve(size_t(g) * size_t(g) * 6);
    auto at = [&](int i, int j) { return unsigned(j * (g + 1) + i); };
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            // Counter-clockwise seen from -Y.
            idx->push_back(at(i, j));
            idx->push_back(at(i + 1, j));
            idx->push_back(at(i + 1, j + 1));
            idx->push_back(at(i, j));
            idx->push_back(at(i + 1, j + 1));
            idx->push_back(at(i, j + 1));
        }
    wall->addPrimitiveSet(idx);
    osg::ref_ptr<osg::Geode> wallGeode = new osg::Geode;
    wallGeode->setName("rippled-wall");
    wallGeode->addDrawable(wall);
    wallGeode->getOrCreateStateSet()->setAttributeAndModes(material({0.8f, 0.6f, 0.4f, 1}, {0.4f, 0.4f, 0.4f, 1}, 32));

    osg::ref_ptr<osg::Geometry> floor = new osg::Geometry;
    auto* fv = new osg::Vec3Array;
    fv->push_back({-halfW, -6.f, -halfH - 0.2f});
    fv->push_back({halfW, -6.f, -halfH - 0.2f});
    fv->push_back({halfW, 1.f, -halfH - 0.2f});
    fv->push_back({-halfW, 1.f, -halfH - 0.2f});
    floor->setVertexArray(fv);
    auto* fn = new osg::Vec3Array;
    fn->push_back({0, 0, 1});
    floor->setNormalArray(fn, osg::Array::BIND_OVERALL);
    floor->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
    osg::ref_ptr<osg::Geode> floorGeode = new osg::Geode;
    floorGeode->setName("mirror-floor");
    floorGeode->addDrawable(floor);
    floorGeode->addDescription("Photorealism: Material.reflectiveColor 0.7 0.7 0.7");
    floorGeode->getOrCreateStateSet()->setAttributeAndModes(material({0.2f, 0.2f, 0.25f, 1}, {0, 0, 0, 1}, 0));

    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("scaling-scene");
    root->addChild(wallGeode);
    root->addChild(floorGeode);
    root->addChild(light(1, {-3.f, -5.f, 2.f, 1.f}, root->getOrCreateStateSet()));
    root->addChild(light(2, {4.f, -4.f, 3.5f, 1.f}, root->getOrCreateStateSet()));
    return root;
}

ScalingReport runScaling(const ScalingOptions& opt) {
    if (opt.triangles.empty() || opt.resolutions.empty() || opt.threads.empty() || opt.accels.empty())
        throw Error("bench --scaling: nothing to measure");
    if (opt.repeat < 1) throw Error("bench --scaling: --repeat must be at least 1");
    ScalingReport report;
    report.machine = machineInfo();
    report.depth = opt.depth;
    report.repeat = opt.repeat;
    std::map<int, std::unique_ptr<ThreadPool>> pools;
    auto poolFor = [&](int n) -> ThreadPool& {
        auto& p = pools[n];
        if (!p) p = std::make_unique<ThreadPool>(n);
        return *p;
    };
    const int runsTotal =
        int(opt.triangles.size() * opt.accels.size() * opt.resolutions.size() * opt.threads.size()) * (opt.repeat + 1);
    int runsDone = 0;
    for (size_t requested : opt.triangles) {
        osg::ref_ptr<osg::Node> root = makeScalingScene(requested);
        const int g = std::max(1, int(std::lround(std::sqrt(double(requested) / 2.0))));
        const size_t actual = 2 * size_t(g) * size_t(g) + 2;
        const std::string name = "generated-" + std::to_string(actual) + "-triangles";
        struct Config {
            ScalingRow row;
            RenderSettings settings;
            int stride = 1;
            std::vector<BenchRun> runs;
        };
        std::vector<Config> configs;
        for (AccelKind a : opt.accels)
            for (const auto& [w, h] : opt.resolutions)
                for (int t : opt.threads) {
                    Config c;
                    c.settings.width = w;
                    c.settings.height = h;
                    c.settings.depth = opt.depth;
                    c.settings.accel = a;
                    c.settings.threads = t;
                    c.settings.validate();
                    c.row.triangles = actual;
                    c.row.width = w;
                    c.row.height = h;
                    c.row.threads = t;
                    c.row.accel = a;
                    configs.push_back(c);
                }
        for (Config& c : configs) {
            int probe = c.row.accel == AccelKind::None ? std::min(kProbeRowStride, c.row.height) : 1;
            BenchRun w = benchRunOnce(root.get(), name, c.settings, poolFor(c.row.threads), probe);
            if (c.row.accel == AccelKind::None)
                c.stride = chooseRowStride(w.times.render, w.fraction, c.row.height, opt.noneBudgetSeconds);
            if (opt.onRun) opt.onRun(++runsDone, runsTotal);
        }
        for (int rep = 0; rep < opt.repeat; ++rep)
            for (Config& c : configs) {
                c.runs.push_back(benchRunOnce(root.get(), name, c.settings, poolFor(c.row.threads), c.stride));
                if (opt.onRun) opt.onRun(++runsDone, runsTotal);
                if (opt.progress)
                    opt.progress(name + " " + resolutionLabel(c.row.width, c.row.height) + " " + toString(c.row.accel) +
                                 " " + std::to_string(c.row.threads) + "t run " + std::to_string(rep + 1) + ": total " +
                                 fmt("%.4g", c.runs.back().times.total()) + " s");
            }
        for (Config& c : configs) {
            setRunSummary(c.row, summariseRuns(c.runs));
            report.rows.push_back(c.row);
        }
    }
    return report;
}

PowerFit fitPowerLaw(const std::vector<double>& x, const std::vector<double>& y) {
    PowerFit f;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < x.size() && i < y.size(); ++i)
        if (x[i] > 0 && y[i] > 0) pts.push_back({std::log(x[i]), std::log(y[i])});
    f.points = int(pts.size());
    if (pts.size() < 2) return f;
    for (auto [lx, ly] : pts) {
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    double n = double(pts.size()), den = n * sxx - sx * sx;
    if (den == 0) return f;
    f.exponent = (n * sxy - sx * sy) / den;
    double a = (sy - f.exponent * sx) / n, ssRes = 0, ssTot = 0, mean = sy / n;
    for (auto [lx, ly] : pts) {
        ssRes += (ly - a - f.exponent * lx) * (ly - a - f.exponent * lx);
        ssTot += (ly - mean) * (ly - mean);
    }
    f.r2 = ssTot > 0 ? 1.0 - ssRes / ssTot : 1.0;
    return f;
}

std::string scalingCsv(const ScalingReport& rep) {
    std::ostringstream o;
    o << "triangles,width,height,pixels,threads,accel,extrapolated,traced_fraction" << text::csvStageColumns();
    o << ",rays_primary,rays_shadow,rays_reflection,rays_refraction,rays_total,mrays_per_s,depth,runs\n";
    for (const ScalingRow& r : rep.rows) {
        o << r.triangles << "," << r.width << "," << r.height << "," << size_t(r.width) * size_t(r.height) << ","
          << r.threads << "," << toString(r.accel) << "," << (r.extrapolated ? 1 : 0) << ","
          << fmt("%.6g", r.tracedFraction);
        for (const BenchStat* s : {&r.prepare, &r.build, &r.render, &r.total, &r.renderCpu})
            o << text::csvStatCells("%.6g", s->median, s->min, s->max);
        o << "," << r.rays.primary << "," << r.rays.shadow << "," << r.rays.reflection << "," << r.rays.refraction
          << "," << r.rays.total() << "," << fmt("%.6g", r.mraysPerSecond) << "," << rep.depth << "," << rep.repeat
          << "\n";
    }
    return o.str();
}

std::string scalingMarkdown(const ScalingReport& rep) {
    std::ostringstream o;
    o << "## Scaling study\n\n"
      << "Machine: " << rep.machine.cpu << ", " << rep.machine.cores << " hardware threads. Generated scenes "
      << "(makeScalingScene: a rippled wall, a mirror floor, two point lights), depth " << rep.depth << ", median of "
      << rep.repeat << " run(s) after a warm-up. Exponent b: least-squares fit of "
      << "log(cost) = a + b·log(x); b = 1 is linear growth, b near 0 is flat. Render cost is the render's CPU "
      << "seconds (all threads), which a busy machine stretches far less than wall time; build time is wall "
      << "time. Wall times are in the CSV.\n\n";

    // Group series by everything but the varied quantity.
    std::map<std::tuple<int, int, int, int>, Series> byTriangles;  // (accel, threads, w, h) -> render(N)
    std::map<std::tuple<int, int, size_t>, Series> byPixels;       // (accel, threads, N) -> render(P)
    std::map<std::tuple<int, int>, Series> buildByTriangles;       // (accel, w*h of the first resolution)
    std::map<std::tuple<int, int, int, int>, Series> raysByTriangles;
    int firstW = rep.rows.empty() ? 0 : rep.rows.front().width, firstH = rep.rows.empty() ? 0 : rep.rows.front().height;
    int firstT = rep.rows.empty() ? 0 : rep.rows.front().threads;
    for (const ScalingRow& r : rep.rows) {
        int a = int(r.accel);
        auto& s1 = byTriangles[{a, r.threads, r.width, r.height}];
        s1.x.push_back(double(r.triangles));
        s1.y.push_back(r.renderCpu.median);
        auto& s2 = byPixels[{a, r.threads, r.triangles}];
        s2.x.push_back(double(r.width) * r.height);
        s2.y.push_back(r.renderCpu.median);
        auto& s4 = raysByTriangles[{a, r.threads, r.width, r.height}];
        s4.x.push_back(double(r.triangles));
        s4.y.push_back(r.mraysPerSecond);
        if (r.width == firstW && r.height == firstH && r.threads == firstT) {
            auto& s3 = buildByTriangles[{a, 0}];
            s3.x.push_back(double(r.triangles));
            s3.y.push_back(r.build.median);
        }
    }

    o << "### Render cost against triangle count (resolution fixed)\n\n"
      << "| accel | threads | resolution | exponent b | R² | local slopes between sizes "
         "|\n|---|---:|---|---:|---:|---|\n";
    std::string bendText;
    double bendJump = -1;
    for (auto& [key, s] : byTriangles) {
        s.sortByX();
        PowerFit f = fitPowerLaw(s.x, s.y);
        std::vector<double> slopes = s.localSlopes();
        std::string sl;
        for (size_t i = 0; i < slopes.size(); ++i)
            sl += (i ? ", " : "") + countLabel(s.x[i]) + "→" + countLabel(s.x[i + 1]) + ": " + fmt("%.2f", slopes[i]);
        o << "| " << toString(AccelKind(std::get<0>(key))) << " | " << std::get<1>(key) << " | "
          << resolutionLabel(std::get<2>(key), std::get<3>(key)) << " | " << fmt("%.3f", f.exponent) << " | "
          << fmt("%.3f", f.r2) << " | " << sl << " |\n";
        for (size_t i = 1; i < slopes.size(); ++i) {
            double jump = std::fabs(slopes[i] - slopes[i - 1]);
            if (jump > bendJump) {
                bendJump = jump;
                bendText = std::string(toString(AccelKind(std::get<0>(key)))) + ", " +
                           std::to_string(std::get<1>(key)) + " thread(s), " +
                           resolutionLabel(std::get<2>(key), std::get<3>(key)) + ": the local exponent goes from " +
                           fmt("%.2f", slopes[i - 1]) + " (" + countLabel(s.x[i - 1]) + "→" + countLabel(s.x[i]) +
                           ") to " + fmt("%.2f", slopes[i]) + " (" + countLabel(s.x[i]) + "→" + countLabel(s.x[i + 1]) +
                           ")";
            }
        }
    }
    o << "\n### Render cost against pixel count (triangles fixed)\n\n"
      << "| accel | threads | triangles | exponent b | R² |\n|---|---:|---:|---:|---:|\n";
    for (auto& [key, s] : byPixels) {
        s.sortByX();
        PowerFit f = fitPowerLaw(s.x, s.y);
        o << "| " << toString(AccelKind(std::get<0>(key))) << " | " << std::get<1>(key) << " | " << std::get<2>(key)
          << " | " << fmt("%.3f", f.exponent) << " | " << fmt("%.3f", f.r2) << " |\n";
    }
    o << "\n### Build time against triangle count\n\n| accel | exponent b | R² | points |\n|---|---:|---:|---:|\n";
    for (auto& [key, s] : buildByTriangles) {
        s.sortByX();
        PowerFit f = fitPowerLaw(s.x, s.y);
        o << "| " << toString(AccelKind(std::get<0>(key))) << " | " << fmt("%.3f", f.exponent) << " | "
          << fmt("%.3f", f.r2) << " | " << f.points << " |\n";
    }
    o << "\n### Where it bends\n\n";
    if (bendJump >= 0)
        o << "The largest change of local exponent: " << bendText << ".\n";
    else
        o << "Too few sizes to see a bend (three or more triangle counts are needed).\n";

    o << "\n### Mrays/s (wall time)\n\n| triangles |";
    std::vector<std::tuple<int, int, int, int>> cols;
    for (auto& [key, s] : raysByTriangles) cols.push_back(key);
    for (auto& k : cols)
        o << " " << toString(AccelKind(std::get<0>(k))) << " " << std::get<1>(k) << "t "
          << resolutionLabel(std::get<2>(k), std::get<3>(k)) << " |";
    o << "\n|---:|";
    for (size_t i = 0; i < cols.size(); ++i) o << "---:|";
    o << "\n";
    std::vector<size_t> sizes;
    for (const ScalingRow& r : rep.rows)
        if (std::find(sizes.begin(), sizes.end(), r.triangles) == sizes.end()) sizes.push_back(r.triangles);
    for (size_t n : sizes) {
        o << "| " << n << " |";
        for (auto& k : cols) {
            std::string cell = " — |";
            for (const ScalingRow& r : rep.rows)
                if (r.triangles == n && int(r.accel) == std::get<0>(k) && r.threads == std::get<1>(k) &&
                    r.width == std::get<2>(k) && r.height == std::get<3>(k))
                    cell = " " + fmt("%.3g", r.mraysPerSecond) + (r.extrapolated ? "*" : "") + " |";
            o << cell;
        }
        o << "\n";
    }
    bool anyExtrapolated = false;
    for (const ScalingRow& r : rep.rows) anyExtrapolated |= r.extrapolated;
    if (anyExtrapolated) o << "\n\\* extrapolated from a subset of rows (see `specula bench` notes).\n";
    return o.str();
}

}  // namespace specula
