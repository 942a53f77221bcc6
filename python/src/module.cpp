// The compiled half of the Python module `specula` (python/specula/__init__.py
// is the other): a loaded scene with its graph edits, renders, AOVs, the
// inspector, bench, sweep and the scaling study, over the same engine and
// evaluation functions the CLI verbs call. Dicts cross as JSON text (the
// contract JSON the CLI prints); images cross as NumPy arrays that own the
// engine's buffer (no copy). docs/python.md describes the Python side.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <osg/LightSource>
#include <osg/NodeVisitor>
#include <sstream>
#include <thread>

#include "core/accel/accelerator.h"
#include "core/base/error.h"
#include "core/base/image.h"
#include "core/inspect/aov.h"
#include "core/inspect/inspect.h"
#include "core/render/preset.h"
#include "core/render/renderer.h"
#include "core/scene/extract.h"
#include "core/scene/graph_counts.h"
#include "core/scene/graph_edits.h"
#include "core/scene/loader.h"
#include "core/scene/photorealism.h"
#include "core/scene/scene_graph_map.h"
#include "eval/bench.h"
#include "eval/report.h"
#include "eval/sweep.h"

namespace py = pybind11;
using nlohmann::json;

namespace specula::python {

namespace {

/// Raised (as specula.Cancelled) when scene.cancel() or Ctrl-C stopped a job.
struct Cancelled : Error {
    using Error::Error;
};

/// Settings from the Python keywords: preset keys (core/render/preset.h),
/// "preset" applied first as the CLI's --preset is.
RenderSettings settingsFrom(const std::string& text) {
    json j = json::parse(text);
    RenderSettings s;
    if (j.contains("preset")) {
        if (!j["preset"].is_string()) throw Error("preset: expected a preset NAME or FILE");
        loadPreset(j["preset"].get<std::string>(), s);
        j.erase("preset");
    }
    applyPresetJson(j, "settings", s);
    s.validate();
    return s;
}

/// Runs `work` on a thread of its own while the calling thread, which holds
/// the GIL, wakes every 50 ms to call `tick` and to look for Ctrl-C
/// (PyErr_CheckSignals, which only the main thread may answer). Ctrl-C or
/// an exception from `tick` sets `cancel`; the work is always joined before
/// this returns or throws.
void runCancellable(const std::function<void()>& work, std::atomic<bool>& cancel,
                    const std::function<void()>& tick = {}) {
    std::mutex m;
    std::condition_variable cv;
    bool finished = false;
    std::exception_ptr workError;
    std::thread t([&] {
        try {
            work();
        } catch (...) {
            workError = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(m);
        finished = true;
        cv.notify_all();
    });
    std::exception_ptr pyError;
    bool interrupted = false;
    for (;;) {
        bool done;
        {
            py::gil_scoped_release release;
            std::unique_lock<std::mutex> lock(m);
            done = cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished; });
        }
        if (done) break;
        if (interrupted || pyError) continue;  // cancelled: wait for the work to stop
        if (PyErr_CheckSignals() != 0) {
            interrupted = true;
            cancel = true;
            continue;
        }
        if (tick) {
            try {
                tick();
            } catch (...) {
                pyError = std::current_exception();
                cancel = true;
            }
        }
    }
    {
        py::gil_scoped_release release;
        t.join();
    }
    if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals raised
    if (pyError) std::rethrow_exception(pyError);
    if (workError) std::rethrow_exception(workError);
}

/// A float32 H x W x 4 array (RGB, alpha 1) that owns its buffer.
py::array imageArray(const Image& img) {
    auto* data = new std::vector<float>(size_t(img.width) * size_t(img.height) * 4);
    float* p = data->data();
    for (const Vec3& c : img.pixels) {
        *p++ = c.x;
        *p++ = c.y;
        *p++ = c.z;
        *p++ = 1.f;
    }
    py::capsule owner(data, [](void* v) { delete static_cast<std::vector<float>*>(v); });
    const py::ssize_t w = img.width, h = img.height;
    return py::array_t<float>(
        {h, w, py::ssize_t(4)},
        {w * 4 * py::ssize_t(sizeof(float)), 4 * py::ssize_t(sizeof(float)), py::ssize_t(sizeof(float))}, data->data(),
        owner);
}

/// A node of the graph by name: the first in traversal order, with its path.
class NodeByName : public osg::NodeVisitor {
public:
    explicit NodeByName(const std::string& name) : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN), m_name(name) {}
    void apply(osg::Node& n) override {
        if (!path.empty()) return;
        if (n.getName() == m_name) {
            path = getNodePath();
            return;
        }
        traverse(n);
    }
    osg::NodePath path;

private:
    std::string m_name;
};

