// POV-Ray export: see eval/povray_export.h for the mapping and its known differences.
#include "eval/povray_export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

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

PovMaterial resolveMaterial(const RenderScene& scene, uint32_t mi, const std::vector<Vec3>& meanColor,
                            const std::vector<bool>& hasColor) {
    const Material& m = scene.materials[mi];
    PovMaterial p;
    p.diffuse = m.front.diffuse.xyz();
    p.ambient = m.front.ambient.xyz();
    p.emission = m.front.emission.xyz();
    p.specular = m.front.specular.xyz();
    p.shininess = m.front.shininess;
    p.lit = m.lighting;
    if (hasColor[mi]) {
        const Vec3 c = meanColor[mi];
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

// Level 0 of the material's texture with the texture environment applied against the
// material's diffuse colour, rows flipped (PNG row 0 is the top, t = 1; GL's row 0 is t = 0).
Image bakeTexture(const Texture& t, const Material& m, Vec3 diffuse) {
    if (!t.levelCount()) throw Error("export-pov: texture '" + t.name + "' has no decoded image");
    const TextureLevel& lv = t.level(0);
    Image img(lv.width, lv.height);
    const Vec4 fragment(diffuse, 1.f);
    for (int y = 0; y < lv.height; ++y)
        for (int x = 0; x < lv.width; ++x) {
            const Vec4 c = m.texEnv == TexEnvMode::Replace
                               ? applyTexEnv(m.texEnv, t.baseFormat, Vec4(1, 1, 1, 1), lv.at(x, y), m.texEnvColor)
                               : applyTexEnv(m.texEnv, t.baseFormat, fragment, lv.at(x, y), m.texEnvColor);
            img.at(x, lv.height - 1 - y) = clamp01(c.xyz());
        }
    return img;
}

void appendMesh(std::string& out, const RenderScene& scene, const DrawableRecord& d, bool withUv,
                std::vector<int64_t>& remap) {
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
        for (uint32_t v : verts)
            out += ",\n    <" + text::fmtList("%.7g", {double(scene.uvs[v].x), double(scene.uvs[v].y)}) + ">";
        out += "\n  }\n";
    }
    out += "  face_indices { " + std::to_string(d.triangleCount);
    for (uint32_t t = d.firstTriangle; t < end; ++t) {
        const auto& tri = scene.triangles[t];
        out += ",\n    <" + std::to_string(remap[tri[0]]) + "," + std::to_string(remap[tri[1]]) + "," +
               std::to_string(remap[tri[2]]) + ">";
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
                     std::vector<std::string>& warnings) {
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
    const uint32_t allLights = [&] {
        uint32_t mask = 0;
        for (const Light& l : scene.lights) mask |= 1u << l.lightNum;
        return mask;
    }();
    std::vector<int> textureWritten(scene.materials.size(), 0);
    std::vector<int64_t> remap(scene.positions.size(), -1);
    const std::string stem = stemOf(povPath), dir = absoluteDirOf(povPath);
    for (size_t di = 0; di < scene.drawables.size(); ++di) {
        const DrawableRecord& d = scene.drawables[di];
        if (!d.triangleCount) continue;
        const Material& m = scene.materials[d.material];
        const PovMaterial pm = resolveMaterial(scene, d.material, meanColor, hasColor);
        if (!maskWarned && (m.lightMask & allLights) != allLights) {
            warnings.push_back(d.pathString + ": some lights are disabled for this state; POV-Ray lights it with all");
            maskWarned = true;
        }
        const bool dielectric = m.refractiveIndex > 0;
        const bool textured = m.texture >= 0 && !dielectric && !scene.uvs.empty();
        out += "// " + d.pathString + "\n";
        appendMesh(out, scene, d, textured, remap);

        std::string pigment, finish;
        const bool replace = textured && m.texEnv == TexEnvMode::Replace;
        const bool lit = pm.lit && !replace;
        if (dielectric) {
            pigment = "pigment { rgbf <" + num(m.transmissive.x) + "," + num(m.transmissive.y) + "," +
                      num(m.transmissive.z) + ",1> }";
        } else if (textured) {
            const Texture& t = scene.textures[size_t(m.texture)];
            const std::string png = dir + stem + "-mat" + std::to_string(d.material) + ".png";
            if (!textureWritten[d.material]) {
                writeImage(bakeTexture(t, m, pm.diffuse), png);
                textureWritten[d.material] = 1;
            }
            const bool repeat = t.wrapS == Wrap::Repeat && t.wrapT == Wrap::Repeat;
            pigment = "uv_mapping pigment { image_map { png " + quoted(png) + " gamma 1.0" +
                      (t.magFilter == Filter::Linear ? " interpolate 2" : "") + (repeat ? "" : " once") + " } }";
        } else {
            pigment = "pigment { " + rgb(pm.diffuse) + " }";
        }
        // The pigment already holds the diffuse colour (baked into textures), so the finish
        // expresses GL's ambient and emission relative to it.
        const Vec3 ambient = divide(pm.ambient, pm.diffuse) * (m.globalAmbient.xyz() + ambientSum);
        if (dielectric) {
            finish = "finish { ambient 0 diffuse 0";
        } else if (!lit) {
            finish = "finish { ambient 0 diffuse 0 emission 1";
        } else {
            finish = "finish { diffuse 1 ambient " + rgb(ambient);
            if (mean(pm.emission) > 0) finish += " emission " + rgb(divide(pm.emission, pm.diffuse));
        }
        if (lit && mean(pm.specular) > 0 && pm.shininess >= 1) {
            if (s.specular == SpecularModel::Phong)
                finish += " phong " + num(mean(pm.specular)) + " phong_size " + num(pm.shininess);
            else
                finish += " specular " + num(mean(pm.specular)) + " roughness " + num(1.0 / pm.shininess);
        }
        if (dielectric)
            finish += " reflection { 0, 1 fresnel on } conserve_energy";
        else if (m.isMirror())
            finish += " reflection { " + rgb(m.reflective) + " }";
        finish += " }";
        if (dielectric) out += "  inside_vector <0,1,0>\n";  // POV's grammar wants it before the modifiers
        out += "  texture { " + pigment + "\n    " + finish + " }\n";
        if (dielectric) out += "  interior { ior " + num(m.refractiveIndex) + " }\n";
        if (!m.castShadow) out += "  no_shadow\n";
        out += "}\n";
    }
    return out;
}

void exportPov(const RenderScene& scene, const RenderSettings& settings, const std::string& povPath,
               std::vector<std::string>& warnings) {
    checkTextOutputPath(povPath);
    writeTextFileAtomic(povPath, povScene(scene, settings, povPath, warnings));
}

}  // namespace specula
