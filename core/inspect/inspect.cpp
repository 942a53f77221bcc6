#include "core/inspect/inspect.h"

#include <xmmintrin.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/base/mutant.h"
#include "core/base/ray_offset.h"
#include "core/base/thread_pool.h"
#include "core/render/fragment_state.h"
#include "core/scene/instancing.h"

namespace specula {

ObjectRef objectRef(const RenderScene& scene, uint32_t triangle, uint32_t instance) {
    ObjectRef o;
    o.triangle = triangle;
    const TriangleSource src = hitSource(scene, triangle, instance);
    o.drawable = src.drawable;
    o.primitiveSet = src.primitiveSet;
    o.primitiveIndex = src.primitiveIndex;
    const DrawableRecord& d = scene.drawables[src.drawable];
    o.path = d.pathString();
    o.names = d.pathNames();
    return o;
}

int RayTree::generations() const {
    // Parents precede children, so one forward pass assigns every generation.
    std::vector<int> gen(nodes.size(), 0);
    int deepest = 0;
    for (const RayNode& n : nodes) {
        if (n.parent >= 0) gen[size_t(n.id)] = gen[size_t(n.parent)] + 1;
        deepest = std::max(deepest, gen[size_t(n.id)]);
    }
    return deepest;
}

int RayTreeRecorder::beginRay(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft) {
    RayNode n;
    n.id = int(m_tree.nodes.size());
    n.parent = parent;
    n.kind = kind;
    n.ray = ray;
    n.weight = weight;
    n.depthLeft = depthLeft;
    if (parent >= 0)
        m_tree.nodes[size_t(parent)].children.push_back(n.id);
    else
        m_tree.roots.push_back(n.id);
    m_tree.nodes.push_back(std::move(n));
    return int(m_tree.nodes.size()) - 1;
}

void RayTreeRecorder::cut(int parent, RayKind kind, const Ray& ray, Vec3 weight, int depthLeft, const char* reason) {
    const int id = beginRay(parent, kind, ray, weight, depthLeft);
    m_tree.nodes[size_t(id)].cut = reason;
    m_tree.nodes[size_t(id)].color = Vec3(0.f);
}

void RayTreeRecorder::hit(int rayId, const Hit& hit, const SurfaceHit& sh) {
    HitRecord h;
    h.object = objectRef(m_scene, hit.prim, hit.instance);
    h.t = hit.t;
    h.u = hit.u;
    h.v = hit.v;
    h.point = sh.point.p;
    h.geometricNormal = sh.ng;
    h.shadingNormal = sh.n;
    h.frontFace = sh.frontFace;
    h.uv = sh.uv;
    h.vertexColor = sh.color;
    h.materialIndex = hitMaterial(m_scene, hit.prim, hit.instance);
    h.material = *sh.material;
    if (h.material.texture >= 0) {
        const Texture& tex = m_scene.textures[size_t(h.material.texture)];
        h.textureName = tex.name;
        h.textureFormat = tex.format;
        h.textureBase = tex.baseFormat;
    }
    m_tree.nodes[size_t(rayId)].hit = std::move(h);
}

void RayTreeRecorder::light(int rayId, const LightTerm& term) {
    LightRecord r;
    r.term = term;
    if (term.light >= 0 && size_t(term.light) < m_scene.lights.size()) {
        const Light& l = m_scene.lights[size_t(term.light)];
        r.name = l.name;
        r.lightNum = l.lightNum;
        r.directional = l.directional;
        r.spot = l.isSpot();
        r.headlight = l.headlight;
    }
    m_tree.nodes[size_t(rayId)].lights.push_back(std::move(r));
}

void RayTreeRecorder::local(int rayId, const LocalTerms& terms) {
    m_tree.nodes[size_t(rayId)].local = terms;
}

void RayTreeRecorder::endRay(int rayId, Vec3 color) {
    m_tree.nodes[size_t(rayId)].color = color;
}

ShadowDiagnosis diagnoseShadowRay(const Tracer& tracer, const Accelerator& accel, const Ray& shadow) {
    ShadowDiagnosis d;
    const RenderScene& scene = tracer.scene();
    const bool tintedGlass = tracer.settings().glassShadows == GlassShadows::Tinted && scene.features.dielectrics;
    // The tracer's own shadow query: no footprint, the alpha test's filter.
    const HitQuery query{tracer.shadowFilter(), 0.f, 0.f, false};
    const Vec3 o0 = shadow.origin, d0 = shadow.dir;
    const float dd = dot(d0, d0);
    Ray r = shadow;
    Vec3 transmission(1.f);
    // Bounded like the tracer's own walk: a stack of coplanar pass-through
    // surfaces must not loop forever.
    for (int crossings = 0; crossings < 256; ++crossings) {
        Hit h;
        if (!(query.filter ? accel.intersectFiltered(r, h, query) : accel.intersect(r, h))) break;
        if (scene.isWide(h.prim)) {  // points and lines cast no shadows
            r.tnear = std::nextafter(h.t, std::numeric_limits<float>::infinity());
            continue;
        }
        Vec3 tp[3];
        trianglePositions(scene, h.prim, h.instance, tp);
        SurfacePoint sp = surfacePoint(tp[0], tp[1], tp[2], h.u, h.v);
        ShadowCrossing c;
        c.object = objectRef(scene, h.prim, h.instance);
        c.point = sp.p;
        c.t = dd > 0.f ? dot(sp.p - o0, d0) / dd : 0.f;
        const Material& m = scene.materials[hitMaterial(scene, h.prim, h.instance)];
        if (tintedGlass && m.refractiveIndex > 0.f) {
            c.tints = true;
            // Glass of zero transmission stops the light like the tracer's walk.
            transmission = transmission * m.transmissive;
            if (maxComponent(transmission) <= 0.f) {
                d.blocker = std::move(c);
                break;
            }
        } else if (m.blend.enabled && tracer.transmitsThroughBlend() && m.castShadow) {
            c.alpha = fragmentAlpha(scene, tracer.surfaceHit(r, h), 0.f, normalize(r.dir), tracer.mipMode(),
                                    &tracer.eyeFrame());
            transmission = transmission * (1.f - c.alpha);
            if (maxComponent(transmission) <= 0.f) {
                d.blocker = std::move(c);
                break;
            }
        } else if (m.castShadow || SPECULA_MUTANT("inspect-noncaster-blocks")) {
            d.blocker = std::move(c);
            break;
        }
        // One entry per object: a closed pass-through object is crossed twice.
        if (d.passedThrough.empty() || d.passedThrough.back().object.drawable != c.object.drawable)
            d.passedThrough.push_back(std::move(c));
        // Step past the surface with the one origin-offset function; the far
        // end (the light) stays where the recorded ray put it.
        Vec3 o = offsetRayOrigin(sp, cross(tp[1] - tp[0], tp[2] - tp[0]), r.dir);
        if (std::isfinite(r.tfar)) {
            Vec3 end = r.origin + r.dir * r.tfar;
            r.dir = end - o;
            r.tfar = 1.f;
            if (dot(r.dir, d0) <= 0.f) break;  // stepped past the light
        }
        r.origin = o;
        r.tnear = 0.f;
    }
    return d;
}

namespace {

/// Runs the calling thread with the render workers' FTZ/DAZ mode (they set
/// it in ThreadPool::workerLoop) and restores the caller's mode afterwards,
/// so a denormal cannot make the inspector's colour differ from the render's.
class RenderFloatMode {
public:
    RenderFloatMode() : m_saved(_mm_getcsr()) { setFlushDenormals(); }
    ~RenderFloatMode() { _mm_setcsr(m_saved); }
    RenderFloatMode(const RenderFloatMode&) = delete;
    RenderFloatMode& operator=(const RenderFloatMode&) = delete;

private:
    unsigned m_saved;
};

}  // namespace

RayTree inspectPixel(const RenderScene& scene, const Accelerator& accel, const RenderSettings& settings, int x, int y) {
    if (x < 0 || y < 0 || x >= settings.width || y >= settings.height)
        throw Error("inspect: pixel " + std::to_string(x) + "," + std::to_string(y) + " lies outside the " +
                    std::to_string(settings.width) + "x" + std::to_string(settings.height) + " image");
    RayTree tree;
    tree.x = x;
    tree.y = y;
    tree.background = scene.background;
    tree.sceneName = scene.sourceFile;
    tree.settings = settings;
    Tracer tracer(scene, accel, settings);
    RayTreeRecorder rec(scene, tree);
    {
        RenderFloatMode mode;
        tree.color = tracer.tracePixel(x, y, tree.counts, &rec);
    }
    for (RayNode& n : tree.nodes)
        for (LightRecord& l : n.lights) {
            if (l.term.shadow == LightTerm::Shadow::NotTraced) continue;
            l.diagnosis = diagnoseShadowRay(tracer, accel, l.term.shadowRay);
            bool blocked = l.term.shadow == LightTerm::Shadow::Blocked;
            l.diagnosis.agreesWithTracer = blocked == l.diagnosis.blocker.has_value();
        }
    return tree;
}

std::vector<RaySegment> raySegments(const RayTree& tree, float missLength, float normalLength) {
    std::vector<RaySegment> out;
    for (const RayNode& n : tree.nodes) {
        RaySegment s;
        s.ray = n.id;
        s.type = n.kind == RayKind::Reflection   ? RaySegment::Type::Reflection
                 : n.kind == RayKind::Refraction ? RaySegment::Type::Refraction
                                                 : RaySegment::Type::Primary;
        s.from = n.ray.origin;
        Vec3 unit = normalize(n.ray.dir);
        s.miss = !n.hit && n.cut.empty();
        s.cut = !n.cut.empty();
        s.to = n.hit ? n.hit->point : n.ray.origin + unit * (s.cut ? missLength * 0.25f : missLength);
        out.push_back(s);
        if (!n.hit) continue;
        out.push_back({RaySegment::Type::Normal, n.hit->point, n.hit->point + n.hit->shadingNormal * normalLength, n.id,
                       -1, false});
        for (size_t li = 0; li < n.lights.size(); ++li) {
            const LightRecord& l = n.lights[li];
            if (l.term.shadow == LightTerm::Shadow::NotTraced) continue;
            const Ray& r = l.term.shadowRay;
            RaySegment sh;
            sh.ray = n.id;
            sh.light = int(li);
            sh.from = r.origin;
            if (l.term.shadow == LightTerm::Shadow::Blocked && l.diagnosis.blocker) {
                sh.type = RaySegment::Type::ShadowBlocked;
                sh.to = l.diagnosis.blocker->point;
            } else {
                sh.type = l.term.shadow == LightTerm::Shadow::Blocked ? RaySegment::Type::ShadowBlocked
                                                                      : RaySegment::Type::ShadowLit;
                sh.to = std::isfinite(r.tfar) ? r.origin + r.dir * r.tfar : r.origin + normalize(r.dir) * missLength;
                sh.miss = !std::isfinite(r.tfar);
            }
            out.push_back(sh);
        }
    }
    return out;
}

const char* toString(RayKind k) {
    switch (k) {
        case RayKind::Primary:
            return "primary";
        case RayKind::Shadow:
            return "shadow";
        case RayKind::Reflection:
            return "reflection";
        case RayKind::Refraction:
            return "refraction";
        case RayKind::Transparent:
            return "transparent";
    }
    return "?";
}

const char* toString(LightTerm::Shadow s) {
    switch (s) {
        case LightTerm::Shadow::NotTraced:
            return "not-traced";
        case LightTerm::Shadow::Lit:
            return "lit";
        case LightTerm::Shadow::Blocked:
            return "blocked";
    }
    return "?";
}

const char* toString(TexEnvMode m) {
    switch (m) {
        case TexEnvMode::Modulate:
            return "modulate";
        case TexEnvMode::Decal:
            return "decal";
        case TexEnvMode::Blend:
            return "blend";
        case TexEnvMode::Replace:
            return "replace";
        case TexEnvMode::Add:
            return "add";
    }
    return "?";
}

// ---- JSON ------------------------------------------------------------------

namespace {

using ojson = nlohmann::ordered_json;

/// The double whose shortest decimal form is the float's own shortest form,
/// so the JSON says 0.004 rather than 0.004000000189989805 and still reads
/// back as the same float.
double tidy(float v) {
    if (!std::isfinite(v)) return double(v);
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf - 1, v);
    *r.ptr = '\0';
    return std::strtod(buf, nullptr);
}
ojson arr(Vec2 v) {
    return ojson::array({tidy(v.x), tidy(v.y)});
}
ojson arr(Vec3 v) {
    return ojson::array({tidy(v.x), tidy(v.y), tidy(v.z)});
}
ojson arr(Vec4 v) {
    return ojson::array({tidy(v.x), tidy(v.y), tidy(v.z), tidy(v.w)});
}
ojson rgb(Vec4 v) {
    return arr(v.xyz());
}
/// Unbounded parameters as null (JSON has no infinity).
ojson num(float v) {
    return std::isfinite(v) ? ojson(tidy(v)) : ojson(nullptr);
}

ojson objectJson(const ObjectRef& o) {
    return ojson{{"node_path", o.path},
                 {"names", o.names},
                 {"drawable", o.drawable},
                 {"primitive_set", o.primitiveSet},
                 {"primitive_index", o.primitiveIndex},
                 {"triangle", o.triangle}};
}

ojson materialJson(const HitRecord& h) {
    const Material& m = h.material;
    ojson tex = nullptr;
    if (m.texture >= 0)
        tex = ojson{{"index", m.texture},
                    {"name", h.textureName},
                    {"format", h.textureFormat},
                    {"base_format", toString(h.textureBase)},
                    {"tex_env", toString(m.texEnv)},
                    {"tex_env_color", arr(m.texEnvColor)}};
    return ojson{{"index", h.materialIndex},
                 {"lighting", m.lighting},
                 {"two_sided", m.twoSided},
                 {"separate_specular", m.separateSpecular},
                 {"mirror", m.isMirror()},
                 {"reflective_color", arr(m.reflective)},
                 {"cast_shadow", m.castShadow},
                 {"refractive_index", num(m.refractiveIndex)},
                 {"transmissive_color", arr(m.transmissive)},
                 {"texture", tex}};
}

ojson hitJson(const HitRecord& h, const std::optional<LocalTerms>& local) {
    ojson j = objectJson(h.object);
    j["t"] = num(h.t);
    j["point"] = arr(h.point);
    j["barycentric"] = arr(Vec3(1.f - h.u - h.v, h.u, h.v));
    j["geometric_normal"] = arr(h.geometricNormal);
    j["shading_normal"] = arr(h.shadingNormal);
    j["front_face"] = h.frontFace;
    j["uv"] = arr(h.uv);
    j["vertex_color"] = arr(h.vertexColor);
    j["material"] = materialJson(h);
    bool textured = local && local->textured;
    j["mip_level"] = textured ? num(local->lod) : ojson(nullptr);
    j["footprint"] = textured ? num(local->footprint) : ojson(nullptr);
    return j;
}

ojson crossingJson(const ShadowCrossing& c) {
    ojson j = objectJson(c.object);
    j["t"] = num(c.t);
    j["point"] = arr(c.point);
    j["tints"] = c.tints;
    if (c.alpha >= 0.f) j["alpha"] = num(c.alpha);
    return j;
}

ojson shadowRayJson(const LightRecord& l) {
    const Ray& r = l.term.shadowRay;
    ojson passed = ojson::array();
    for (const auto& c : l.diagnosis.passedThrough) passed.push_back(crossingJson(c));
    return ojson{{"kind", "shadow"},
                 {"origin", arr(r.origin)},
                 {"direction", arr(r.dir)},
                 {"tnear", num(r.tnear)},
                 {"tfar", num(r.tfar)},
                 {"outcome", toString(l.term.shadow)},
                 {"hit", l.diagnosis.blocker ? crossingJson(*l.diagnosis.blocker) : ojson(nullptr)},
                 {"passed_through", passed},
                 {"diagnosis_agrees", l.diagnosis.agreesWithTracer},
                 {"lights", ojson::array()},
                 {"children", ojson::array()}};
}

ojson lightJson(const LightRecord& l) {
    const LightTerm& t = l.term;
    const char* type = l.directional ? "directional" : (l.spot ? "spot" : "point");
    ojson shadow{{"outcome", toString(t.shadow)},
                 {"ray", t.shadow == LightTerm::Shadow::NotTraced ? ojson(nullptr) : shadowRayJson(l)}};
    return ojson{{"light", t.light},
                 {"name", l.name},
                 {"gl_light", l.lightNum},
                 {"type", type},
                 {"headlight", l.headlight},
                 {"enabled", t.enabled},
                 {"attenuation", num(t.attenuation)},
                 {"spot", num(t.spot)},
                 {"n_dot_l", num(t.nDotL)},
                 {"specular_factor", num(t.specularFactor)},
                 {"transmission", arr(t.transmission)},
                 {"shadow", shadow},
                 {"ambient", rgb(t.ambient)},
                 {"diffuse", rgb(t.diffuse)},
                 {"specular", rgb(t.specular)}};
}

ojson localJson(const LocalTerms& t) {
    return ojson{{"emission", rgb(t.emission)},
                 {"global_ambient", rgb(t.globalAmbient)},
                 {"lit", arr(t.lit)},
                 {"textured", t.textured},
                 {"texel", t.textured ? arr(t.texel) : ojson(nullptr)},
                 {"lod", t.textured ? num(t.lod) : ojson(nullptr)},
                 {"footprint", t.textured ? num(t.footprint) : ojson(nullptr)},
                 {"result", arr(t.result)}};
}

ojson nodeJson(const RayTree& tree, const RayNode& n) {
    ojson lights = ojson::array();
    for (const auto& l : n.lights) lights.push_back(lightJson(l));
    ojson children = ojson::array();
    for (int c : n.children) children.push_back(nodeJson(tree, tree.nodes[size_t(c)]));
    if (!n.cut.empty())
        return ojson{{"kind", toString(n.kind)},
                     {"origin", arr(n.ray.origin)},
                     {"direction", arr(n.ray.dir)},
                     {"tnear", num(n.ray.tnear)},
                     {"tfar", num(n.ray.tfar)},
                     {"weight", arr(n.weight)},
                     {"depth_left", n.depthLeft},
                     {"hit", nullptr},
                     {"local", nullptr},
                     {"lights", lights},
                     {"children", children},
                     {"color", arr(n.color)},
                     {"cut", n.cut}};
    return ojson{{"kind", toString(n.kind)},
                 {"origin", arr(n.ray.origin)},
                 {"direction", arr(n.ray.dir)},
                 {"tnear", num(n.ray.tnear)},
                 {"tfar", num(n.ray.tfar)},
                 {"weight", arr(n.weight)},
                 {"depth_left", n.depthLeft},
                 {"hit", n.hit ? hitJson(*n.hit, n.local) : ojson(nullptr)},
                 {"local", n.local ? localJson(*n.local) : ojson(nullptr)},
                 {"lights", lights},
                 {"children", children},
                 {"color", arr(n.color)}};
}

}  // namespace