json vec4Json(const osg::Vec4& v) {
    return json::array({v.x(), v.y(), v.z(), v.w()});
}
osg::Vec4 vec4From(const json& j, const std::string& what, float w = 1.f) {
    if (!j.is_array() || (j.size() != 3 && j.size() != 4)) throw Error(what + ": expected 3 or 4 numbers");
    for (const auto& x : j)
        if (!x.is_number()) throw Error(what + ": expected 3 or 4 numbers");
    return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>(), j.size() == 4 ? j[3].get<float>() : w};
}
json vec3Json(const Vec3& v) {
    return json::array({v.x, v.y, v.z});
}

std::string rgbText(const json& j, const std::string& what) {
    if (!j.is_array() || j.size() != 3) throw Error(what + ": expected three numbers R, G, B");
    std::ostringstream o;
    for (size_t i = 0; i < 3; ++i) {
        if (!j[i].is_number()) throw Error(what + ": expected three numbers R, G, B");
        double v = j[i].get<double>();
        if (!(v >= 0)) throw Error(what + ": components must be >= 0");
        o << (i ? " " : "") << v;
    }
    return o.str();
}

/// The scene's lock, waited for with the GIL released: a render on another
/// Python thread holds it and needs the GIL now and then to finish.
class SceneLock {
public:
    explicit SceneLock(std::mutex& m) : m_mutex(m) {
        if (!m.try_lock()) {
            py::gil_scoped_release release;
            m.lock();
        }
    }
    ~SceneLock() { m_mutex.unlock(); }
    SceneLock(const SceneLock&) = delete;
    SceneLock& operator=(const SceneLock&) = delete;

private:
    std::mutex& m_mutex;
};

class Scene {
public:
    explicit Scene(const std::string& path) : m_path(path) {
        py::gil_scoped_release release;
        double t0 = nowSeconds();
        m_root = loadSceneFile(path, defaultLoadOptions(), &m_loadWarnings, &m_report);
        m_loadSeconds = nowSeconds() - t0;
    }

    const std::string& path() const { return m_path; }
    std::vector<std::string> loadWarnings() const { return m_loadWarnings; }
    double loadSeconds() const { return m_loadSeconds; }
    uint64_t generation() const { return m_generation; }
    void cancel() { m_cancel = true; }

    std::string info(const std::string& settingsText) {
        RenderSettings s = settingsFrom(settingsText);
        SceneLock lock(m_mutex);
        std::vector<std::string> warnings;
        RenderScene scene = extractScene(m_root.get(), m_path, extractOptionsFor(s), warnings);
        json j = sceneInfoJson(scene, m_report);
        addSharingJson(j, countGraph(m_root.get()));  // as `specula info --json` adds them
        return j.dump();
    }

