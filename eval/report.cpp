#include "eval/report.h"

#include <cstdio>
#include <set>
#include <sstream>

#include "core/base/process_memory.h"
#include "core/scene/graph_counts.h"

namespace specula {

using nlohmann::json;

json settingsJson(const RenderSettings& s, int threads) {
    return json{{"depth", s.depth},
                {"accel", toString(s.accel)},
                {"threads", threads},
                {"mip", toString(s.mip)},
                {"specular", toString(s.specular)},
                {"fresnel", toString(s.fresnel)},
                {"lighting", toString(s.lighting)},
                {"viewer", toString(s.viewer)},
                {"texgen", toString(s.texgen)},
                {"shadow_through_glass", toString(s.glassShadows)},
                {"headlight", s.headlight},
                {"tile_size", s.tileSize},
                {"spp", s.spp},
                {"cull_exact", s.cullExact},
                {"cull_spot_cone", s.cullSpotCone},
                {"cull_back_facing", s.cullBackFacing},
                {"cull_threshold", s.cullThreshold},
                {"min_weight", s.minWeight},
                {"aa", toString(s.aa)},
                {"aa_threshold", s.aaThreshold},
                {"aa_depth", s.aaDepth},
                {"time", s.time},
                {"shadow_through_alpha", toString(s.alphaShadows)},
                {"instancing", toString(s.instancing)}};
}

json timingJson(const std::string& sceneName, const RenderSettings& s, const StageTimes& t, const RayCounts& rays,
                int threads) {
    json j;
    j["scene"] = sceneName;
    j["width"] = s.width;
    j["height"] = s.height;
    j["settings"] = settingsJson(s, threads);
    j["stages_s"] = {
        {"load", t.load}, {"prepare", t.prepare}, {"build", t.build}, {"render", t.render}, {"total", t.total()}};
    j["rays"] = {{"primary", rays.primary},       {"shadow", rays.shadow},           {"reflection", rays.reflection},
                 {"refraction", rays.refraction}, {"transparent", rays.transparent}, {"total", rays.total()}};
    // Shadow rays the culling rules saved (not cast, not in `rays`).
    j["shadow_rays_culled"] = {{"spot_cone", rays.culledSpotCone},
                               {"back_facing", rays.culledBackFacing},
                               {"threshold", rays.culledThreshold}};
    // Secondary rays --min-weight did not cast (not in `rays`), and the bound
    // on the colour they would have added, summed over them.
    j["min_weight_cut"] = {{"rays", rays.cutMinWeight}, {"error_bound_sum", rays.cutBound()}};
    // Primary samples per pixel: spp, or what adaptive antialiasing traced.
    j["samples_per_pixel"] = double(rays.primary) / (double(s.width) * double(s.height));
    j["mrays_per_s"] = t.render > 0 ? double(rays.total()) / t.render / 1e6 : 0.0;
    return j;
}

std::string timingTable(const StageTimes& t, const RayCounts& rays) {
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "stage      seconds\n"
                  "load      %9.4f  (osgDB, not in total)\n"
                  "prepare   %9.4f\n"
                  "build     %9.4f\n"
                  "render    %9.4f\n"
                  "total     %9.4f\n"
                  "rays       primary %llu  shadow %llu  reflection %llu  refraction %llu  total %llu\n"
                  "speed      %.2f Mrays/s\n",
                  t.load, t.prepare, t.build, t.render, t.total(), (unsigned long long)rays.primary,
                  (unsigned long long)rays.shadow, (unsigned long long)rays.reflection,
                  (unsigned long long)rays.refraction, (unsigned long long)rays.total(),
                  t.render > 0 ? double(rays.total()) / t.render / 1e6 : 0.0);
    return buf;
}

namespace {
std::string filterName(const Texture& t, bool mag) {
    if (mag) return t.magFilter == Filter::Nearest ? "NEAREST" : "LINEAR";
    return minFilterName(t.minFilter, t.minMip);
}
/// One texture for `specula info`: what GL samples and how.
json textureJson(const Texture& t) {
    json j{{"name", t.name},
           {"width", t.width()},
           {"height", t.height()},
           {"format", t.format},
           {"base_format", toString(t.baseFormat)},
           {"wrap_s", toString(t.wrapS)},
           {"wrap_t", toString(t.wrapT)},
           {"min_filter", filterName(t, false)},
           {"mag_filter", filterName(t, true)},
           {"levels", t.levelCount()},
           {"levels_from_image", t.pyramid && t.pyramid->levelsFromImage},
           {"mip_build_ms", t.pyramid ? t.pyramid->buildSeconds * 1e3 : 0.0}};
    if (t.imageWidth != t.width() || t.imageHeight != t.height())
        j["resized_from"] = {t.imageWidth, t.imageHeight};  // OSG's NPOT resize
    if (t.wrapS == Wrap::Clamp || t.wrapS == Wrap::ClampToBorder || t.wrapT == Wrap::Clamp ||
        t.wrapT == Wrap::ClampToBorder)
        j["border_color"] = {t.borderColor.x, t.borderColor.y, t.borderColor.z, t.borderColor.w};
    if (t.lodBias != 0.f) j["lod_bias"] = t.lodBias;
    return j;
}
}  // namespace