nlohmann::ordered_json rayTreeJson(const RayTree& tree) {
    const RayCounts& c = tree.counts;
    const RenderSettings& s = tree.settings;
    ojson j{{"scene", tree.sceneName},
            {"pixel", ojson::array({tree.x, tree.y})},
            {"color", arr(tree.color)},
            {"color8", ojson::array({toByte(tree.color.x), toByte(tree.color.y), toByte(tree.color.z)})},
            {"settings", ojson{{"width", s.width},
                               {"height", s.height},
                               {"depth", s.depth},
                               {"specular", toString(s.specular)},
                               {"lighting", toString(s.lighting)},
                               {"viewer", toString(s.viewer)},
                               {"mip", toString(s.mip)},
                               {"accel", toString(s.accel)},
                               {"spp", s.spp},
                               {"headlight", s.headlight},
                               {"min_weight", s.minWeight},
                               {"aa", toString(s.aa)}}},
            {"rays", ojson{{"primary", c.primary},
                           {"shadow", c.shadow},
                           {"reflection", c.reflection},
                           {"refraction", c.refraction},
                           {"total", c.total()},
                           {"min_weight_cut", c.cutMinWeight}}},
            {"generations", tree.generations()},
            {"background", arr(tree.background)},
            {"origin", ojson::array({tree.origin.x, tree.origin.y, tree.origin.z})},
            {"ray", tree.roots.empty() ? ojson(nullptr) : nodeJson(tree, tree.root())}};
    if (tree.roots.size() > 1) {
        ojson samples = ojson::array();
        for (int r : tree.roots) samples.push_back(nodeJson(tree, tree.nodes[size_t(r)]));
        j["samples"] = samples;
    }
    return j;
}