    /// Returns (image, timings JSON, warnings, accel reused).
    py::tuple render(const std::string& settingsText, const py::object& progress) {
        RenderSettings s = settingsFrom(settingsText);
        SceneLock lock(m_mutex);
        m_cancel = false;
        std::vector<std::string> warnings;
        bool reused = false;
        StageTimes t;
        {
            py::gil_scoped_release release;
            prepare(s, warnings, reused, t);
        }
        ThreadPool pool(s.threads);
        std::atomic<size_t> tilesDone{0};
        const size_t tilesTotal = centreFirstTiles(s.width, s.height, s.tileSize).size();
        RenderControl control;
        control.cancel = &m_cancel;
        control.onTile = [&](const TileRect&, int) { ++tilesDone; };
        RenderOutcome r;
        auto tick = [&] {
            if (!progress.is_none()) progress(size_t(tilesDone), tilesTotal);
        };
        runCancellable([&] { r = renderPrepared(*m_prepared, s, pool, control); }, m_cancel, tick);
        if (!r.completed) throw Cancelled("render: cancelled");
        tick();
        t.render = r.renderSeconds;
        t.load = m_loadSeconds;
        m_lastRenderSettings = s;
        nlohmann::json tj = timingJson(m_path, s, t, r.rays, r.threads);
        tj["memory"] = memoryJson(measureMemory(m_prepared->scene, *m_prepared->accel, imageBytes(r.image)));
        tj["instancing"] = instancingJson(m_prepared->scene);
        const std::string timings = tj.dump();
        return py::make_tuple(imageArray(r.image), timings, warnings, reused);
    }

    py::array aov(const std::string& settingsText, const std::string& name) {
        RenderSettings s = settingsFrom(settingsText);
        AovKind kind = parseAov(name, "aov");
        SceneLock lock(m_mutex);
        m_cancel = false;
        std::vector<std::string> warnings;
        bool reused = false;
        StageTimes t;
        AovBuffers buffers;
        bool completed = true;
        {
            py::gil_scoped_release release;
            prepare(s, warnings, reused, t);
        }
        ThreadPool pool(s.threads);
        RenderControl control;
        control.cancel = &m_cancel;
        runCancellable(
            [&] { completed = computeAovs(m_prepared->scene, *m_prepared->accel, s, pool, buffers, control); },
            m_cancel);
        if (!completed) throw Cancelled("aov: cancelled");
        return imageArray(aovImage(buffers, kind, AovEncoding::Data));
    }

    std::string inspect(int x, int y, const std::string& settingsText) {
        RenderSettings s = settingsFrom(settingsText);
        if (x < 0 || y < 0 || x >= s.width || y >= s.height)
            throw Error("inspect: pixel " + std::to_string(x) + "," + std::to_string(y) + " lies outside the " +
                        std::to_string(s.width) + "x" + std::to_string(s.height) + " image");
        SceneLock lock(m_mutex);
        std::vector<std::string> warnings;
        bool reused = false;
        StageTimes t;
        py::gil_scoped_release release;
        prepare(s, warnings, reused, t);
        return rayTreeJson(inspectPixel(m_prepared->scene, *m_prepared->accel, s, x, y)).dump();
    }

    // ---- lights: the graph's LightSources, as the workbench's Lights panel shows them ----

    size_t lightCount() {
        SceneLock lock(m_mutex);
        return findLights(m_root.get()).size();
    }

    std::string light(size_t i) {
        SceneLock lock(m_mutex);
        LightNode n = lightNode(i);
        const osg::Light* l = n.source->getLight();
        json j{{"name", n.source->getName()},
               {"path", n.pathString},
               {"light_num", l->getLightNum()},
               {"enabled", lightEnabledAtRoot(m_root.get(), l->getLightNum())},
               {"position", vec4Json(l->getPosition())},
               {"ambient", vec4Json(l->getAmbient())},
               {"diffuse", vec4Json(l->getDiffuse())},
               {"specular", vec4Json(l->getSpecular())},
               {"spot_direction", json::array({l->getDirection().x(), l->getDirection().y(), l->getDirection().z()})},
               {"spot_exponent", l->getSpotExponent()},
               {"spot_cutoff", l->getSpotCutoff()},
               {"constant_attenuation", l->getConstantAttenuation()},
               {"linear_attenuation", l->getLinearAttenuation()},
               {"quadratic_attenuation", l->getQuadraticAttenuation()}};
        return j.dump();
    }

