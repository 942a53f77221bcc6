// POV-Ray export: see eval/povray_export.h for the mapping and its known differences.
#include "eval/povray_export.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>

#include "core/base/error.h"
#include "core/base/image.h"
#include "core/render/texture_sampling.h"
#include "eval/format.h"

namespace specula {

namespace {

// Specula (right-handed, Z up) -> POV (left-handed, Y up): swap y and z.
std::string vec(Vec3 v) {
    return "<" + text::fmtList("%.7g", {double(v.x), double(v.z), double(v.y)}) + ">";
}
std::string rgb(Vec3 c) {
    return "rgb <" + text::fmtList("%.6g", {double(c.x), double(c.y), double(c.z)}) + ">";
}
std::string num(double v) {
    return text::fmt("%.6g", v);
}
constexpr double kPi = 3.14159265358979323846;

float mean(Vec3 c) {
    return (c.x + c.y + c.z) / 3.f;
}
float safeDiv(float a, float b) {
    return b > 1e-6f ? a / b : 0.f;
}
Vec3 divide(Vec3 a, Vec3 b) {
    return {safeDiv(a.x, b.x), safeDiv(a.y, b.y), safeDiv(a.z, b.z)};
}

std::string stemOf(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    std::string file = slash == std::string::npos ? path : path.substr(slash + 1);
    const size_t dot = file.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? file : file.substr(0, dot);
}
// The .pov's folder as an absolute path ending in '/': POV-Ray looks image files up relative to
// its working directory, not the scene file, so the export names them absolutely.
std::string absoluteDirOf(const std::string& path) {
    std::error_code ec;
    std::filesystem::path p = std::filesystem::absolute(std::filesystem::path(path), ec);
    if (ec) throw Error(path + ": cannot make the path absolute: " + ec.message());
    return p.parent_path().string() + "/";
}

// POV string literals: backslashes and quotes escaped (file names only).
std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

// What one material looks like in POV: the colour the pigment stands for (GL's diffuse, or the
// mean vertex colour where the colour mode takes it) and whether lighting applies.
struct PovMaterial {
    Vec3 diffuse, ambient, emission, specular;
    float shininess = 0;
    bool lit = true;
};

// `color`: the vertex colour the colour mode takes, or null when the geometry has none.
PovMaterial resolveMaterial(const Material& m, const MaterialSide& side, const Vec3* color) {
    PovMaterial p;
    p.diffuse = side.diffuse.xyz();
    p.ambient = side.ambient.xyz();
    p.emission = side.emission.xyz();
    p.specular = side.specular.xyz();
    p.shininess = side.shininess;
    p.lit = m.lighting;
    if (color) {
        const Vec3 c = *color;
        switch (m.colorMode) {
            case ColorMode::Ambient:
                p.ambient = c;
                break;
            case ColorMode::Diffuse:
                p.diffuse = c;
                break;
            case ColorMode::Specular:
                p.specular = c;
                break;
            case ColorMode::Emission:
                p.emission = c;
                break;
            case ColorMode::AmbientAndDiffuse:
                p.ambient = c;
                p.diffuse = c;
                break;
            case ColorMode::Off:
                break;
        }
        if (!m.lighting) p.diffuse = c;  // unlit GL shows the current colour
    }
    return p;
}

// Texel (x, y) of level 0 through the texture environment, against the material's diffuse.
Vec3 bakedTexel(const Texture& t, const Material& m, Vec3 diffuse, Vec4 texel) {
    const Vec4 fragment = m.texEnv == TexEnvMode::Replace ? Vec4(1, 1, 1, 1) : Vec4(diffuse, 1.f);
    return clamp01(applyTexEnv(m.texEnv, t.baseFormat, fragment, texel, m.texEnvColor).xyz());
}

// Level 0 of the material's texture with the texture environment applied against the
// material's diffuse colour, rows flipped (PNG row 0 is the top, t = 1; GL's row 0 is t = 0).
Image bakeTexture(const Texture& t, const Material& m, Vec3 diffuse) {
    if (!t.levelCount()) throw Error("export-pov: texture '" + t.name + "' has no decoded image");
    const TextureLevel& lv = t.level(0);
    Image img(lv.width, lv.height);
    for (int y = 0; y < lv.height; ++y)
        for (int x = 0; x < lv.width; ++x) img.at(x, lv.height - 1 - y) = bakedTexel(t, m, diffuse, lv.at(x, y));
    return img;
}

// A texture with a wrap mode POV lacks (clamp, mirror, border), baked over the whole-texel uv
// range [u0, u1] x [v0, v1] that a drawable uses: texel by texel, each fetched at its centre
// through the wrap with the minification filter (a texel centre gives the texel itself; past a
// GL_CLAMP edge, LINEAR gives GL's half edge, half border colour). Between baked texels POV
// interpolates as the magnification filter says.
Image bakeWrapped(const Texture& t, const Material& m, Vec3 diffuse, int u0, int u1, int v0, int v1) {
    if (!t.levelCount()) throw Error("export-pov: texture '" + t.name + "' has no decoded image");
    const int w = t.width(), h = t.height(), W = w * (u1 - u0), H = h * (v1 - v0);
    Image img(W, H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const Vec2 uv{float(u0) + (float(x) + 0.5f) / float(w), float(v0) + (float(y) + 0.5f) / float(h)};
            img.at(x, H - 1 - y) = bakedTexel(t, m, diffuse, t.sampleLevel(0, uv, t.minFilter));
        }
    return img;
}

// The drawable's uv range in whole texture periods, when a baked copy of it stays small
// (at most 4096 texels a side): false otherwise.
bool uvPeriods(const RenderScene& scene, const DrawableRecord& d, const Texture& t, int& u0, int& u1, int& v0,
               int& v1) {
    float lo[2] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
    float hi[2] = {-lo[0], -lo[1]};
    for (uint32_t tr = d.firstTriangle; tr < d.firstTriangle + d.triangleCount; ++tr)
        for (uint32_t v : scene.triangles[tr]) {
            const Vec2 uv = scene.uvs[v];
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return false;
            lo[0] = std::min(lo[0], uv.x), hi[0] = std::max(hi[0], uv.x);
            lo[1] = std::min(lo[1], uv.y), hi[1] = std::max(hi[1], uv.y);
        }
    if (!(hi[0] >= lo[0]) || std::fabs(lo[0]) > 1e4f || std::fabs(hi[0]) > 1e4f || std::fabs(lo[1]) > 1e4f ||
        std::fabs(hi[1]) > 1e4f)
        return false;
    u0 = int(std::floor(lo[0])), u1 = std::max(int(std::ceil(hi[0])), u0 + 1);
    v0 = int(std::floor(lo[1])), v1 = std::max(int(std::ceil(hi[1])), v0 + 1);
    return int64_t(t.width()) * (u1 - u0) <= 4096 && int64_t(t.height()) * (v1 - v0) <= 4096;
}

// `vertexTexture`: when set, the POV texture of each vertex (its colour through the colour
// mode); mesh2 interpolates the textures of a face's three vertices, as GL interpolates colours.
// `uvBox` (u0, v0, u1, v1): when set, uvs are written relative to it (for a baked wrap).
void appendMesh(std::string& out, const RenderScene& scene, const DrawableRecord& d, bool withUv,
                std::vector<int64_t>& remap, const std::function<std::string(uint32_t)>& vertexTexture,
                const int* uvBox) {
    std::vector<uint32_t> verts;
    const uint32_t end = d.firstTriangle + d.triangleCount;
    for (uint32_t t = d.firstTriangle; t < end; ++t)
        for (uint32_t v : scene.triangles[t])
            if (remap[v] < 0) {
                remap[v] = int64_t(verts.size());
                verts.push_back(v);
            }
    out += "mesh2 {\n  vertex_vectors { " + std::to_string(verts.size());
    for (uint32_t v : verts) out += ",\n    " + vec(scene.positions[v]);
    out += "\n  }\n  normal_vectors { " + std::to_string(verts.size());
    for (uint32_t v : verts) {
        Vec3 n = scene.normals[v];
        if (!(length(n) > 1e-12f) || !isFinite(n)) n = Vec3{0, 0, 1};
        out += ",\n    " + vec(normalize(n));
    }
    out += "\n  }\n";
    if (withUv) {
        out += "  uv_vectors { " + std::to_string(verts.size());
        for (uint32_t v : verts) {
            double u = scene.uvs[v].x, w = scene.uvs[v].y;
            if (uvBox) {
                u = (u - uvBox[0]) / double(uvBox[2] - uvBox[0]);
                w = (w - uvBox[1]) / double(uvBox[3] - uvBox[1]);
            }
            out += ",\n    <" + text::fmtList("%.7g", {u, w}) + ">";
        }
        out += "\n  }\n";
    }
    // Per-vertex textures, each written once (index into texture_list per remapped vertex).
    std::vector<size_t> texOf;
    if (vertexTexture) {
        std::map<std::string, size_t> index;
        std::vector<const std::string*> list;
        texOf.reserve(verts.size());
        for (uint32_t v : verts) {
            auto it = index.emplace(vertexTexture(v), list.size()).first;
            if (it->second == list.size()) list.push_back(&it->first);
            texOf.push_back(it->second);
        }
        out += "  texture_list { " + std::to_string(list.size());
        for (const std::string* t : list) out += ",\n    " + *t;
        out += "\n  }\n";
    }
    out += "  face_indices { " + std::to_string(d.triangleCount);
    for (uint32_t t = d.firstTriangle; t < end; ++t) {
        const auto& tri = scene.triangles[t];
        out += ",\n    <" + std::to_string(remap[tri[0]]) + "," + std::to_string(remap[tri[1]]) + "," +
               std::to_string(remap[tri[2]]) + ">";
        if (vertexTexture)
            out += ", " + std::to_string(texOf[size_t(remap[tri[0]])]) + ", " +
                   std::to_string(texOf[size_t(remap[tri[1]])]) + ", " + std::to_string(texOf[size_t(remap[tri[2]])]);
    }
    out += "\n  }\n";
    for (uint32_t v : verts) remap[v] = -1;
}

std::string lightBlock(const Light& l, const RenderScene& scene) {
    std::string out = "// " + l.name + (l.headlight ? " (headlight)" : "") + "\n";
    Vec3 colour = l.diffuse.xyz();
    const float radius = std::max(scene.boundRadius, 1e-3f);
    std::string extra;
    if (l.directional) {
        const Vec3 from = scene.boundCenter + normalize(l.direction) * (100.f * radius);
        out += "light_source { " + vec(from) + " color " + rgb(colour) + "\n  parallel point_at " +
               vec(scene.boundCenter) + "\n}\n";
        return out;
    }
    const PovFade f = fitPovFade(l.constantAttenuation, l.linearAttenuation, l.quadraticAttenuation, radius);
    colour = colour * f.colorScale;
    if (f.fade) {
        extra += "  fade_distance " + num(f.fadeDistance) + " fade_power " + num(f.fadePower) + "  // GL 1/(" +
                 num(l.constantAttenuation) + " + " + num(l.linearAttenuation) + " d + " + num(l.quadraticAttenuation) +
                 " d^2); max relative error " + num(f.maxRelativeError) + "\n";
    }
    out += "light_source { " + vec(l.position) + " color " + rgb(colour) + "\n";
    if (l.isSpot()) {
        const float cutoff = std::min(l.spotCutoff, 90.f);
        out += "  spotlight point_at " + vec(l.position + l.spotDirection) + "\n  radius " +
               num(std::max(cutoff - 0.5f, 0.f)) + " falloff " + num(cutoff) + " tightness " + num(l.spotExponent) +
               "\n";
    }
    return out + extra + "}\n";
}

}  // namespace

PovFade fitPovFade(float kc, float kl, float kq, float radius) {
    PovFade f;
    if (kl <= 0 && kq <= 0) {
        f.colorScale = kc > 0 ? 1.f / kc : 1.f;
        return f;
    }
    const double R = std::max(double(radius), 1e-3);
    auto gl = [&](double d) { return 1.0 / (kc + kl * d + kq * d * d); };
    const double d1 = 0.25 * R, d2 = R;
    double bestErr = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 50; ++i) {
        const double p = 0.5 + 0.05 * i;
        // Match A/(1 + x d^p) to gl at d1 and d2: r (1 + x d1^p) = 1 + x d2^p, r = gl(d1)/gl(d2).
        const double r = gl(d1) / gl(d2);
        const double denom = std::pow(d2, p) - r * std::pow(d1, p);
        if (!(denom > 0)) continue;
        const double x = (r - 1) / denom;
        if (!(x > 0)) continue;
        const double A = gl(d1) * (1 + x * std::pow(d1, p));
        double err = 0;
        for (int k = 0; k < 64; ++k) {
            const double d = R * 0.05 * std::pow(40.0, k / 63.0);  // R/20 .. 2R, log spaced
            const double pov = A / (1 + x * std::pow(d, p));
            err = std::max(err, std::fabs(pov - gl(d)) / gl(d));
        }
        if (err < bestErr) {
            bestErr = err;
            f.fade = true;
            f.fadePower = float(p);
            f.fadeDistance = float(std::pow(x, -1.0 / p));
            f.colorScale = float(A / 2);  // POV's fade is 2 / (1 + (d/fd)^p)
            f.maxRelativeError = float(err);
        }
    }
    if (!f.fade) throw Error("export-pov: cannot fit attenuation " + num(kc) + "/" + num(kl) + "/" + num(kq));
    return f;
}