// ---- readable tree -----------------------------------------------------------

namespace {

std::string fmt(float v) {
    if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
    std::ostringstream o;
    o << std::setprecision(4) << v;
    return o.str();
}
std::string fmt(Vec2 v) {
    return "(" + fmt(v.x) + ", " + fmt(v.y) + ")";
}
std::string fmt(Vec3 v) {
    return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")";
}
std::string fmtRgb(Vec4 v) {
    return fmt(v.xyz());
}

void nodeText(const RayTree& tree, const RayNode& n, const std::string& pad, std::ostringstream& o) {
    o << pad << toString(n.kind);
    if (n.parent >= 0 || n.weight != Vec3(1.f)) o << " x" << fmt(n.weight);
    o << "  from " << fmt(n.ray.origin) << " dir " << fmt(n.ray.dir) << "  depth left " << n.depthLeft << "\n";
    const std::string in = pad + "  ";
    if (!n.cut.empty()) {
        o << in << "cut (" << n.cut << "): not traced, adds nothing\n";
        return;
    }
    if (!n.hit) {
        o << in << "miss -> background " << fmt(n.color) << "\n";
        return;
    }
    const HitRecord& h = *n.hit;
    const Material& m = h.material;
    o << in << "hit " << h.object.path << "  (drawable " << h.object.drawable << ", primitive set "
      << h.object.primitiveSet << ", triangle " << h.object.primitiveIndex << ")  t " << fmt(h.t) << "\n";
    o << in << "point " << fmt(h.point) << "  bary " << fmt(Vec3(1.f - h.u - h.v, h.u, h.v)) << "  uv " << fmt(h.uv)
      << "\n";
    o << in << "Ng " << fmt(h.geometricNormal) << "  N " << fmt(h.shadingNormal)
      << (h.frontFace ? "  front face" : "  back face") << "\n";
    o << in << "material " << h.materialIndex << (m.lighting ? "" : "  lighting off")
      << (m.twoSided ? "  two-sided" : "") << "  castShadow " << (m.castShadow ? 1 : 0);
    if (m.isMirror()) o << "  mirror " << fmt(m.reflective);
    if (m.refractiveIndex > 0.f) o << "  glass n=" << fmt(m.refractiveIndex) << " tint " << fmt(m.transmissive);
    if (m.texture >= 0)
        o << "  texture " << h.textureName << " (" << h.textureFormat << ", " << toString(m.texEnv) << ")";
    o << "\n";
    if (n.local) {
        const LocalTerms& t = *n.local;
        o << in << "emission " << fmtRgb(t.emission) << "  global ambient " << fmtRgb(t.globalAmbient) << "\n";
    }
    for (const LightRecord& l : n.lights) {
        const LightTerm& t = l.term;
        o << in << "light " << t.light << " " << l.name
          << (l.directional ? " [directional]" : (l.spot ? " [spot]" : " [point]"));
        if (!t.enabled) {
            o << "  off for this material\n";
            continue;
        }
        o << "  att " << fmt(t.attenuation) << "  spot " << fmt(t.spot) << "  N.L " << fmt(t.nDotL) << "  "
          << toString(t.shadow);
        if (t.shadow == LightTerm::Shadow::NotTraced)
            o << (t.attenuation * t.spot == 0.f ? " (outside the spot cone: no term)" : " (faces away: ambient only)");
        const ShadowDiagnosis& d = l.diagnosis;
        if (d.blocker) o << " by " << d.blocker->object.path << " at t " << fmt(d.blocker->t);
        for (const auto& c : d.passedThrough)
            o << (c.tints ? "; tinted by " + c.object.path + " (glass)"
                  : c.alpha >= 0.f
                      ? "; through " + c.object.path + " (blended, alpha " + fmt(c.alpha) + ": passes 1 - alpha)"
                      : "; passed through " + c.object.path + " (castShadow 0)");
        if (t.shadow != LightTerm::Shadow::NotTraced && !d.agreesWithTracer)
            o << "  [diagnostic walk disagrees with the tracer's verdict]";
        o << "\n"
          << in << "  ambient " << fmtRgb(t.ambient) << "  diffuse " << fmtRgb(t.diffuse) << "  specular "
          << fmtRgb(t.specular) << "\n";
    }
    if (n.local) {
        const LocalTerms& t = *n.local;
        o << in << "lit (clamped) " << fmtRgb(t.lit);
        if (t.textured)
            o << "  texel " << fmtRgb(t.texel) << " a " << fmt(t.texel.w) << "  mip " << fmt(t.lod) << "  footprint "
              << fmt(t.footprint);
        o << "  -> local " << fmt(t.result) << "\n";
    }
    for (int c : n.children) nodeText(tree, tree.nodes[size_t(c)], in, o);
    if (!n.children.empty() || n.parent >= 0) o << in << "= " << fmt(n.color) << "\n";
}

}  // namespace

std::string rayTreeText(const RayTree& tree) {
    std::ostringstream o;
    const RayCounts& c = tree.counts;
    o << "pixel " << tree.x << "," << tree.y << "  colour " << fmt(tree.color) << "  bytes "
      << int(toByte(tree.color.x)) << " " << int(toByte(tree.color.y)) << " " << int(toByte(tree.color.z)) << "\n";
    o << "rays: " << c.primary << " primary, " << c.shadow << " shadow, " << c.reflection << " reflection, "
      << c.refraction << " refraction; " << tree.generations() << " bounce(s) deep (limit " << tree.settings.depth
      << ")\n";
    if (tree.origin != Vec3d())
        o << "points are in the scene frame: world = point + (" << tree.origin.x << ", " << tree.origin.y << ", "
          << tree.origin.z << ")\n";
    for (size_t k = 0; k < tree.roots.size(); ++k) {
        if (tree.roots.size() > 1) o << "sample " << k << " of " << tree.roots.size() << "\n";
        nodeText(tree, tree.nodes[size_t(tree.roots[k])], tree.roots.size() > 1 ? "  " : "", o);
    }
    return o.str();
}

}  // namespace specula