    void setLight(size_t i, const std::string& key, const std::string& valueText) {
        json v = json::parse(valueText);
        SceneLock lock(m_mutex);
        LightNode n = lightNode(i);
        osg::Light* l = n.source->getLight();
        const std::string what = "lights[" + std::to_string(i) + "]." + key;
        auto number = [&]() {
            if (!v.is_number()) throw Error(what + ": expected a number");
            float f = v.get<float>();
            if (!std::isfinite(f)) throw Error(what + ": expected a finite number");
            return f;
        };
        if (key == "enabled") {
            if (!v.is_boolean()) throw Error(what + ": expected True or False");
            setLightEnabledAtRoot(m_root.get(), l->getLightNum(), v.get<bool>());
        } else if (key == "position") {
            l->setPosition(vec4From(v, what, l->getPosition().w()));
        } else if (key == "ambient") {
            l->setAmbient(vec4From(v, what));
        } else if (key == "diffuse") {
            l->setDiffuse(vec4From(v, what));
        } else if (key == "specular") {
            l->setSpecular(vec4From(v, what));
        } else if (key == "spot_direction") {
            osg::Vec4 d = vec4From(v, what, 0.f);
            l->setDirection({d.x(), d.y(), d.z()});
        } else if (key == "spot_exponent") {
            l->setSpotExponent(number());
        } else if (key == "spot_cutoff") {
            l->setSpotCutoff(number());
        } else if (key == "constant_attenuation") {
            l->setConstantAttenuation(number());
        } else if (key == "linear_attenuation") {
            l->setLinearAttenuation(number());
        } else if (key == "quadratic_attenuation") {
            l->setQuadraticAttenuation(number());
        } else {
            throw Error(what + ": not a light parameter");
        }
        ++m_generation;
    }

    // ---- materials: the osg::Material in effect at a named node and its Photorealism keys ----

    std::string material(const std::string& name) {
        SceneLock lock(m_mutex);
        osg::NodePath path = nodePath(name);
        std::vector<std::string> warnings;
        PhotorealismFlags f = effectivePhotorealismFlags(path, name, &warnings);
        MaterialSlot slot = effectiveMaterial(path);
        json j{{"node", name},
               {"reflective", f.reflectiveColor ? vec3Json(*f.reflectiveColor) : json::array({0, 0, 0})},
               {"transmissive", f.transmissiveColor ? vec3Json(*f.transmissiveColor) : json::array({0, 0, 0})},
               {"refractive_index", f.refractiveIndex ? json(*f.refractiveIndex) : json(0)},
               {"cast_shadow", f.castShadow.value_or(true)},
               {"own_material", slot.material != nullptr && slot.owner == path.back()}};
        if (slot.material) {
            const osg::Material* m = slot.material;
            j["ambient"] = vec4Json(m->getAmbient(osg::Material::FRONT));
            j["diffuse"] = vec4Json(m->getDiffuse(osg::Material::FRONT));
            j["specular"] = vec4Json(m->getSpecular(osg::Material::FRONT));
            j["emission"] = vec4Json(m->getEmission(osg::Material::FRONT));
            j["shininess"] = m->getShininess(osg::Material::FRONT);
        }
        return j.dump();
    }