/// Triangles traced, instanced ones counted once per instance (what flattening would make).
static uint64_t tracedTriangles(const RenderScene& scene) {
    uint64_t n = scene.triangleCount();
    for (const InstanceRecord& in : scene.instances) n += scene.prototypes[in.prototype].triangleCount;
    return n;
}

/// Vertices, an instance's counted once per instance.
static uint64_t tracedVertices(const RenderScene& scene) {
    uint64_t n = scene.positions.size();
    for (const InstanceRecord& in : scene.instances) n += scene.prototypes[in.prototype].vertexCount;
    return n;
}

json sceneInfoJson(const RenderScene& scene) {
    json j;
    j["scene"] = scene.sourceFile;
    size_t mirrors = 0;
    std::set<uint32_t> mirrorDrawables;
    for (const auto& d : scene.drawables)
        if (scene.materials[d.material].isMirror()) mirrorDrawables.insert(uint32_t(&d - scene.drawables.data()));
    for (const auto& m : scene.materials) mirrors += m.isMirror() ? 1 : 0;
    j["counts"] = {{"nodes", scene.nodeCount},
                   {"drawables", scene.drawables.size()},
                   {"triangles", tracedTriangles(scene)},
                   {"vertices", tracedVertices(scene)},
                   {"materials", scene.materials.size()},
                   {"lights", scene.lights.size()},
                   {"mirrors", mirrorDrawables.size()},
                   {"textures", scene.textures.size()},
                   {"prototypes", scene.prototypes.size()},
                   {"instances_traced", scene.instances.size()},
                   {"prototype_triangles", scene.protoTriangles.size()}};
    // World coordinates; the tracer's scene frame is world - origin.
    auto world = [&](Vec3 p) {
        Vec3d w = scene.toWorld(p);
        return json::array({w.x, w.y, w.z});
    };
    j["origin"] = {scene.origin.x, scene.origin.y, scene.origin.z};
    j["bounding_sphere"] = {{"center", world(scene.boundCenter)}, {"radius", scene.boundRadius}};
    j["camera"] = {{"eye", world(scene.camera.eye)},
                   {"center", world(scene.camera.center)},
                   {"up", {scene.camera.up.x, scene.camera.up.y, scene.camera.up.z}},
                   {"fovy", scene.camera.fovyDeg}};
    j["background"] = {scene.background.x, scene.background.y, scene.background.z};
    j["features"] = scene.features.list();
    json lights = json::array();
    for (const auto& l : scene.lights) {
        json lj{{"name", l.name},
                {"light_num", l.lightNum},
                {"headlight", l.headlight},
                {"directional", l.directional},
                {"spot_cutoff", l.spotCutoff},
                {"spot_exponent", l.spotExponent},
                {"attenuation", {l.constantAttenuation, l.linearAttenuation, l.quadraticAttenuation}}};
        if (l.directional)
            lj["direction"] = {l.direction.x, l.direction.y, l.direction.z};
        else
            lj["position"] = {l.position.x, l.position.y, l.position.z};
        lights.push_back(lj);
    }
    j["lights"] = lights;
    json texs = json::array();
    for (const auto& t : scene.textures) texs.push_back(textureJson(t));
    j["textures"] = texs;
    json mirrorsJ = json::array();
    for (uint32_t d : mirrorDrawables) {
        const Material& m = scene.materials[scene.drawables[d].material];
        mirrorsJ.push_back({{"drawable", scene.drawables[d].pathString()},
                            {"reflective_color", {m.reflective.x, m.reflective.y, m.reflective.z}}});
    }
    j["mirrors"] = mirrorsJ;
    if (!scene.widePrims.empty()) {
        size_t points = 0;
        for (const auto& w : scene.widePrims) points += w.point ? 1 : 0;
        j["counts"]["points"] = points;
        j["counts"]["line_segments"] = scene.widePrims.size() - points;
    }
    // What the graph holds that the tracer does not draw as GL does (core/scene/not_traced.h).
    json nt = json::array();
    for (const auto& n : scene.notTraced) nt.push_back({{"kind", n.kind}, {"path", n.path}, {"node", n.path}});
    j["not_traced"] = nt;
    return j;
}

namespace {

/// The files the scene referred to and the script callbacks removed from it.
nlohmann::json referencesJson(const LoadReport& report) {
    nlohmann::json refs = nlohmann::json::array();
    for (const auto& r : report.references) {
        nlohmann::json j{{"kind", r.kind}, {"name", r.name}, {"status", r.status}, {"loaded", r.status == "loaded"}};
        j["resolved"] = r.resolved.empty() ? nlohmann::json() : nlohmann::json(r.resolved);
        if (!r.referrer.empty()) j["referrer"] = r.referrer;
        if (!r.node.empty()) j["node"] = r.node;
        if (!r.reason.empty()) j["reason"] = r.reason;
        refs.push_back(j);
    }
    return refs;
}

nlohmann::json scriptsJson(const LoadReport& report) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : report.scripts)
        out.push_back({{"node", s.node}, {"slot", s.slot}, {"script", s.script}, {"removed", true}});
    return out;
}