std::string povScene(const RenderScene& scene, const RenderSettings& s, const std::string& povPath,
                     std::vector<std::string>& warnings, const PovProgress& onTriangles) {
    const float aspect = float(s.width) / float(s.height);
    const CameraDef& cam = scene.camera;
    const double hfov = 2.0 * std::atan(std::tan(double(cam.fovyDeg) * kPi / 360.0) * aspect) * 180.0 / kPi;
    std::string out;
    out.reserve(scene.triangleCount() * 120 + 4096);
    out += "// Exported by `specula export-pov` from " + scene.sourceFile + " (" + std::to_string(s.width) + "x" +
           std::to_string(s.height) + ", depth " + std::to_string(s.depth) +
           ").\n"
           "// Coordinates: Specula's (x, y, z) written as <x, z, y> (POV is left-handed, Y up).\n"
           "// Render: povray +I" +
           stemOf(povPath) + ".pov +W" + std::to_string(s.width) + " +H" + std::to_string(s.height) +
           " -A File_Gamma=1.0\n#version 3.7;\n\n";

    // Ambient: GL sums the global ambient and every light's ambient; POV has one ambient_light.
    Vec3 ambientSum{0, 0, 0};
    for (const Light& l : scene.lights) ambientSum += l.ambient.xyz();
    out += "global_settings {\n  assumed_gamma 1.0\n  max_trace_level " + std::to_string(s.depth + 1) +
           "\n  ambient_light rgb <1,1,1>\n}\n\nbackground { color " + rgb(scene.background) + " }\n\n";
    out += "camera {\n  perspective\n  location " + vec(cam.eye) + "\n  sky " + vec(cam.up) + "\n  right x*" +
           num(aspect) + "\n  up y\n  angle " + num(hfov) + "\n  look_at " + vec(cam.center) + "\n}\n\n";
    for (const Light& l : scene.lights) out += lightBlock(l, scene);
    out += "\n";

    // Mean vertex colour per material (POV's mesh2 could carry per-vertex textures, not colours).
    std::vector<Vec3> meanColor(scene.materials.size(), Vec3{0, 0, 0});
    std::vector<double> colorCount(scene.materials.size(), 0);
    std::vector<bool> hasColor(scene.materials.size(), false);
    if (scene.features.vertexColors) {
        for (size_t t = 0; t < scene.triangles.size(); ++t) {
            const uint32_t mi = scene.triangleMaterial[t];
            for (uint32_t v : scene.triangles[t]) meanColor[mi] += scene.colors[v].xyz();
            colorCount[mi] += 3;
        }
        for (size_t i = 0; i < meanColor.size(); ++i)
            if (colorCount[i] > 0) {
                meanColor[i] = meanColor[i] * float(1.0 / colorCount[i]);
                hasColor[i] = true;
            }
    }

    bool maskWarned = false;
    std::vector<bool> unitsWarned(scene.materials.size());
    const uint32_t allLights = [&] {
        uint32_t mask = 0;
        for (const Light& l : scene.lights) mask |= 1u << l.lightNum;
        return mask;
    }();
    std::vector<int> textureWritten(scene.materials.size(), 0);
    std::vector<int64_t> remap(scene.positions.size(), -1);
    const std::string stem = stemOf(povPath), dir = absoluteDirOf(povPath);
    size_t trianglesDone = 0;
    for (size_t di = 0; di < scene.drawables.size(); ++di) {
        const DrawableRecord& d = scene.drawables[di];
        if (!d.triangleCount) continue;
        if (onTriangles) onTriangles(trianglesDone, scene.triangleCount());
        trianglesDone += d.triangleCount;
        const Material& m = scene.materials[d.material];
        // The colour the colour mode takes: the drawable's own when all its vertices share one,
        // else the material's mean (replaced per vertex below where POV can interpolate).
        const bool colorsVary = hasColor[d.material] && [&] {
            const Vec4 first = scene.colors[scene.triangles[d.firstTriangle][0]];
            for (uint32_t tr = d.firstTriangle; tr < d.firstTriangle + d.triangleCount; ++tr)
                for (uint32_t v : scene.triangles[tr])
                    if (!(scene.colors[v] == first)) return true;
            return false;
        }();
        const Vec3 ownColor =
            scene.colors.empty() ? Vec3{0, 0, 0} : scene.colors[scene.triangles[d.firstTriangle][0]].xyz();
        const Vec3* color = !hasColor[d.material] ? nullptr : colorsVary ? &meanColor[d.material] : &ownColor;
        const PovMaterial pm = resolveMaterial(m, m.front, color);
        if (!maskWarned && (m.lightMask & allLights) != allLights) {
            warnings.push_back(d.pathString() +
                               ": some lights are disabled for this state; POV-Ray lights it with all");
            maskWarned = true;
        }
        if (m.unitCount && !unitsWarned[d.material]) {  // exported untextured, named once per material
            unitsWarned[d.material] = true;
            warnings.push_back(d.pathString() +
                               ": texture units with texgen, a TexMat, a cube map, more than one unit or a "
                               "TexEnvCombine are not exported; POV-Ray draws it untextured");
        }
        const bool dielectric = m.refractiveIndex > 0;
        const bool textured = m.texture >= 0 && !dielectric && !scene.uvs.empty();

        const bool replace = textured && m.texEnv == TexEnvMode::Replace;
        std::string pigment;
        int uvBox[4] = {0, 0, 1, 1};
        bool baked = false;
        if (dielectric) {
            pigment = "pigment { rgbf <" + num(m.transmissive.x) + "," + num(m.transmissive.y) + "," +
                      num(m.transmissive.z) + ",1> }";
        } else if (textured) {
            const Texture& t = scene.textures[size_t(m.texture)];
            const bool repeat = t.wrapS == Wrap::Repeat && t.wrapT == Wrap::Repeat;
            std::string png;
            if (!repeat && uvPeriods(scene, d, t, uvBox[0], uvBox[2], uvBox[1], uvBox[3])) {
                png = dir + stem + "-mat" + std::to_string(d.material) + "-d" + std::to_string(di) + ".png";
                writeImage(bakeWrapped(t, m, pm.diffuse, uvBox[0], uvBox[2], uvBox[1], uvBox[3]), png);
                baked = true;
            } else {
                png = dir + stem + "-mat" + std::to_string(d.material) + ".png";
                if (!textureWritten[d.material]) {
                    writeImage(bakeTexture(t, m, pm.diffuse), png);
                    textureWritten[d.material] = 1;
                }
            }
            pigment = "uv_mapping pigment { image_map { png " + specula::quoted(png) + " gamma 1.0" +
                      (t.magFilter == Filter::Linear ? " interpolate 2" : "") + (repeat || baked ? "" : " once") +
                      " } }";
        }
        // One POV texture: `p` with the pigment above (or its own colour), `lightFacing` false for
        // the unlit back of a one-sided surface (see interior_texture below).
        auto textureOf = [&](const PovMaterial& p, bool lightFacing) {
            const std::string pig = pigment.empty() ? "pigment { " + rgb(p.diffuse) + " }" : pigment;
            const bool lit = p.lit && !replace;
            // The pigment already holds the diffuse colour (baked into textures), so the finish
            // expresses GL's ambient and emission relative to it.
            const Vec3 ambient = divide(p.ambient, p.diffuse) * (m.globalAmbient.xyz() + ambientSum);
            std::string finish;
            if (dielectric) {
                finish = "finish { ambient 0 diffuse 0";
            } else if (!lit) {
                finish = "finish { ambient 0 diffuse 0 emission 1";
            } else {
                finish = std::string("finish { diffuse ") + (lightFacing ? "1" : "0") + " ambient " + rgb(ambient);
                if (mean(p.emission) > 0) finish += " emission " + rgb(divide(p.emission, p.diffuse));
            }
            if (lit && lightFacing && mean(p.specular) > 0 && p.shininess >= 1) {
                if (s.specular == SpecularModel::Phong)
                    finish += " phong " + num(mean(p.specular)) + " phong_size " + num(p.shininess);
                else
                    finish += " specular " + num(mean(p.specular)) + " roughness " + num(1.0 / p.shininess);
            }
            if (dielectric)
                finish += " reflection { 0, 1 fresnel on } conserve_energy";
            else if (m.isMirror())
                finish += " reflection { " + rgb(m.reflective) + " }";
            return pig + " " + finish + " } }";  // the body of a texture block
        };
        // Vertex colours that vary over the drawable: one texture per distinct colour, interpolated
        // over each face. Untextured, opaque, non-mirror materials only: a textured or glass one
        // keeps the mean colour, and so does a mirror, since POV evaluates each vertex's texture
        // with its own reflection ray (three per hit, which Specula's ray counts would not match).
        std::function<std::string(uint32_t)> perVertex;
        if (colorsVary && pigment.empty() && !m.isMirror())
            perVertex = [&](uint32_t v) {
                const Vec3 c = scene.colors[v].xyz();
                return "texture { " + textureOf(resolveMaterial(m, m.front, &c), true);
            };
        out += "// " + d.pathString() + "\n";
        appendMesh(out, scene, d, textured, remap, perVertex, baked ? uvBox : nullptr);
        if (dielectric) out += "  inside_vector <0,1,0>\n";  // POV's grammar wants it before the modifiers
        out += "  texture { " + textureOf(pm, true) + "\n";  // faces without a texture_list entry
        // POV lights a surface from whichever side the ray arrives on; GL lights the back of a
        // one-sided surface with the front material and the normal as given, which faces away
        // from every light in front of it: ambient and emission only. interior_texture is what
        // POV shows on a face's back (the side its winding does not face); two-sided lighting
        // uses the back material.
        if (!dielectric) {
            out += "  interior_texture { " +
                   (m.twoSided ? textureOf(resolveMaterial(m, m.back, color), true) : textureOf(pm, false)) + "\n";
        }
        if (dielectric) out += "  interior { ior " + num(m.refractiveIndex) + " }\n";
        if (!m.castShadow) out += "  no_shadow\n";
        out += "}\n";
    }
    return out;
}

void exportPov(const RenderScene& scene, const RenderSettings& settings, const std::string& povPath,
               std::vector<std::string>& warnings, const PovProgress& onTriangles) {
    checkTextOutputPath(povPath);
    writeTextFileAtomic(povPath, povScene(scene, settings, povPath, warnings, onTriangles));
}

}  // namespace specula