    void setMaterial(const std::string& name, const std::string& key, const std::string& valueText) {
        json v = json::parse(valueText);
        SceneLock lock(m_mutex);
        osg::NodePath path = nodePath(name);
        osg::Node& node = *path.back();
        const std::string what = "material(\"" + name + "\")." + key;
        if (key == "reflective" || key == "transmissive") {
            setPhotorealismValue(node, key == "reflective" ? "reflectiveColor" : "transmissiveColor", rgbText(v, what));
        } else if (key == "refractive_index") {
            if (!v.is_number() || !(v.get<double>() >= 0)) throw Error(what + ": expected a number >= 0");
            if (v.get<double>() == 0)
                removePhotorealismValue(node, "refractiveIndex");
            else
                setPhotorealismValue(node, "refractiveIndex", std::to_string(v.get<double>()));
        } else if (key == "cast_shadow") {
            if (!v.is_boolean()) throw Error(what + ": expected True or False");
            setPhotorealismValue(node, "castShadow", v.get<bool>() ? "1" : "0");
        } else if (key == "ambient" || key == "diffuse" || key == "specular" || key == "emission" ||
                   key == "shininess") {
            // As the workbench's Material panel: a node that inherits its
            // material gets its own copy, so the edit stays on this node.
            MaterialSlot slot = effectiveMaterial(path);
            osg::Material* m = slot.material && slot.owner == path.back() ? slot.material : addMaterial(path);
            const auto face = osg::Material::FRONT_AND_BACK;
            if (key == "shininess") {
                if (!v.is_number() || !(v.get<float>() >= 0 && v.get<float>() <= 128))
                    throw Error(what + ": expected a number in [0, 128]");
                m->setShininess(face, v.get<float>());
            } else {
                osg::Vec4 c = vec4From(v, what);
                if (key == "ambient") m->setAmbient(face, c);
                if (key == "diffuse") m->setDiffuse(face, c);
                if (key == "specular") m->setSpecular(face, c);
                if (key == "emission") m->setEmission(face, c);
            }
        } else {
            throw Error(what + ": not a material parameter");
        }
        ++m_generation;
    }

    void save(const std::string& path) {
        SceneLock lock(m_mutex);
        m_prepared.reset();  // the OSG accelerators' kd-trees are not scene content
        saveSceneAtomic(m_root.get(), path);
    }

    /// Accelerators built so far (tests: an edit of a light reuses the BVH).
    int builds() const { return m_builds; }

private:
    LightNode lightNode(size_t i) {
        std::vector<LightNode> lights = findLights(m_root.get());
        if (i >= lights.size())
            throw Error("lights[" + std::to_string(i) + "]: the scene has " + std::to_string(lights.size()) +
                        " light sources");
        return lights[i];
    }

    osg::NodePath nodePath(const std::string& name) {
        NodeByName finder(name);
        m_root->accept(finder);
        if (finder.path.empty()) throw Error(m_path + ": no node named '" + name + "'");
        return finder.path;
    }

    /// Extraction and the accelerator for `s`, kept while nothing changed.
    /// After an edit the graph is extracted again and an Embree BVH is kept
    /// when the triangles are the same (sameGeometry), as the workbench does;
    /// the OSG accelerators trace the graph of their own extraction and are
    /// rebuilt. Called with the lock held and the GIL released.
    void prepare(const RenderSettings& s, std::vector<std::string>& warnings, bool& reused, StageTimes& t) {
        ExtractOptions eo = extractOptionsFor(s);
        const bool sameExtraction =
            m_prepared && m_preparedGeneration == m_generation && m_preparedOptions.headlight == eo.headlight &&
            m_preparedOptions.width == eo.width && m_preparedOptions.height == eo.height &&
            m_preparedOptions.time == eo.time && m_preparedOptions.instancing == eo.instancing &&
            std::memcmp(&m_preparedOptions.camera, &eo.camera, sizeof eo.camera) == 0;
        if (sameExtraction && m_preparedAccel == s.accel) {
            reused = true;
            return;
        }
        if (!m_prepared || !sameExtraction) {
            std::unique_ptr<PreparedScene> old = std::move(m_prepared);
            // An OSG accelerator restores the graph when it goes: before anything is built on it.
            if (old && !(m_preparedAccel == AccelKind::Embree && s.accel == AccelKind::Embree)) old.reset();
            auto ps = std::make_unique<PreparedScene>();
            double t0 = nowSeconds();
            auto graph = std::make_shared<SceneGraphBinding>();
            ps->scene = extractScene(m_root.get(), m_path, eo, ps->warnings, graph.get());
            ps->graph = std::move(graph);
            t.prepare = nowSeconds() - t0;
            if (old && old->accel && sameGeometry(old->scene, ps->scene)) {
                ps->accel = std::move(old->accel);
                reused = true;
            }
            warnings = ps->warnings;
            m_prepared = std::move(ps);
        } else {
            m_prepared->accel.reset();
        }
        if (!m_prepared->accel) {
            double t0 = nowSeconds();
            m_prepared->accel = createAccelerator(s.accel, m_prepared->scene, m_prepared->graph.get());
            t.build = nowSeconds() - t0;
            ++m_builds;
        }
        m_preparedAccel = s.accel;
        m_preparedGeneration = m_generation;
        m_preparedOptions = eo;
    }