/// What the scene holds that the tracer does not trace, by node path: today
/// the script callbacks, which are removed so no traversal can run them.
nlohmann::json notTracedJson(const LoadReport& report) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : report.scripts)
        out.push_back({{"kind", "script callback"},
                       {"path", s.node},
                       {"node", s.node},
                       {"what", s.script + " (" + s.slot + " callback, removed: scripts never run)"}});
    return out;
}

}  // namespace

json sceneInfoJson(const RenderScene& scene, const LoadReport& report) {
    json j = sceneInfoJson(scene);
    j["external_references"] = referencesJson(report);
    j["script_callbacks"] = scriptsJson(report);
    json nt = notTracedJson(report);
    for (const auto& n : j["not_traced"]) nt.push_back(n);
    j["not_traced"] = nt;
    return j;
}

std::string sceneInfoText(const RenderScene& scene) {
    json j = sceneInfoJson(scene);
    std::ostringstream o;
    o << "scene      " << scene.sourceFile << "\n";
    for (const auto& [k, v] : j["counts"].items())
        o << "  " << k << std::string(k.size() < 12 ? 12 - k.size() : 1, ' ') << v << "\n";
    o << "bound      centre (" << scene.boundCenter.x << ", " << scene.boundCenter.y << ", " << scene.boundCenter.z
      << ") radius " << scene.boundRadius << "\n";
    o << "features  ";
    for (const auto& f : j["features"]) o << " " << f.get<std::string>();
    o << "\nlights\n";
    for (const auto& l : scene.lights) {
        o << "  GL_LIGHT" << l.lightNum << "  "
          << (l.directional ? "directional"
              : l.isSpot()  ? "spot"
                            : "point")
          << (l.isAttenuated() ? ", attenuated" : "") << "  " << l.name << "\n";
    }
    o << "textures\n";
    for (const auto& t : j["textures"]) {
        o << "  " << t["width"] << "x" << t["height"] << " " << t["format"].get<std::string>() << " ("
          << t["base_format"].get<std::string>() << ") wrap " << t["wrap_s"].get<std::string>() << "/"
          << t["wrap_t"].get<std::string>() << " filter " << t["min_filter"].get<std::string>() << "/"
          << t["mag_filter"].get<std::string>() << " levels " << t["levels"]
          << (t["levels_from_image"].get<bool>() ? " (from image)" : "");
        if (t.contains("resized_from")) o << " resized from " << t["resized_from"][0] << "x" << t["resized_from"][1];
        o << "  " << t["name"].get<std::string>() << "\n";
    }
    o << "mirrors\n";
    for (const auto& m : j["mirrors"]) o << "  " << m["drawable"].get<std::string>() << "\n";
    if (!scene.notTraced.empty()) {
        o << "not_traced\n";
        for (const auto& n : scene.notTraced) o << "  " << n.kind << "  " << n.path << "\n";
    }
    return o.str();
}

void addSharingJson(json& info, const GraphCounts& c) {
    json& counts = info["counts"];
    counts["triangles_drawn"] = c.trianglesDrawn;
    counts["triangles_unique"] = c.trianglesUnique;
    counts["drawables_drawn"] = c.drawablesDrawn;
    counts["drawables_unique"] = c.drawablesUnique;
    counts["instances"] = c.instances;
    counts["shared_subgraphs"] = c.sharedSubgraphs;
    counts["instances_nested"] = c.instancesNested;
}

json instancingJson(const RenderScene& scene) {
    return {{"prototypes", scene.prototypes.size()},
            {"instances_traced", scene.instances.size()},
            {"prototype_triangles", scene.protoTriangles.size()},
            {"flat_triangles", scene.triangleCount()}};
}

json memoryJson(const MemoryUsage& m) {
    return {{"geometry_bytes", m.geometryBytes},     {"bvh_bytes", m.bvhBytes},
            {"texture_bytes", m.textureBytes},       {"framebuffer_bytes", m.framebufferBytes},
            {"accounted_bytes", m.accountedBytes()}, {"peak_rss_bytes", m.peakRssBytes}};
}

std::string memoryLine(const MemoryUsage& m) {
    return "memory     geometry " + formatBytes(m.geometryBytes) + "  bvh " + formatBytes(m.bvhBytes) + "  textures " +
           formatBytes(m.textureBytes) + "  frame " + formatBytes(m.framebufferBytes) + "  peak RSS " +
           formatBytes(m.peakRssBytes) + "\n";
}

}  // namespace specula