    std::string m_path;
    osg::ref_ptr<osg::Node> m_root;
    std::vector<std::string> m_loadWarnings;
    LoadReport m_report;
    double m_loadSeconds = 0;
    std::mutex m_mutex;
    std::atomic<bool> m_cancel{false};
    uint64_t m_generation = 0;  // graph edits so far

    std::unique_ptr<PreparedScene> m_prepared;
    AccelKind m_preparedAccel = AccelKind::Embree;
    uint64_t m_preparedGeneration = 0;
    ExtractOptions m_preparedOptions;
    RenderSettings m_lastRenderSettings;
    int m_builds = 0;
};

std::vector<std::string> stringList(const json& j, const std::string& what) {
    std::vector<std::string> v;
    if (j.is_string()) return {j.get<std::string>()};
    if (!j.is_array()) throw Error(what + ": expected a list");
    for (const auto& x : j) v.push_back(x.is_string() ? x.get<std::string>() : x.dump());
    return v;
}

std::vector<int> threadList(const json& j) {
    std::vector<int> v;
    for (const json& x : j.is_array() ? j : json::array({j})) {
        if (!x.is_number_integer() || x.get<int>() < 0 || x.get<int>() > kMaxThreads)
            throw Error("threads: expected thread counts in [0, " + std::to_string(kMaxThreads) + "]");
        int n = x.get<int>();
        v.push_back(n == 0 ? ThreadPool::hardwareThreads() : n);  // 0: all hardware threads, as for render
    }
    return v;
}

std::string benchRun(const std::string& optionsText) {
    json j = json::parse(optionsText);
    BenchOptions o;
    o.scenes = stringList(j.at("scenes"), "scenes");
    o.base = settingsFrom(j.value("settings", json::object()).dump());
    if (j.contains("accel")) {
        o.accels.clear();
        for (const std::string& a : stringList(j["accel"], "accel")) o.accels.push_back(parseAccel(a, "accel"));
    }
    if (j.contains("threads")) o.threads = threadList(j["threads"]);
    o.repeat = j.value("repeat", 3);
    o.withThesis = j.value("with_thesis", false);
    o.noneBudgetSeconds = j.value("none_budget", 30.0);
    o.command = "specula.bench()";
    BenchReport rep;
    {
        py::gil_scoped_release release;
        rep = runBench(o);
    }
    return benchJson(rep).dump();
}

std::string sweepRun(const std::string& optionsText) {
    json j = json::parse(optionsText);
    SweepOptions o;
    o.scene = j.at("scene").get<std::string>();
    o.base = settingsFrom(j.value("settings", json::object()).dump());
    for (const auto& [key, values] : j.at("vary").items()) {
        SweepAxis a;
        a.key = key;
        a.values = stringList(values, "vary " + key);
        for (const auto& v : a.values) {
            RenderSettings probe = o.base;
            applySettingValue(probe, key, v);  // validate before rendering anything
        }
        o.axes.push_back(a);
    }
    if (o.axes.empty()) throw Error("sweep: give at least one setting to vary");
    o.repeat = j.value("repeat", 3);
    o.metric = parseErrorMetric(j.value("metric", std::string("rmse")), "sweep: metric");
    if (j.contains("reference") && !j["reference"].is_null()) {
        const json& r = j["reference"];
        o.reference = o.base;
        if (r.is_string()) {
            loadPreset(r.get<std::string>(), o.reference);
            o.referenceLabel = r.get<std::string>();
        } else {
            applyPresetJson(r, "reference", o.reference);
            o.reference.validate();
            o.referenceLabel = r.dump();
        }
    } else {
        o.reference = defaultReference(o.base);
        o.referenceLabel = "spp 16, depth 8, mip aniso";
    }
    std::atomic<bool> cancel{false};
    SweepResult r;
    runCancellable([&] { r = runSweep(o, {}, &cancel); }, cancel);
    return sweepJson(r).dump();
}

/// Returns (csv, markdown summary).
py::tuple scalingRun(const std::string& optionsText) {
    json j = json::parse(optionsText);
    ScalingOptions o = j.value("quick", false) ? ScalingOptions::quick() : ScalingOptions();
    if (j.contains("accel")) {
        o.accels.clear();
        for (const std::string& a : stringList(j["accel"], "accel")) o.accels.push_back(parseAccel(a, "accel"));
    }
    if (j.contains("threads")) o.threads = threadList(j["threads"]);
    if (j.contains("triangles")) o.triangles = j["triangles"].get<std::vector<size_t>>();
    if (j.contains("resolutions")) o.resolutions = j["resolutions"].get<std::vector<std::pair<int, int>>>();
    o.repeat = j.value("repeat", o.repeat);
    o.depth = j.value("depth", o.depth);
    ScalingReport rep;
    {
        py::gil_scoped_release release;
        rep = runScaling(o);
    }
    return py::make_tuple(scalingCsv(rep), scalingMarkdown(rep));
}

py::array readImageArray(const std::string& path) {
    Image img;
    {
        py::gil_scoped_release release;
        img = readImage(path);
    }
    return imageArray(img);
}

}  // namespace

}  // namespace specula::python

PYBIND11_MODULE(_specula, m) {
    using namespace specula::python;
    m.doc() = "Specula's engine (the compiled half of the `specula` package)";
    // The loader process starts from the `specula` executable: this
    // process is python3, which does not carry the loader's entry.
    const char* exe = std::getenv("SPECULA_EXECUTABLE");
    specula::setLoaderExecutable(exe && *exe ? exe : SPECULA_EXECUTABLE);

    static py::exception<specula::Error> error(m, "Error", PyExc_RuntimeError);
    static py::exception<Cancelled> cancelled(m, "Cancelled", error.ptr());
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Cancelled& e) {
            PyErr_SetString(cancelled.ptr(), e.what());
        } catch (const specula::Error& e) {
            PyErr_SetString(error.ptr(), e.what());
        } catch (const nlohmann::json::exception& e) {
            PyErr_SetString(error.ptr(), e.what());
        }
    });

    py::class_<Scene>(m, "Scene")
        .def(py::init<const std::string&>(), py::arg("path"))
        .def_property_readonly("path", &Scene::path)
        .def_property_readonly("load_warnings", &Scene::loadWarnings)
        .def_property_readonly("load_seconds", &Scene::loadSeconds)
        .def_property_readonly("generation", &Scene::generation)
        .def_property_readonly("builds", &Scene::builds)
        .def("info", &Scene::info)
        .def("render", &Scene::render)
        .def("aov", &Scene::aov)
        .def("inspect", &Scene::inspect)
        .def("cancel", &Scene::cancel)
        .def("light_count", &Scene::lightCount)
        .def("light", &Scene::light)
        .def("set_light", &Scene::setLight)
        .def("material", &Scene::material)
        .def("set_material", &Scene::setMaterial)
        .def("save", &Scene::save);
    m.def("bench", &benchRun);
    m.def("sweep", &sweepRun);
    m.def("scaling", &scalingRun);
    m.def("read_image", &readImageArray);
}
