// make_scenes.cpp - writes the Specula test scenes.
//
//   specula_make_scenes OUTDIR [--large]  write OUTDIR/mirror-lights.osgt, two-mirrors.osgt,
//                                     spot-attenuation.osgt, wrap-texenv.osgt, glass.osgt,
//                                     cornell-box.osgt, texture-units.osgt and the textures
//                                     OUTDIR/images/*.png;
//                                     with --large also large-mesh.osgb (1,008,200 triangles,
//                                     about 24 MB, not committed: see .gitignore)
//   specula_make_scenes --check FILE  print a summary of a scene file (names, triangles,
//                                     descriptions, lights, bound, home eye, normal sanity)
//
// Everything is deterministic (integer-hash noise, no clocks), so two runs give identical
// bytes. Files are written to a temporary name in the target directory and then renamed.
//
// Conventions used by the renderer: Z is up, the home view looks along +Y from
// bound.center() - (0, radius / sin(15 deg), 0); mirrors and shadow flags are
// "Photorealism: Material.*" strings in the node's description list.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <osg/AlphaFunc>
#include <osg/BlendFunc>
#include <osg/CullFace>
#include <osg/Fog>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Image>
#include <osg/Light>
#include <osg/LightModel>
#include <osg/LightSource>
#include <osg/Material>
#include <osg/MatrixTransform>
#include <osg/ShadeModel>
#include <osg/TexEnv>
#include <osg/TexEnvCombine>
#include <osg/TexGen>
#include <osg/Texture2D>
#include <osg/TextureCubeMap>
#include <osg/TriangleIndexFunctor>
#include <osgDB/FileNameUtils>
#include <osgDB/FileUtils>
#include <osgDB/ReadFile>
#include <osgDB/Registry>
#include <string>
#include <vector>

namespace {

const float kPi = 3.14159265358979f;
const char* kMirror85 = "Photorealism: Material.reflectiveColor 0.85 0.85 0.85";
const char* kMirror90 = "Photorealism: Material.reflectiveColor 0.9 0.9 0.9";
const char* kNoShadow = "Photorealism: Material.castShadow 0";

[[noreturn]] void fail(const std::string& msg) {
    std::cerr << "specula_make_scenes: error: " << msg << std::endl;
    std::exit(1);
}

// ---------------------------------------------------------------------------
// Integer-hash value noise (periodic, so the textures tile with REPEAT wrap)
// ---------------------------------------------------------------------------

uint32_t hashInts(int32_t x, int32_t y, uint32_t seed) {
    uint32_t h = seed * 0x9E3779B1u;
    h ^= static_cast<uint32_t>(x) * 0x8DA6B343u;
    h ^= static_cast<uint32_t>(y) * 0xD8163841u;
    h = (h ^ (h >> 16)) * 0x7FEB352Du;
    h = (h ^ (h >> 15)) * 0x846CA68Bu;
    return h ^ (h >> 16);
}

float hashUnit(int x, int y, uint32_t seed) {  // in [0,1)
    return static_cast<float>(hashInts(x, y, seed) >> 8) * (1.0f / 16777216.0f);
}

int wrap(int i, int n) {
    return ((i % n) + n) % n;
}
float smooth(float t) {
    return t * t * (3.0f - 2.0f * t);
}
float lerp(float a, float b, float t) {
    return a + (b - a) * t;
}

// Value noise on a lattice that repeats every px x py cells.
float valueNoise(float x, float y, int px, int py, uint32_t seed) {
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float sx = smooth(x - x0), sy = smooth(y - y0);
    auto at = [&](int i, int j) { return hashUnit(wrap(i, px), wrap(j, py), seed); };
    return lerp(lerp(at(x0, y0), at(x0 + 1, y0), sx), lerp(at(x0, y0 + 1), at(x0 + 1, y0 + 1), sx), sy);
}

// Fractal sum of periodic value noise; u,v in [0,1) texture space. Result in [0,1).
float fbm(float u, float v, int px, int py, int octaves, uint32_t seed) {
    float sum = 0.0f, amp = 1.0f, norm = 0.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += amp * valueNoise(u * px, v * py, px, py, seed + 101u * o);
        norm += amp;
        amp *= 0.5f;
        px *= 2;
        py *= 2;
    }
    return sum / norm;
}

// ---------------------------------------------------------------------------
// Procedural textures
// ---------------------------------------------------------------------------

struct Rgb {
    float r, g, b;
};
Rgb mix(const Rgb& a, const Rgb& b, float t) {
    return {lerp(a.r, b.r, t), lerp(a.g, b.g, t), lerp(a.b, b.b, t)};
}
Rgb scale(const Rgb& a, float s) {
    return {a.r * s, a.g * s, a.b * s};
}

osg::ref_ptr<osg::Image> makeImage(int size, const std::function<Rgb(int, int)>& texel) {
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_RGB, GL_UNSIGNED_BYTE);
    auto toByte = [](float c) {
        const float v = std::round(c * 255.0f);
        return static_cast<unsigned char>(v < 0.0f ? 0.0f : (v > 255.0f ? 255.0f : v));
    };
    for (int y = 0; y < size; ++y) {  // row 0 is the bottom row (t = 0) in OSG's convention
        unsigned char* row = img->data(0, y);
        for (int x = 0; x < size; ++x) {
            const Rgb c = texel(x, y);
            row[3 * x + 0] = toByte(c.r);
            row[3 * x + 1] = toByte(c.g);
            row[3 * x + 2] = toByte(c.b);
        }
    }
    return img;
}

// 512x512 floor: 4x4 checker of cream / terracotta tiles with grey grout and a slight bevel.
Rgb floorTexel(int x, int y) {
    const int tile = 128, grout = 3;
    const int tx = x / tile, ty = y / tile, lx = x % tile, ly = y % tile;
    const float u = x / 512.0f, v = y / 512.0f;
    const float fine = fbm(u, v, 16, 16, 4, 11u) - 0.5f;
    if (lx < grout || lx >= tile - grout || ly < grout || ly >= tile - grout)
        return scale({0.46f, 0.45f, 0.43f}, 0.9f + 0.3f * fine);
    const Rgb cream{0.86f, 0.82f, 0.72f}, terracotta{0.64f, 0.31f, 0.20f};
    Rgb c = ((tx + ty) % 2 == 0) ? cream : terracotta;
    c = scale(c, 0.93f + 0.10f * hashUnit(tx, ty, 12u) + 0.18f * fine);
    const int edge = std::min(std::min(lx - grout, tile - 1 - grout - lx), std::min(ly - grout, tile - 1 - grout - ly));
    if (edge < 4) c = scale(c, 0.88f + 0.03f * edge);
    return c;
}

// 256x256 bricks: 8 rows of 4 bricks (running bond), light mortar, per-brick tint.
Rgb brickTexel(int x, int y) {
    const int rowH = 32, brickW = 64, mortar = 4;
    const int row = y / rowH, ly = y % rowH;
    const int xs = x + (row % 2) * (brickW / 2);
    const int bx = (xs / brickW) % (256 / brickW), lx = xs % brickW;
    const float u = x / 256.0f, v = y / 256.0f;
    const float speck = fbm(u, v, 32, 32, 3, 21u) - 0.5f;
    if (ly < mortar || lx < mortar) return scale({0.74f, 0.71f, 0.65f}, 0.92f + 0.25f * speck);
    const float tint = hashUnit(bx, row, 22u);
    Rgb c = mix({0.60f, 0.24f, 0.15f}, {0.70f, 0.38f, 0.24f}, tint);
    return scale(c, 0.9f + 0.45f * speck + 0.1f * hashUnit(bx, row, 23u));
}

// 256x256 wood: warped ring pattern along v (grain runs along the cylinder axis).
Rgb woodTexel(int x, int y) {
    const float u = x / 256.0f, v = y / 256.0f;
    const float warp = fbm(u, v, 3, 2, 3, 31u);
    float ring = 6.0f * u + 1.2f * warp;
    ring -= std::floor(ring);
    const float band = std::pow(0.5f + 0.5f * std::cos(2.0f * kPi * ring), 4.0f);
    const float streak = valueNoise(u * 64.0f, v * 4.0f, 64, 4, 32u);
    const Rgb light{0.80f, 0.60f, 0.38f}, dark{0.50f, 0.31f, 0.16f};
    return scale(mix(light, dark, 0.75f * band + 0.25f * streak), 0.95f + 0.1f * warp);
}

// ---------------------------------------------------------------------------
// Atomic file output
// ---------------------------------------------------------------------------

// Writes through a temporary file in the same directory, then renames it into place.
void writeAtomically(const std::string& path, const std::function<bool(std::ostream&)>& writer) {
    const std::string tmp = osgDB::concatPaths(osgDB::getFilePath(path), "." + osgDB::getSimpleFileName(path) + ".tmp");
    {
        std::ofstream out(tmp.c_str(), std::ios::out | std::ios::binary | std::ios::trunc);
        if (!out) fail("cannot create '" + tmp + "' (is the output directory writable?)");
        const bool ok = writer(out);
        out.flush();
        if (!ok || !out.good()) {
            out.close();
            std::remove(tmp.c_str());
            fail("writing '" + tmp + "' failed");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        fail("cannot rename '" + tmp + "' to '" + path + "'");
    }
}

osgDB::ReaderWriter* pluginFor(const std::string& ext) {
    osgDB::ReaderWriter* rw = osgDB::Registry::instance()->getReaderWriterForExtension(ext);
    if (!rw) fail("no OpenSceneGraph plugin for '." + ext + "' files");
    return rw;
}

// Writes a texture PNG, reads it back and returns the image with its relative file name,
// so the .osgt refers to the external file instead of embedding pixels.
osg::ref_ptr<osg::Image> writeTexture(const std::string& outdir, const std::string& name, int size,
                                      const std::function<Rgb(int, int)>& texel) {
    osg::ref_ptr<osg::Image> img = makeImage(size, texel);
    const std::string rel = "images/" + name + ".png";
    const std::string full = osgDB::concatPaths(outdir, rel);
    osgDB::ReaderWriter* rw = pluginFor("png");
    writeAtomically(full, [&](std::ostream& out) { return rw->writeImage(*img, out).success(); });
    osg::ref_ptr<osg::Image> loaded = osgDB::readRefImageFile(full);
    if (!loaded || loaded->s() != size || loaded->t() != size) fail("cannot read back '" + full + "'");
    loaded->setFileName(rel);
    return loaded;
}

void writeScene(const std::string& path, osg::Node* scene) {
    osgDB::ReaderWriter* rw = pluginFor("osgt");
    osg::ref_ptr<osgDB::Options> opt = new osgDB::Options("WriteImageHint=UseExternal");
    opt->setPluginStringData("fileType", "Ascii");  // what the plugin sets itself for *.osgt
    writeAtomically(path, [&](std::ostream& out) { return rw->writeNode(*scene, out, opt.get()).success(); });
}

// ---------------------------------------------------------------------------
// Geometry builders (all with per-vertex unit normals, CCW front faces seen from outside)
// ---------------------------------------------------------------------------

struct Mesh {
    osg::ref_ptr<osg::Geometry> geom = new osg::Geometry;
    osg::ref_ptr<osg::Vec3Array> pos = new osg::Vec3Array;
    osg::ref_ptr<osg::Vec3Array> nrm = new osg::Vec3Array;
    osg::ref_ptr<osg::Vec2Array> uv;   // texture coordinates (unit 0), textured meshes only
    osg::ref_ptr<osg::Vec4Array> col;  // per-vertex colours, coloured meshes only

    Mesh(const std::string& name, bool textured, bool coloured = false) {
        geom->setName(name);
        if (textured) uv = new osg::Vec2Array;
        if (coloured) col = new osg::Vec4Array;
    }
    unsigned short add(const osg::Vec3& p, osg::Vec3 n, const osg::Vec2& t = osg::Vec2(),
                       const osg::Vec4& c = osg::Vec4(1, 1, 1, 1)) {
        n.normalize();
        pos->push_back(p);
        nrm->push_back(n);
        if (uv) uv->push_back(t);
        if (col) col->push_back(c);
        if (pos->size() > 65535) fail("mesh '" + geom->getName() + "' too large for 16-bit indices");
        return static_cast<unsigned short>(pos->size() - 1);
    }
    unsigned short count() const { return static_cast<unsigned short>(pos->size()); }
    osg::ref_ptr<osg::DrawElementsUShort> elements(GLenum mode) {
        osg::ref_ptr<osg::DrawElementsUShort> de = new osg::DrawElementsUShort(mode);
        geom->addPrimitiveSet(de.get());
        return de;
    }
    void drawArrays(GLenum mode, unsigned first, unsigned n) {
        geom->addPrimitiveSet(new osg::DrawArrays(mode, first, n));
    }
    osg::ref_ptr<osg::Geometry> finish() {
        geom->setVertexArray(pos.get());
        geom->setNormalArray(nrm.get(), osg::Array::BIND_PER_VERTEX);
        if (uv) geom->setTexCoordArray(0, uv.get(), osg::Array::BIND_PER_VERTEX);
        if (col) geom->setColorArray(col.get(), osg::Array::BIND_PER_VERTEX);
        return geom;
    }
};

// Flat patch origin + s*U + t*V (s,t in [0,1]), normal U x V, split into nu x nv cells.
// asQuads: indexed GL_QUADS; otherwise one DrawArrays GL_TRIANGLE_STRIP per row of cells.
// Texture coordinates are metres times uvPerMetre.
osg::ref_ptr<osg::Geometry> patch(const std::string& name, const osg::Vec3& origin, const osg::Vec3& U,
                                  const osg::Vec3& V, int nu, int nv, float uvPerMetre, bool asQuads) {
    Mesh m(name, uvPerMetre > 0.0f);
    const osg::Vec3 n = U ^ V;
    const float lu = U.length(), lv = V.length();
    auto vertex = [&](int i, int j) {
        const float s = float(i) / nu, t = float(j) / nv;
        return m.add(origin + U * s + V * t, n, osg::Vec2(s * lu, t * lv) * uvPerMetre);
    };
    if (asQuads) {
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) vertex(i, j);
        auto quads = m.elements(GL_QUADS);
        for (int j = 0; j < nv; ++j)
            for (int i = 0; i < nu; ++i) {
                const unsigned short a = j * (nu + 1) + i;
                quads->push_back(a);
                quads->push_back(a + 1);
                quads->push_back(a + 1 + (nu + 1));
                quads->push_back(a + (nu + 1));
            }
    } else {
        for (int j = 0; j < nv; ++j) {  // strip order: top, bottom, top, bottom ... keeps CCW
            const unsigned first = m.count();
            for (int i = 0; i <= nu; ++i) {
                vertex(i, j + 1);
                vertex(i, j);
            }
            m.drawArrays(GL_TRIANGLE_STRIP, first, 2 * (nu + 1));
        }
    }
    return m.finish();
}

// Axis-aligned box centred at c with half extents h; each face an n x n grid of indexed
// GL_TRIANGLES; texture coordinates 0..1 per face when textured.
osg::ref_ptr<osg::Geometry> box(const std::string& name, const osg::Vec3& c, const osg::Vec3& h, int n, bool textured) {
    Mesh m(name, textured);
    auto tris = m.elements(GL_TRIANGLES);
    const osg::Vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
    const osg::Vec3 faces[6][3] = {// normal, u, v with u x v = normal
                                   {X, Y, Z}, {-X, -Y, Z}, {Y, -X, Z}, {-Y, X, Z}, {Z, X, Y}, {-Z, X, -Y}};
    for (const auto& f : faces) {
        const osg::Vec3 N = f[0], U = f[1], V = f[2];
        const float hn = std::fabs(N * h), hu = std::fabs(U * h), hv = std::fabs(V * h);
        const unsigned short base = m.count();
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const float s = float(i) / n, t = float(j) / n;
                m.add(c + N * hn + U * ((2 * s - 1) * hu) + V * ((2 * t - 1) * hv), N, osg::Vec2(s, t));
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const unsigned short a = base + j * (n + 1) + i, b = a + 1, d = a + (n + 1), e = d + 1;
                for (unsigned short k : {a, b, e, a, e, d}) tris->push_back(k);
            }
    }
    return m.finish();
}

// Sphere of radius r at c: one indexed GL_TRIANGLE_STRIP per latitude band, polar caps as
// GL_TRIANGLES (so there are no degenerate triangles).
osg::ref_ptr<osg::Geometry> sphere(const std::string& name, const osg::Vec3& c, float r, int slices, int stacks) {
    Mesh m(name, false);
    auto dir = [&](int i, int j) {
        const float lon = 2 * kPi * i / slices, lat = -kPi / 2 + kPi * j / stacks;
        return osg::Vec3(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
    };
    auto ring = [&](int j, int i) { return static_cast<unsigned short>(1 + (j - 1) * slices + (i % slices)); };
    m.add(c - osg::Vec3(0, 0, r), osg::Vec3(0, 0, -1));  // south pole, index 0
    for (int j = 1; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) m.add(c + dir(i, j) * r, dir(i, j));
    const unsigned short north = m.add(c + osg::Vec3(0, 0, r), osg::Vec3(0, 0, 1));
    auto caps = m.elements(GL_TRIANGLES);
    for (int i = 0; i < slices; ++i) {
        for (unsigned short k : {ring(1, i), (unsigned short)0, ring(1, i + 1)}) caps->push_back(k);
        for (unsigned short k : {ring(stacks - 1, i), ring(stacks - 1, i + 1), north}) caps->push_back(k);
    }
    for (int j = 1; j < stacks - 1; ++j) {
        auto strip = m.elements(GL_TRIANGLE_STRIP);
        for (int i = 0; i <= slices; ++i) {
            strip->push_back(ring(j + 1, i));
            strip->push_back(ring(j, i));
        }
    }
    return m.finish();
}

// Upright cylinder (base on z = 0): side as a DrawArrays GL_TRIANGLE_STRIP with the texture
// wrapped twice around, caps as indexed GL_TRIANGLES.
osg::ref_ptr<osg::Geometry> cylinder(const std::string& name, float r, float h, int slices, bool textured) {
    Mesh m(name, textured);
    for (int i = 0; i <= slices; ++i) {
        const float a = 2 * kPi * i / slices;
        const osg::Vec3 n(std::cos(a), std::sin(a), 0);
        m.add(n * r + osg::Vec3(0, 0, h), n, osg::Vec2(2.0f * i / slices, h));
        m.add(n * r, n, osg::Vec2(2.0f * i / slices, 0));
    }
    m.drawArrays(GL_TRIANGLE_STRIP, 0, 2 * (slices + 1));
    auto caps = m.elements(GL_TRIANGLES);
    for (int top = 0; top < 2; ++top) {
        const osg::Vec3 n(0, 0, top ? 1.0f : -1.0f);
        const float z = top ? h : 0.0f;
        const unsigned short centre = m.add(osg::Vec3(0, 0, z), n, osg::Vec2(0.5f, 0.5f));
        for (int i = 0; i < slices; ++i) {
            const float a = 2 * kPi * i / slices;
            m.add(osg::Vec3(r * std::cos(a), r * std::sin(a), z), n,
                  osg::Vec2(0.5f + 0.5f * std::cos(a), 0.5f + 0.5f * std::sin(a)));
        }
        for (int i = 0; i < slices; ++i) {
            const unsigned short a = centre + 1 + i, b = centre + 1 + (i + 1) % slices;
            for (unsigned short k : {centre, top ? a : b, top ? b : a}) caps->push_back(k);
        }
    }
    return m.finish();
}

// Torus lying flat (axis Z) with a rainbow of per-vertex colours; indexed GL_QUADS.
osg::ref_ptr<osg::Geometry> torus(const std::string& name, float R, float r, int nMajor, int nMinor) {
    Mesh m(name, false, true);
    for (int i = 0; i <= nMajor; ++i)
        for (int j = 0; j <= nMinor; ++j) {
            const float phi = 2 * kPi * i / nMajor, th = 2 * kPi * j / nMinor;
            const osg::Vec3 n(std::cos(th) * std::cos(phi), std::cos(th) * std::sin(phi), std::sin(th));
            const osg::Vec3 p((R + r * std::cos(th)) * std::cos(phi), (R + r * std::cos(th)) * std::sin(phi),
                              r * std::sin(th));
            const osg::Vec4 colour(0.5f + 0.45f * std::cos(phi), 0.5f + 0.45f * std::cos(phi - 2.094f),
                                   0.5f + 0.45f * std::cos(phi + 2.094f), 1.0f);
            m.add(p, n, osg::Vec2(), colour);
        }
    auto quads = m.elements(GL_QUADS);
    for (int i = 0; i < nMajor; ++i)
        for (int j = 0; j < nMinor; ++j) {
            const unsigned short a = i * (nMinor + 1) + j, b = a + (nMinor + 1);
            for (unsigned short k : {a, b, (unsigned short)(b + 1), (unsigned short)(a + 1)}) quads->push_back(k);
        }
    return m.finish();
}

// Cone standing on z = 0; non-indexed DrawArrays GL_TRIANGLES (side and base).
osg::ref_ptr<osg::Geometry> cone(const std::string& name, float r, float h, int slices) {
    Mesh m(name, false);
    auto rim = [&](float a) { return osg::Vec3(r * std::cos(a), r * std::sin(a), 0); };
    auto sideN = [&](float a) { return osg::Vec3(h * std::cos(a), h * std::sin(a), r); };
    for (int i = 0; i < slices; ++i) {
        const float a0 = 2 * kPi * i / slices, a1 = 2 * kPi * (i + 1) / slices, am = 0.5f * (a0 + a1);
        m.add(rim(a0), sideN(a0));
        m.add(rim(a1), sideN(a1));
        m.add(osg::Vec3(0, 0, h), sideN(am));
        m.add(osg::Vec3(0, 0, 0), osg::Vec3(0, 0, -1));
        m.add(rim(a1), osg::Vec3(0, 0, -1));
        m.add(rim(a0), osg::Vec3(0, 0, -1));
    }
    m.drawArrays(GL_TRIANGLES, 0, m.count());
    return m.finish();
}

// Single rectangle (DrawArrays GL_QUADS) in the local XZ plane at y, facing -Y.
osg::ref_ptr<osg::Geometry> mirrorQuad(const std::string& name, float halfW, float z0, float z1, float y) {
    Mesh m(name, false);
    const osg::Vec3 n(0, -1, 0);
    m.add(osg::Vec3(-halfW, y, z0), n);
    m.add(osg::Vec3(halfW, y, z0), n);
    m.add(osg::Vec3(halfW, y, z1), n);
    m.add(osg::Vec3(-halfW, y, z1), n);
    m.drawArrays(GL_QUADS, 0, 4);
    return m.finish();
}

// ---------------------------------------------------------------------------
// State, objects and lights
// ---------------------------------------------------------------------------

osg::ref_ptr<osg::StateSet> material(const osg::Vec3& ambient, const osg::Vec3& diffuse, const osg::Vec3& specular,
                                     float shininess, osg::Material::ColorMode mode = osg::Material::OFF) {
    osg::ref_ptr<osg::Material> mat = new osg::Material;
    mat->setColorMode(mode);
    mat->setAmbient(osg::Material::FRONT_AND_BACK, osg::Vec4(ambient, 1));
    mat->setDiffuse(osg::Material::FRONT_AND_BACK, osg::Vec4(diffuse, 1));
    mat->setSpecular(osg::Material::FRONT_AND_BACK, osg::Vec4(specular, 1));
    mat->setEmission(osg::Material::FRONT_AND_BACK, osg::Vec4(0, 0, 0, 1));
    mat->setShininess(osg::Material::FRONT_AND_BACK, shininess);
    osg::ref_ptr<osg::StateSet> ss = new osg::StateSet;
    ss->setAttributeAndModes(mat.get(), osg::StateAttribute::ON);
    return ss;
}

// Texture on unit 0: REPEAT, trilinear minification, MODULATE with the lit material colour.
osg::ref_ptr<osg::StateSet> textured(osg::ref_ptr<osg::StateSet> ss, osg::Image* image) {
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(image);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::REPEAT);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::REPEAT);
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    ss->setTextureAttributeAndModes(0, tex.get(), osg::StateAttribute::ON);
    ss->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::MODULATE));
    return ss;
}

osg::ref_ptr<osg::Geode> object(const std::string& name, osg::ref_ptr<osg::Geometry> g,
                                osg::ref_ptr<osg::StateSet> ss) {
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->setName(name);
    geode->addDrawable(g.get());
    geode->setStateSet(ss.get());
    return geode;
}

osg::ref_ptr<osg::MatrixTransform> transform(const std::string& name, const osg::Matrix& m,
                                             osg::Node* child = nullptr) {
    osg::ref_ptr<osg::MatrixTransform> xf = new osg::MatrixTransform(m);
    xf->setName(name);
    if (child) xf->addChild(child);
    return xf;
}

osg::Matrix turnZ(float degrees) {
    return osg::Matrix::rotate(osg::DegreesToRadians(degrees), osg::Vec3(0, 0, 1));
}

// A light with diffuse = specular = the given intensity; enabled on the root's StateSet.
osg::ref_ptr<osg::LightSource> light(osg::Group* root, const std::string& name, int num, const osg::Vec4& position,
                                     float intensity, float ambient) {
    osg::ref_ptr<osg::Light> l = new osg::Light(num);
    l->setPosition(position);
    l->setAmbient(osg::Vec4(ambient, ambient, ambient, 1));
    l->setDiffuse(osg::Vec4(intensity, intensity, intensity, 1));
    l->setSpecular(osg::Vec4(intensity, intensity, intensity, 1));
    l->setConstantAttenuation(1);
    l->setLinearAttenuation(0);
    l->setQuadraticAttenuation(0);
    osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
    ls->setName(name);
    ls->setLight(l.get());
    ls->setStateSetModes(*root->getOrCreateStateSet(), osg::StateAttribute::ON);
    return ls;
}

struct Textures {
    osg::ref_ptr<osg::Image> floor, bricks, wood;
};

// ---------------------------------------------------------------------------
// Scene 1: "Mirror light intensity" - one mirror, four lights, textures 512/256/256
// ---------------------------------------------------------------------------

osg::ref_ptr<osg::Node> buildMirrorLights(const Textures& tx) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("MirrorLights");

    // Room corner 5 x 4 x 3 m: one Geode so its bounding sphere is the room's (tight home view).
    osg::ref_ptr<osg::Geode> room = new osg::Geode;
    room->setName("Room");
    auto floor = patch("Floor", osg::Vec3(-2.5f, -2, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 4, 0), 10, 8, 0.5f, true);
    floor->setStateSet(
        textured(material({0.6f, 0.6f, 0.6f}, {0.8f, 0.8f, 0.8f}, {0.15f, 0.15f, 0.15f}, 16), tx.floor.get()));
    auto back = patch("BackWall", osg::Vec3(-2.5f, 2, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 0, 3), 10, 6, 0,
                      false);  // normal -Y, towards the room
    back->setStateSet(material({0.72f, 0.69f, 0.63f}, {0.75f, 0.72f, 0.66f}, {0, 0, 0}, 1));
    auto left = patch("LeftWall", osg::Vec3(-2.5f, 2, 0), osg::Vec3(0, -4, 0), osg::Vec3(0, 0, 3), 8, 6, 0, false);
    left->setStateSet(material({0.52f, 0.58f, 0.66f}, {0.55f, 0.62f, 0.70f}, {0, 0, 0}, 1));
    room->addDrawable(floor.get());
    room->addDrawable(back.get());
    room->addDrawable(left.get());
    root->addChild(room.get());

    // Brick box (256 texture) turned 30 deg, with a brass cone on top (nested transforms).
    auto brickBox = object(
        "BrickBox", box("BrickBox.mesh", osg::Vec3(0, 0, 0.4f), osg::Vec3(0.4f, 0.4f, 0.4f), 8, true),
        textured(material({0.8f, 0.8f, 0.8f}, {0.85f, 0.85f, 0.85f}, {0.05f, 0.05f, 0.05f}, 8), tx.bricks.get()));
    auto brass = object("BrassCone", cone("BrassCone.mesh", 0.22f, 0.5f, 32),
                        material({0.25f, 0.2f, 0.07f}, {0.78f, 0.57f, 0.11f}, {0.99f, 0.94f, 0.81f}, 28));
    auto boxXf = transform("BrickBox.xform", turnZ(30) * osg::Matrix::translate(-1.4f, 0.4f, 0), brickBox.get());
    boxXf->addChild(transform("BrassCone.xform", osg::Matrix::translate(0, 0, 0.8f), brass.get()));
    root->addChild(boxXf.get());

    // Wood cylinder (256 texture).
    auto wood =
        object("WoodCylinder", cylinder("WoodCylinder.mesh", 0.3f, 1.1f, 48, true),
               textured(material({0.85f, 0.85f, 0.85f}, {0.9f, 0.9f, 0.9f}, {0.3f, 0.3f, 0.3f}, 24), tx.wood.get()));
    root->addChild(transform("WoodCylinder.xform", osg::Matrix::translate(-0.2f, 0.5f, 0), wood.get()));

    // Shiny red sphere: white specular, shininess 64 (vertices baked in world space).
    root->addChild(object("ShinySphere", sphere("ShinySphere.mesh", osg::Vec3(0.6f, -0.1f, 0.4f), 0.4f, 48, 24),
                          material({0.6f, 0.08f, 0.08f}, {0.7f, 0.1f, 0.1f}, {1, 1, 1}, 64)));

    // Torus with per-vertex colours driving ambient and diffuse.
    auto torusNode = object("ColorTorus", torus("ColorTorus.mesh", 0.35f, 0.12f, 48, 16),
                            material({1, 1, 1}, {1, 1, 1}, {0.2f, 0.2f, 0.2f}, 16, osg::Material::AMBIENT_AND_DIFFUSE));
    root->addChild(transform("ColorTorus.xform", osg::Matrix::translate(-0.6f, -0.9f, 0.12f), torusNode.get()));

    // The one mirror: a standing panel at the back right, turned to face the front-left.
    auto mirror = object("Mirror", mirrorQuad("Mirror.mesh", 0.65f, 0.25f, 1.95f, -0.01f),
                         material({0.05f, 0.05f, 0.05f}, {0.1f, 0.1f, 0.1f}, {0.5f, 0.5f, 0.5f}, 96));
    mirror->addDescription(kMirror85);
    auto frame = object("MirrorFrame",
                        box("MirrorFrame.mesh", osg::Vec3(0, 0.03f, 1.1f), osg::Vec3(0.75f, 0.03f, 1.1f), 1, false),
                        material({0.3f, 0.18f, 0.1f}, {0.32f, 0.19f, 0.1f}, {0.1f, 0.1f, 0.1f}, 12));
    auto mirrorXf = transform("Mirror.xform", turnZ(-25) * osg::Matrix::translate(1.45f, 1.55f, 0), mirror.get());
    mirrorXf->addChild(frame.get());
    root->addChild(mirrorXf.get());

    // Thin glass-like pane that casts no shadow (stands between light 1 and the sphere).
    auto pane =
        object("GlassPane", box("GlassPane.mesh", osg::Vec3(0, 0, 0.4f), osg::Vec3(0.3f, 0.01f, 0.4f), 1, false),
               material({0.5f, 0.65f, 0.7f}, {0.6f, 0.8f, 0.85f}, {0.8f, 0.8f, 0.8f}, 96));
    pane->addDescription(kNoShadow);
    root->addChild(transform("GlassPane.xform", turnZ(60) * osg::Matrix::translate(1.3f, -0.55f, 0), pane.get()));

    // Light 0: point light without attenuation, in world coordinates.
    root->addChild(light(root.get(), "Light0.point", 0, osg::Vec4(-0.8f, -1.2f, 2.7f, 1), 0.3f, 0.08f).get());

    // Light 1: attenuated point light at world (1.8, -0.8, 1.6), given in a rotated frame.
    const osg::Matrix m1 = turnZ(90) * osg::Matrix::translate(1.0f, -0.5f, 1.2f);
    const osg::Vec3 p1 = osg::Vec3(1.8f, -0.8f, 1.6f) * osg::Matrix::inverse(m1);
    auto l1 = light(root.get(), "Light1.attenuated", 1, osg::Vec4(p1, 1), 0.5f, 0);
    l1->getLight()->setLinearAttenuation(0.1f);
    l1->getLight()->setQuadraticAttenuation(0.02f);
    root->addChild(transform("Light1.xform", m1, l1.get()));

    // Light 2: spot light at world (-0.3, -1.5, 2.5) aimed down at the torus, so the cone's
    // edge crosses the front of the floor; its frame maps local -Z onto the aim direction, so
    // the direction is transformed too.
    const osg::Vec3 p2(-0.3f, -1.5f, 2.5f), target(-0.6f, -0.9f, 0.12f);
    osg::Vec3 aim = target - p2;
    aim.normalize();
    auto l2 = light(root.get(), "Light2.spot", 2, osg::Vec4(0, 0, 0, 1), 0.45f, 0);
    l2->getLight()->setDirection(osg::Vec3(0, 0, -1));
    l2->getLight()->setSpotCutoff(30);
    l2->getLight()->setSpotExponent(10);
    root->addChild(transform("Light2.xform", osg::Matrix::rotate(osg::Vec3(0, 0, -1), aim) * osg::Matrix::translate(p2),
                             l2.get()));

    // Light 3: dim directional light from the front right, above (w = 0).
    root->addChild(light(root.get(), "Light3.directional", 3, osg::Vec4(0.4f, -0.7f, 0.6f, 0), 0.12f, 0).get());
    return root;
}

// ---------------------------------------------------------------------------
// Scene 2: two parallel mirrors facing each other (recursion stress)
// ---------------------------------------------------------------------------
//
// Both mirrors are turned 22 deg about Z, 1.3 m apart. The back one (MirrorA) faces the
// front-left; the front one (MirrorB, shorter) faces it and is shifted to the left, so the home
// view sees MirrorB's painted back on the left and, just right of its end, a band of MirrorA
// in which the corridor between the mirrors repeats (about six reflections deep). Positions
// are given in corridor coordinates: "along" MirrorA (t) and "across" towards MirrorB (n).

osg::ref_ptr<osg::Node> buildTwoMirrors(const Textures& tx) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("TwoMirrors");
    const float gap = 1.3f;
    const osg::Matrix rot = turnZ(-22);
    const osg::Vec3 t = osg::Vec3(1, 0, 0) * rot, n = osg::Vec3(0, -1, 0) * rot;  // along / normal of MirrorA
    const osg::Vec3 origin(0.9f, 1.2f, 0);                                        // a point on MirrorA's surface
    auto corridor = [&](float along, float across) { return origin + t * along + n * across; };

    // Floor and a back wall in one Geode, so the scene's bound (and home eye) sits at mid height.
    osg::ref_ptr<osg::Geode> room = new osg::Geode;
    room->setName("Room");
    auto floor =
        patch("Floor", osg::Vec3(-2.2f, -1.3f, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 3.6f, 0), 10, 8, 0.5f, true);
    floor->setStateSet(
        textured(material({0.6f, 0.6f, 0.6f}, {0.8f, 0.8f, 0.8f}, {0.15f, 0.15f, 0.15f}, 16), tx.floor.get()));
    auto back = patch("BackWall", osg::Vec3(-2.2f, 2.3f, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 0, 2.6f), 10, 5, 0,
                      false);  // normal -Y
    back->setStateSet(material({0.62f, 0.66f, 0.72f}, {0.65f, 0.7f, 0.76f}, {0, 0, 0}, 1));
    room->addDrawable(floor.get());
    room->addDrawable(back.get());
    root->addChild(room.get());

    // Each mirror: a reflective quad (local plane y = 0, facing -Y) on a painted backing panel,
    // spanning [from, to] along t. MirrorB is turned a further 180 deg so it faces MirrorA.
    auto assembly = [&](const std::string& name, float from, float to, float across, bool facingA) {
        const float halfLen = 0.5f * (to - from);
        auto glass = object(name, mirrorQuad(name + ".mesh", halfLen, 0.05f, 2.25f, 0),
                            material({0.05f, 0.05f, 0.05f}, {0.1f, 0.1f, 0.1f}, {0.5f, 0.5f, 0.5f}, 96));
        glass->addDescription(kMirror90);
        auto panel = object(
            name + "Backing",
            box(name + "Backing.mesh", osg::Vec3(0, 0.035f, 1.15f), osg::Vec3(halfLen + 0.05f, 0.03f, 1.15f), 1, false),
            material({0.55f, 0.52f, 0.46f}, {0.62f, 0.58f, 0.5f}, {0.1f, 0.1f, 0.1f}, 12));
        const osg::Matrix place =
            (facingA ? turnZ(180) : osg::Matrix()) * rot * osg::Matrix::translate(corridor(0.5f * (from + to), across));
        auto xf = transform(name + ".xform", place, glass.get());
        xf->addChild(panel.get());
        root->addChild(xf.get());
    };
    assembly("MirrorA", -2.0f, 1.2f, 0, false);
    assembly("MirrorB", -1.9f, 0.4f, gap, true);

    // Coloured objects between the mirrors; the green box is hidden behind MirrorB from the
    // home view and only shows up in the reflections.
    root->addChild(object("RedSphere",
                          sphere("RedSphere.mesh", corridor(0.45f, 0.55f) + osg::Vec3(0, 0, 0.3f), 0.3f, 40, 20),
                          material({0.6f, 0.08f, 0.08f}, {0.75f, 0.1f, 0.1f}, {0.8f, 0.8f, 0.8f}, 48))
                       .get());
    auto greenBox =
        object("GreenBox", box("GreenBox.mesh", osg::Vec3(0, 0, 0.2f), osg::Vec3(0.2f, 0.2f, 0.2f), 2, false),
               material({0.1f, 0.45f, 0.15f}, {0.15f, 0.6f, 0.2f}, {0.1f, 0.1f, 0.1f}, 8));
    root->addChild(
        transform("GreenBox.xform", turnZ(15) * osg::Matrix::translate(corridor(-0.6f, 0.7f)), greenBox.get()));
    auto blueCyl = object("BlueCylinder", cylinder("BlueCylinder.mesh", 0.14f, 0.9f, 32, false),
                          material({0.1f, 0.15f, 0.5f}, {0.15f, 0.25f, 0.75f}, {0.5f, 0.5f, 0.5f}, 32));
    root->addChild(transform("BlueCylinder.xform", osg::Matrix::translate(corridor(0.95f, 0.3f)), blueCyl.get()));

    // Column deeper in the corridor and a wall closing its far end: both are hidden from the
    // home view and fill the depth of the repeated reflections.
    auto column = object("WhiteColumn", cylinder("WhiteColumn.mesh", 0.1f, 1.8f, 24, false),
                         material({0.7f, 0.7f, 0.68f}, {0.85f, 0.85f, 0.82f}, {0.3f, 0.3f, 0.3f}, 24));
    root->addChild(transform("WhiteColumn.xform", osg::Matrix::translate(corridor(-1.25f, 0.6f)), column.get()));
    root->addChild(object("EndWall",
                          patch("EndWall.mesh", corridor(-2.05f, gap + 0.07f), n * -(gap + 0.14f),
                                osg::Vec3(0, 0, 2.3f), 4, 4, 0, false),
                          material({0.7f, 0.55f, 0.2f}, {0.8f, 0.65f, 0.25f}, {0, 0, 0}, 1))
                       .get());

    // Light 0: point light above the corridor; light 1: directional light from the front.
    root->addChild(
        light(root.get(), "Light0.point", 0, osg::Vec4(corridor(0.0f, 0.65f) + osg::Vec3(0, 0, 2.1f), 1), 0.6f, 0.08f)
            .get());
    root->addChild(light(root.get(), "Light1.directional", 1, osg::Vec4(0.2f, -0.8f, 0.55f, 0), 0.45f, 0).get());
    return root;
}

// ---------------------------------------------------------------------------
// Scene library: spot/attenuation study, wrap/TexEnv showcase, glass,
// Cornell box, and (on request) a large mesh for scaling
// ---------------------------------------------------------------------------

// 64x64 RGBA test card for the wrap/TexEnv showcase: red rises with s, green with t (so
// REPEAT and MIRROR look different), a blue 4x4 checker, a dark 2-texel frame (CLAMP vs
// CLAMP_TO_EDGE differ at the frame), alpha 1 inside a centred disc and 0.25 outside (DECAL
// and BLEND differ from REPLACE).
osg::ref_ptr<osg::Image> writeCard(const std::string& outdir) {
    const int size = 64;
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    for (int y = 0; y < size; ++y) {
        unsigned char* row = img->data(0, y);
        for (int x = 0; x < size; ++x) {
            const bool frame = x < 2 || y < 2 || x >= size - 2 || y >= size - 2;
            const bool check = ((x / 16) + (y / 16)) % 2 == 0;
            const float dx = x + 0.5f - size / 2.0f, dy = y + 0.5f - size / 2.0f;
            const bool disc = dx * dx + dy * dy < 0.16f * size * size;
            unsigned char* p = row + 4 * x;
            p[0] = frame ? 20 : static_cast<unsigned char>(40 + 200 * x / (size - 1));
            p[1] = frame ? 20 : static_cast<unsigned char>(40 + 200 * y / (size - 1));
            p[2] = frame ? 20 : (check ? 220 : 60);
            p[3] = disc ? 255 : 64;
        }
    }
    const std::string rel = "images/wrap-card.png";
    const std::string full = osgDB::concatPaths(outdir, rel);
    osgDB::ReaderWriter* rw = pluginFor("png");
    writeAtomically(full, [&](std::ostream& out) { return rw->writeImage(*img, out).success(); });
    osg::ref_ptr<osg::Image> loaded = osgDB::readRefImageFile(full);
    if (!loaded || loaded->s() != size || loaded->t() != size) fail("cannot read back '" + full + "'");
    loaded->setFileName(rel);
    return loaded;
}

// One quad origin + s*U + t*V (normal U x V) with texture coordinates spanning [uv0, uv1].
osg::ref_ptr<osg::Geometry> uvQuad(const std::string& name, const osg::Vec3& origin, const osg::Vec3& U,
                                   const osg::Vec3& V, const osg::Vec2& uv0, const osg::Vec2& uv1) {
    Mesh m(name, true);
    const osg::Vec3 n = U ^ V;
    m.add(origin, n, uv0);
    m.add(origin + U, n, osg::Vec2(uv1.x(), uv0.y()));
    m.add(origin + U + V, n, uv1);
    m.add(origin + V, n, osg::Vec2(uv0.x(), uv1.y()));
    m.drawArrays(GL_QUADS, 0, 4);
    return m.finish();
}

// Upright triangular prism (base on z = 0) around the local origin, flat-shaded faces.
osg::ref_ptr<osg::Geometry> prism(const std::string& name, float side, float h) {
    Mesh m(name, false);
    auto tris = m.elements(GL_TRIANGLES);
    osg::Vec3 c[3];
    for (int i = 0; i < 3; ++i) {
        const float a = 2 * kPi * i / 3 + kPi / 2;
        c[i] = osg::Vec3(std::cos(a), std::sin(a), 0) * (side / std::sqrt(3.0f));
    }
    const osg::Vec3 up(0, 0, h);
    auto tri = [&](const osg::Vec3& a, const osg::Vec3& b, const osg::Vec3& d) {
        const osg::Vec3 n = (b - a) ^ (d - a);
        for (const osg::Vec3& p : {a, b, d}) tris->push_back(m.add(p, n));
    };
    tri(c[0], c[2], c[1]);                 // bottom, facing -Z
    tri(c[0] + up, c[1] + up, c[2] + up);  // top, facing +Z
    for (int i = 0; i < 3; ++i) {
        const osg::Vec3 a = c[i], b = c[(i + 1) % 3];
        tri(a, b, b + up);
        tri(a, b + up, a + up);
    }
    return m.finish();
}

osg::ref_ptr<osg::LightSource> spotLight(osg::Group* root, const std::string& name, int num, const osg::Vec3& pos,
                                         const osg::Vec3& dir, float cutoff, float exponent, float intensity) {
    auto l = light(root, name, num, osg::Vec4(pos, 1), intensity, 0);
    osg::Vec3 d = dir;
    d.normalize();
    l->getLight()->setDirection(d);
    l->getLight()->setSpotCutoff(cutoff);
    l->getLight()->setSpotExponent(exponent);
    return l;
}

void addGlassFlags(osg::Node* node, const char* transmissive) {
    node->addDescription("Photorealism: Material.refractiveIndex 1.5");
    node->addDescription(std::string("Photorealism: Material.transmissiveColor ") + transmissive);
}

osg::ref_ptr<osg::StateSet> glassMaterial() {
    return material({0.02f, 0.02f, 0.02f}, {0.04f, 0.04f, 0.04f}, {0.9f, 0.9f, 0.9f}, 96);
}

// Spot lights and attenuation: four spots straight down on the back half of a grey floor
// (cutoff 15/25/35/45 deg, exponent 0/4/16/48: hard edge to soft falloff) and three
// positional lights low over the front half with constant, linear and quadratic attenuation.
// The whole study is tilted 50 deg about X (back edge up) so the home view, which looks
// horizontally, sees the floor and its pools of light instead of grazing it.
osg::ref_ptr<osg::Node> buildSpotAttenuation() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("SpotAttenuation");
    auto tilt = transform("Tilt", osg::Matrix::rotate(osg::DegreesToRadians(50.0), osg::Vec3(1, 0, 0)));
    root->addChild(tilt.get());
    auto floor = object(
        "Floor", patch("Floor.mesh", osg::Vec3(-4, -2.5f, 0), osg::Vec3(8, 0, 0), osg::Vec3(0, 5, 0), 16, 10, 0, true),
        material({0.5f, 0.5f, 0.5f}, {0.7f, 0.7f, 0.7f}, {0.1f, 0.1f, 0.1f}, 8));
    tilt->addChild(floor.get());
    const float cutoffs[4] = {15, 25, 35, 45}, exponents[4] = {0, 4, 16, 48};
    for (int i = 0; i < 4; ++i) {
        const float x = -3 + 2.0f * i;
        tilt->addChild(spotLight(root.get(), "Spot" + std::to_string(i), i, osg::Vec3(x, 1, 2.4f), osg::Vec3(0, 0, -1),
                                 cutoffs[i], exponents[i], 0.9f)
                           .get());
        tilt->addChild(object("Ball" + std::to_string(i),
                              sphere("Ball" + std::to_string(i) + ".mesh", osg::Vec3(x, 1.2f, 0.15f), 0.15f, 24, 12),
                              material({0.6f, 0.6f, 0.6f}, {0.85f, 0.85f, 0.85f}, {0.4f, 0.4f, 0.4f}, 32))
                           .get());
    }
    // Positional lights 0.5 m above the floor; the attenuation factor is 1 / (kc + kl d + kq d^2).
    const float att[3][3] = {{1, 0, 0}, {0.25f, 1.5f, 0}, {0.25f, 0, 3}};
    const char* names[3] = {"Point.constant", "Point.linear", "Point.quadratic"};
    for (int i = 0; i < 3; ++i) {
        auto l =
            light(root.get(), names[i], 4 + i, osg::Vec4(-2.6f + 2.6f * i, -1.2f, 0.5f, 1), i == 0 ? 0.25f : 0.6f, 0);
        l->getLight()->setConstantAttenuation(att[i][0]);
        l->getLight()->setLinearAttenuation(att[i][1]);
        l->getLight()->setQuadraticAttenuation(att[i][2]);
        tilt->addChild(l.get());
    }
    // A dim fill from the front so the floor is not black outside the pools.
    tilt->addChild(light(root.get(), "Fill.directional", 7, osg::Vec4(0, -0.6f, 0.8f, 0), 0.1f, 0.05f).get());
    return root;
}

// Wrap modes and texture environments: the top row shows uv in [-1, 2] under REPEAT,
// MIRROR, CLAMP, CLAMP_TO_EDGE and CLAMP_TO_BORDER (magenta border); the bottom row the
// same card in [0, 1] on an orange material under MODULATE, DECAL, BLEND (blue TexEnv
// colour), REPLACE and ADD.
osg::ref_ptr<osg::Node> buildWrapTexEnv(osg::Image* card) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("WrapTexEnv");
    osg::ref_ptr<osg::Geode> wall = new osg::Geode;
    wall->setName("Wall");
    auto back =
        patch("BackWall", osg::Vec3(-3.4f, 0.05f, -0.3f), osg::Vec3(6.8f, 0, 0), osg::Vec3(0, 0, 3.1f), 4, 2, 0, false);
    back->setStateSet(material({0.3f, 0.3f, 0.3f}, {0.35f, 0.35f, 0.35f}, {0, 0, 0}, 1));
    wall->addDrawable(back.get());
    root->addChild(wall.get());
    const osg::Texture::WrapMode wraps[5] = {osg::Texture::REPEAT, osg::Texture::MIRROR, osg::Texture::CLAMP,
                                             osg::Texture::CLAMP_TO_EDGE, osg::Texture::CLAMP_TO_BORDER};
    const char* wrapNames[5] = {"Repeat", "Mirror", "Clamp", "ClampToEdge", "ClampToBorder"};
    const osg::TexEnv::Mode envs[5] = {osg::TexEnv::MODULATE, osg::TexEnv::DECAL, osg::TexEnv::BLEND,
                                       osg::TexEnv::REPLACE, osg::TexEnv::ADD};
    const char* envNames[5] = {"Modulate", "Decal", "Blend", "Replace", "Add"};
    for (int row = 0; row < 2; ++row)
        for (int i = 0; i < 5; ++i) {
            const bool wrapRow = row == 0;
            const std::string name = wrapRow ? std::string("Wrap") + wrapNames[i] : std::string("Env") + envNames[i];
            const osg::Vec2 uv0 = wrapRow ? osg::Vec2(-1, -1) : osg::Vec2(0, 0),
                            uv1 = wrapRow ? osg::Vec2(2, 2) : osg::Vec2(1, 1);
            auto quad = uvQuad(name + ".mesh", osg::Vec3(-3.2f + 1.3f * i, 0, wrapRow ? 1.4f : 0),
                               osg::Vec3(1.2f, 0, 0), osg::Vec3(0, 0, 1.2f), uv0, uv1);
            auto ss = wrapRow ? material({0.9f, 0.9f, 0.9f}, {0.95f, 0.95f, 0.95f}, {0, 0, 0}, 1)
                              : material({0.8f, 0.45f, 0.1f}, {0.9f, 0.5f, 0.12f}, {0, 0, 0}, 1);
            osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(card);
            tex->setWrap(osg::Texture::WRAP_S, wrapRow ? wraps[i] : osg::Texture::REPEAT);
            tex->setWrap(osg::Texture::WRAP_T, wrapRow ? wraps[i] : osg::Texture::REPEAT);
            tex->setBorderColor(osg::Vec4(1, 0, 1, 1));
            tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
            tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::NEAREST);
            ss->setTextureAttributeAndModes(0, tex.get(), osg::StateAttribute::ON);
            osg::ref_ptr<osg::TexEnv> env = new osg::TexEnv(wrapRow ? osg::TexEnv::MODULATE : envs[i]);
            env->setColor(osg::Vec4(0.2f, 0.4f, 1.0f, 1));
            ss->setTextureAttribute(0, env.get());
            root->addChild(object(name, quad, ss).get());
        }
    root->addChild(light(root.get(), "Key.directional", 0, osg::Vec4(0.2f, -1, 0.4f, 0), 0.8f, 0.2f).get());
    return root;
}

// Glass: an upright slab, a sphere and a triangular prism (index 1.5) on the tiled floor
// in front of a brick wall, lit by a point light and a directional light.
osg::ref_ptr<osg::Node> buildGlass(const Textures& tx) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("Glass");
    osg::ref_ptr<osg::Geode> room = new osg::Geode;
    room->setName("Room");
    auto floor = patch("Floor", osg::Vec3(-2.5f, -1.5f, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 3, 0), 10, 6, 0.5f, true);
    floor->setStateSet(
        textured(material({0.6f, 0.6f, 0.6f}, {0.8f, 0.8f, 0.8f}, {0.1f, 0.1f, 0.1f}, 16), tx.floor.get()));
    auto back =
        patch("BackWall", osg::Vec3(-2.5f, 1.5f, 0), osg::Vec3(5, 0, 0), osg::Vec3(0, 0, 1.8f), 10, 4, 1.0f, true);
    back->setStateSet(textured(material({0.7f, 0.7f, 0.7f}, {0.8f, 0.8f, 0.8f}, {0, 0, 0}, 1), tx.bricks.get()));
    room->addDrawable(floor.get());
    room->addDrawable(back.get());
    root->addChild(room.get());

    auto slab =
        object("GlassSlab", box("GlassSlab.mesh", osg::Vec3(0, 0, 0.4f), osg::Vec3(0.45f, 0.06f, 0.4f), 1, false),
               glassMaterial());
    addGlassFlags(slab.get(), "0.92 0.96 0.94");
    root->addChild(
        transform("GlassSlab.xform", turnZ(-20) * osg::Matrix::translate(-1.5f, -0.2f, 0), slab.get()).get());
    auto ball =
        object("GlassSphere", sphere("GlassSphere.mesh", osg::Vec3(0, -0.3f, 0.45f), 0.45f, 64, 32), glassMaterial());
    addGlassFlags(ball.get(), "0.95 0.95 0.95");
    root->addChild(ball.get());
    auto pr = object("GlassPrism", prism("GlassPrism.mesh", 0.7f, 0.9f), glassMaterial());
    addGlassFlags(pr.get(), "0.9 0.95 1.0");
    root->addChild(transform("GlassPrism.xform", turnZ(15) * osg::Matrix::translate(1.5f, 0, 0), pr.get()).get());

    root->addChild(light(root.get(), "Light0.point", 0, osg::Vec4(-1, -2.5f, 2.2f, 1), 0.8f, 0.25f).get());
    root->addChild(light(root.get(), "Light1.directional", 1, osg::Vec4(0.5f, -0.8f, 0.5f, 0), 0.55f, 0).get());
    return root;
}

// Cornell-style box (2 m cube open at the front, red left and green right walls), a tall
// mirror block at the back left and a glass ball at the front right, one ceiling light.
osg::ref_ptr<osg::Node> buildCornellBox() {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("CornellBox");
    osg::ref_ptr<osg::Geode> room = new osg::Geode;
    room->setName("Room");
    const osg::Vec3 white(0.73f, 0.73f, 0.7f), red(0.63f, 0.06f, 0.05f), green(0.12f, 0.45f, 0.09f);
    struct Wall {
        const char* name;
        osg::Vec3 origin, U, V, colour;
    };
    const Wall walls[5] = {{"Floor", {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, white},
                           {"Ceiling", {-1, -1, 2}, {0, 2, 0}, {2, 0, 0}, white},
                           {"BackWall", {-1, 1, 0}, {2, 0, 0}, {0, 0, 2}, white},
                           {"LeftWall", {-1, -1, 0}, {0, 2, 0}, {0, 0, 2}, red},
                           {"RightWall", {1, 1, 0}, {0, -2, 0}, {0, 0, 2}, green}};
    for (const Wall& w : walls) {
        auto g = patch(w.name, w.origin, w.U, w.V, 4, 4, 0, false);
        g->setStateSet(material(w.colour * 0.8f, w.colour, {0, 0, 0}, 1));
        room->addDrawable(g.get());
    }
    root->addChild(room.get());
    auto mirror =
        object("MirrorBlock", box("MirrorBlock.mesh", osg::Vec3(0, 0, 0.6f), osg::Vec3(0.3f, 0.3f, 0.6f), 1, false),
               material({0.05f, 0.05f, 0.05f}, {0.1f, 0.1f, 0.1f}, {0.6f, 0.6f, 0.6f}, 96));
    mirror->addDescription(kMirror90);
    root->addChild(
        transform("MirrorBlock.xform", turnZ(20) * osg::Matrix::translate(-0.4f, 0.35f, 0), mirror.get()).get());
    auto ball =
        object("GlassBall", sphere("GlassBall.mesh", osg::Vec3(0.4f, -0.35f, 0.35f), 0.35f, 64, 32), glassMaterial());
    addGlassFlags(ball.get(), "0.96 0.96 0.96");
    root->addChild(ball.get());
    auto l = light(root.get(), "CeilingLight", 0, osg::Vec4(0, 0, 1.9f, 1), 0.9f, 0.12f);
    l->getLight()->setQuadraticAttenuation(0.15f);
    root->addChild(l.get());
    return root;
}

// A rippled height field of n x n cells (2 n^2 triangles) with analytic normals, one
// DrawElementsUInt, for scaling measurements. n = 710 gives 1,008,200 triangles.
osg::ref_ptr<osg::Node> buildLargeMesh(int n) {
    osg::ref_ptr<osg::Geometry> geom = new osg::Geometry;
    geom->setName("Ripples.mesh");
    osg::ref_ptr<osg::Vec3Array> pos = new osg::Vec3Array, nrm = new osg::Vec3Array;
    const float size = 8.0f, amp = 0.15f, k = 2 * kPi / 1.6f;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = size * (float(i) / n - 0.5f), y = size * (float(j) / n - 0.5f);
            const float r = std::sqrt(x * x + y * y) + 1e-6f;
            const float z = amp * std::cos(k * r) * std::exp(-0.15f * r);
            const float dzdr = amp * std::exp(-0.15f * r) * (-k * std::sin(k * r) - 0.15f * std::cos(k * r));
            osg::Vec3 nn(-dzdr * x / r, -dzdr * y / r, 1);
            nn.normalize();
            pos->push_back(osg::Vec3(x, y, z));
            nrm->push_back(nn);
        }
    osg::ref_ptr<osg::DrawElementsUInt> tris = new osg::DrawElementsUInt(GL_TRIANGLES);
    tris->reserve(size_t(6) * n * n);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const unsigned a = j * (n + 1) + i, b = a + 1, d = a + (n + 1), e = d + 1;
            for (unsigned idx : {a, b, e, a, e, d}) tris->push_back(idx);
        }
    geom->setVertexArray(pos.get());
    geom->setNormalArray(nrm.get(), osg::Array::BIND_PER_VERTEX);
    geom->addPrimitiveSet(tris.get());
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("LargeMesh");
    // Tilted 50 deg about X (back edge up), so the horizontal home view sees the ripples.
    auto ripples =
        object("Ripples", geom, material({0.3f, 0.35f, 0.45f}, {0.45f, 0.55f, 0.7f}, {0.5f, 0.5f, 0.5f}, 40));
    root->addChild(
        transform("Tilt", osg::Matrix::rotate(osg::DegreesToRadians(50.0), osg::Vec3(1, 0, 0)), ripples.get()).get());
    root->addChild(light(root.get(), "Sun.directional", 0, osg::Vec4(-0.4f, -0.5f, 0.75f, 0), 0.85f, 0.15f).get());
    return root;
}

// 64x64 RGBA leaf for the alpha test: opaque green inside a pointed ellipse with a darker
// midrib, alpha 0 outside (a cut-out under AlphaFunc GREATER 0.5).
osg::ref_ptr<osg::Image> writeLeaf(const std::string& outdir) {
    const int size = 64;
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->allocateImage(size, size, 1, GL_RGBA, GL_UNSIGNED_BYTE);
    for (int y = 0; y < size; ++y) {
        unsigned char* row = img->data(0, y);
        for (int x = 0; x < size; ++x) {
            const float u = (x + 0.5f) / size * 2 - 1, v = (y + 0.5f) / size * 2 - 1;
            const float halfWidth = 0.55f * (1 - v * v);  // pointed at both ends
            const bool inside = std::fabs(u) < halfWidth;
            const bool rib = std::fabs(u) < 0.04f;
            unsigned char* p = row + 4 * x;
            p[0] = rib ? 90 : 40;
            p[1] = rib ? 140 : static_cast<unsigned char>(150 + 60 * (1 - std::fabs(v)));
            p[2] = 30;
            p[3] = inside ? 255 : 0;
        }
    }
    const std::string rel = "images/leaf.png";
    const std::string full = osgDB::concatPaths(outdir, rel);
    osgDB::ReaderWriter* rw = pluginFor("png");
    writeAtomically(full, [&](std::ostream& out) { return rw->writeImage(*img, out).success(); });
    osg::ref_ptr<osg::Image> loaded = osgDB::readRefImageFile(full);
    if (!loaded || loaded->s() != size || loaded->t() != size) fail("cannot read back '" + full + "'");
    loaded->setFileName(rel);
    return loaded;
}

// GL's per-fragment state (docs/rendering-model.md, "Transparency" to "Fog"): a red figure
// behind a nearly transparent pane, an additive stack and an alpha-blended stack, a cut-out
// leaf (alpha test) casting a leaf-shaped shadow, a box with its front faces culled (its
// inside shows), a flat-shaded ball, all under exponential fog.
osg::ref_ptr<osg::Node> buildFragmentState(osg::Image* leafImage) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("FragmentState");
    // Tilted towards the home camera (which looks along +Y), as SpotAttenuation is.
    auto tilt = transform("Tilt", osg::Matrix::rotate(osg::DegreesToRadians(50.0), osg::Vec3(1, 0, 0)));
    root->addChild(tilt.get());
    auto blended = [](osg::ref_ptr<osg::StateSet> ss, GLenum src, GLenum dst) {
        ss->setAttributeAndModes(new osg::BlendFunc(src, dst), osg::StateAttribute::ON);
        ss->setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
        return ss;
    };
    auto withAlpha = [](osg::ref_ptr<osg::StateSet> ss, float alpha) {
        auto* mat = static_cast<osg::Material*>(ss->getAttribute(osg::StateAttribute::MATERIAL));
        osg::Vec4 d = mat->getDiffuse(osg::Material::FRONT);
        d.a() = alpha;
        mat->setDiffuse(osg::Material::FRONT_AND_BACK, d);
        return ss;
    };
    tilt->addChild(
        object("Floor",
               patch("Floor.mesh", osg::Vec3(-5, -3, 0), osg::Vec3(10, 0, 0), osg::Vec3(0, 7, 0), 10, 7, 0, true),
               material({0.4f, 0.4f, 0.4f}, {0.75f, 0.75f, 0.75f}, {0, 0, 0}, 0))
            .get());
    // The figure and its pane.
    tilt->addChild(object("Figure", sphere("Figure.mesh", osg::Vec3(-3, 1.5f, 0.7f), 0.7f, 32, 16),
                          material({0.6f, 0.1f, 0.1f}, {0.9f, 0.15f, 0.1f}, {0.3f, 0.3f, 0.3f}, 24))
                       .get());
    tilt->addChild(object("Pane",
                          uvQuad("Pane.mesh", osg::Vec3(-4.2f, 0.3f, 0), osg::Vec3(2.4f, 0, 0), osg::Vec3(0, 0, 1.8f),
                                 osg::Vec2(0, 0), osg::Vec2(1, 1)),
                          blended(withAlpha(material({1, 1, 1}, {1, 1, 1}, {0, 0, 0}, 0), 0.08f), GL_SRC_ALPHA,
                                  GL_ONE_MINUS_SRC_ALPHA))
                       .get());
    // Additive (ONE, ONE) and alpha-blended stacks of three upright quads.
    const osg::Vec3 tints[3] = {{0.5f, 0.1f, 0.1f}, {0.1f, 0.5f, 0.1f}, {0.1f, 0.1f, 0.5f}};
    for (int i = 0; i < 3; ++i) {
        const std::string n = std::to_string(i);
        tilt->addChild(object("Additive" + n,
                              uvQuad("Additive" + n + ".mesh", osg::Vec3(-1.2f + 0.3f * i, -1.0f + 0.4f * i, 0.2f),
                                     osg::Vec3(1, 0, 0), osg::Vec3(0, 0, 1.2f), osg::Vec2(0, 0), osg::Vec2(1, 1)),
                              blended(material(tints[i], tints[i], {0, 0, 0}, 0), GL_ONE, GL_ONE))
                           .get());
        tilt->addChild(object("Alpha" + n,
                              uvQuad("Alpha" + n + ".mesh", osg::Vec3(1.0f + 0.3f * i, -1.0f + 0.4f * i, 0.2f),
                                     osg::Vec3(1, 0, 0), osg::Vec3(0, 0, 1.2f), osg::Vec2(0, 0), osg::Vec2(1, 1)),
                              blended(withAlpha(material(tints[i] * 1.6f, tints[i] * 1.6f, {0, 0, 0}, 0), 0.5f),
                                      GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA))
                           .get());
    }
    // The cut-out leaf, tilted over the floor so its shadow falls beside it.
    osg::ref_ptr<osg::StateSet> leafState = textured(material({0.5f, 0.5f, 0.5f}, {1, 1, 1}, {0, 0, 0}, 0), leafImage);
    leafState->setAttributeAndModes(new osg::AlphaFunc(osg::AlphaFunc::GREATER, 0.5f), osg::StateAttribute::ON);
    leafState->setMode(GL_CULL_FACE, osg::StateAttribute::OFF);
    tilt->addChild(object("Leaf",
                          uvQuad("Leaf.mesh", osg::Vec3(2.6f, 1.2f, 1.2f), osg::Vec3(1.6f, 0, 0),
                                 osg::Vec3(0, 1.2f, 0.9f), osg::Vec2(0, 0), osg::Vec2(1, 1)),
                          leafState)
                       .get());
    // A box whose front faces are culled: the camera sees its inside.
    osg::ref_ptr<osg::StateSet> boxState = material({0.2f, 0.3f, 0.6f}, {0.3f, 0.45f, 0.9f}, {0, 0, 0}, 0);
    boxState->setAttributeAndModes(new osg::CullFace(osg::CullFace::FRONT), osg::StateAttribute::ON);
    auto* twoSided = new osg::LightModel;
    twoSided->setTwoSided(true);
    twoSided->setAmbientIntensity(osg::Vec4(0.1f, 0.1f, 0.1f, 1));
    boxState->setAttribute(twoSided);
    tilt->addChild(object("CulledBox",
                          box("CulledBox.mesh", osg::Vec3(-0.5f, 2.2f, 0.6f), osg::Vec3(0.6f, 0.6f, 0.6f), 1, false),
                          boxState)
                       .get());
    // A flat-shaded ball: each facet the colour and normal of its provoking vertex.
    osg::ref_ptr<osg::StateSet> flatState = material({0.5f, 0.45f, 0.1f}, {0.9f, 0.8f, 0.2f}, {0, 0, 0}, 0);
    flatState->setAttribute(new osg::ShadeModel(osg::ShadeModel::FLAT));
    tilt->addChild(
        object("FlatBall", sphere("FlatBall.mesh", osg::Vec3(1.5f, 2.4f, 0.6f), 0.6f, 12, 8), flatState).get());
    // Exponential fog over the whole scene. (Not LINEAR: OSG 3.6's .osgt writer skips a Mode
    // equal to its serializer's default, LINEAR, and the reader then keeps osg::Fog's own
    // default, EXP, so a LINEAR fog does not survive the file.)
    osg::ref_ptr<osg::Fog> fog = new osg::Fog;
    fog->setMode(osg::Fog::EXP);
    fog->setDensity(0.02f);
    fog->setColor(osg::Vec4(0.55f, 0.6f, 0.7f, 1));
    root->getOrCreateStateSet()->setAttributeAndModes(fog.get(), osg::StateAttribute::ON);
    tilt->addChild(light(root.get(), "Sun", 1, osg::Vec4(0.4f, -0.5f, 1.0f, 0), 0.8f, 0.1f).get());
    return root;
}

void writeBinaryScene(const std::string& path, osg::Node* scene) {
    osgDB::ReaderWriter* rw = pluginFor("osgb");
    osg::ref_ptr<osgDB::Options> opt = new osgDB::Options;
    opt->setPluginStringData("fileType", "Binary");
    writeAtomically(path, [&](std::ostream& out) { return rw->writeNode(*scene, out, opt.get()).success(); });
}

// ---------------------------------------------------------------------------
// --check: summary and sanity checks of a written scene
// ---------------------------------------------------------------------------

struct TriangleCheck {
    const osg::Vec3Array* v = nullptr;
    const osg::Vec3Array* n = nullptr;
    unsigned count = 0, flipped = 0, degenerate = 0;
    void operator()(unsigned a, unsigned b, unsigned c) {
        ++count;
        const osg::Vec3 face = ((*v)[b] - (*v)[a]) ^ ((*v)[c] - (*v)[a]);
        if (face.length() < 1e-9f) {
            ++degenerate;
            return;
        }
        if (n && face * ((*n)[a] + (*n)[b] + (*n)[c]) <= 0) ++flipped;
    }
};

class CheckVisitor : public osg::NodeVisitor {
public:
    CheckVisitor() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
    unsigned triangles = 0, problems = 0;
    std::vector<std::string> descriptions;

    void apply(osg::Node& node) override {
        std::string indent(2 * (getNodePath().size() - 1), ' ');
        std::cout << indent << node.className() << " \"" << node.getName() << "\"";
        if (auto* geom = node.asGeometry()) summarizeGeometry(*geom);
        if (auto* ls = dynamic_cast<osg::LightSource*>(&node)) summarizeLight(*ls);
        std::cout << "\n";
        if (const osg::StateSet* ss = node.getStateSet()) summarizeState(indent, *ss);
        for (const std::string& d : node.getDescriptions()) {
            std::cout << indent << "  description: " << d << "\n";
            descriptions.push_back(d);
        }
        traverse(node);
    }

private:
    void summarizeGeometry(osg::Geometry& geom) {
        osg::TriangleIndexFunctor<TriangleCheck> tri;
        tri.v = dynamic_cast<const osg::Vec3Array*>(geom.getVertexArray());
        tri.n = dynamic_cast<const osg::Vec3Array*>(geom.getNormalArray());
        if (!tri.v) {
            std::cout << " (no Vec3 vertex array!)";
            ++problems;
            return;
        }
        geom.accept(tri);
        unsigned badLength = 0;
        if (tri.n)
            for (const osg::Vec3& nn : *tri.n) badLength += std::fabs(nn.length() - 1.0f) > 1e-3f;
        std::cout << " tris=" << tri.count << " verts=" << tri.v->size() << " prims=";
        for (unsigned i = 0; i < geom.getNumPrimitiveSets(); ++i) {
            const osg::PrimitiveSet* p = geom.getPrimitiveSet(i);
            static const char* modes[] = {"POINTS",    "LINES",          "LINE_LOOP",    "LINE_STRIP",
                                          "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN", "QUADS"};
            std::cout << (i ? "," : "") << (p->getMode() < 8 ? modes[p->getMode()] : "?")
                      << (p->getType() == osg::PrimitiveSet::DrawArraysPrimitiveType ? "(arrays)" : "(elements)");
            if (i >= 2 && geom.getNumPrimitiveSets() > 4) {
                std::cout << ",... x" << geom.getNumPrimitiveSets();
                break;
            }
        }
        std::cout << (geom.getTexCoordArray(0) ? " uv0" : "") << (geom.getColorArray() ? " colours" : "");
        if (!tri.n || geom.getNormalArray()->getBinding() != osg::Array::BIND_PER_VERTEX) {
            std::cout << " NO-PER-VERTEX-NORMALS";
            ++problems;
        }
        if (tri.flipped || tri.degenerate || badLength) {
            std::cout << " PROBLEM flipped=" << tri.flipped << " degenerate=" << tri.degenerate
                      << " non-unit-normals=" << badLength;
            ++problems;
        }
        triangles += tri.count;
    }
    void summarizeLight(osg::LightSource& ls) {
        const osg::Light* l = ls.getLight();
        if (!l) return;
        const osg::Matrix toWorld = osg::computeLocalToWorld(getNodePath());
        const osg::Vec4 p = l->getPosition() * toWorld;
        std::cout << "\n    light " << l->getLightNum() << " world position (" << p.x() << ", " << p.y() << ", "
                  << p.z() << ", " << p.w() << ")"
                  << " diffuse " << l->getDiffuse().r() << " ambient " << l->getAmbient().r() << " attenuation "
                  << l->getConstantAttenuation() << "/" << l->getLinearAttenuation() << "/"
                  << l->getQuadraticAttenuation();
        if (l->getSpotCutoff() < 180.0f) {
            osg::Vec3 d = osg::Matrix::transform3x3(l->getDirection(), toWorld);
            d.normalize();
            std::cout << " spot cutoff " << l->getSpotCutoff() << " exponent " << l->getSpotExponent()
                      << " world direction (" << d.x() << ", " << d.y() << ", " << d.z() << ")";
        }
    }
    static void summarizeState(const std::string& indent, const osg::StateSet& ss) {
        if (auto* m = dynamic_cast<const osg::Material*>(ss.getAttribute(osg::StateAttribute::MATERIAL))) {
            const osg::Vec4 d = m->getDiffuse(osg::Material::FRONT), s = m->getSpecular(osg::Material::FRONT);
            std::cout << indent << "  material diffuse (" << d.r() << " " << d.g() << " " << d.b() << ") specular ("
                      << s.r() << " " << s.g() << " " << s.b() << ") shininess "
                      << m->getShininess(osg::Material::FRONT) << " colorMode " << m->getColorMode() << "\n";
        }
        if (auto* t = dynamic_cast<const osg::Texture2D*>(ss.getTextureAttribute(0, osg::StateAttribute::TEXTURE))) {
            const osg::Image* img = t->getImage();
            std::cout << indent << "  texture0 " << (img ? img->getFileName() : "<no image>") << " "
                      << (img ? img->s() : 0) << "x" << (img ? img->t() : 0)
                      << (img && img->data() ? "" : " NOT LOADED") << "\n";
        }
    }
};

int runCheck(const std::string& file) {
    osg::ref_ptr<osg::Node> node = osgDB::readRefNodeFile(file);
    if (!node) fail("cannot read '" + file + "'");
    CheckVisitor cv;
    node->accept(cv);
    const osg::BoundingSphere& bs = node->getBound();
    const osg::Vec3 eye = bs.center() - osg::Vec3(0, bs.radius() / std::sin(osg::DegreesToRadians(15.0)), 0);
    std::cout << "triangles: " << cv.triangles << "\nbound: centre (" << bs.center().x() << ", " << bs.center().y()
              << ", " << bs.center().z() << ") radius " << bs.radius() << "\nhome eye: (" << eye.x() << ", " << eye.y()
              << ", " << eye.z() << ") looking +Y\n";
    if (cv.problems) std::cout << cv.problems << " geometry problem(s) found\n";
    return cv.problems ? 1 : 0;
}

// Re-reads a written scene and checks that every description and texture survived.
// ---------------------------------------------------------------------------
// Texture units: texgen, cube maps, several units, combiners
// ---------------------------------------------------------------------------

// A sphere map of a studio (GL's SPHERE_MAP layout: the disc is a mirrored ball seen along -Z):
// texel (s, t) on the disc has normal n = (x, y, sqrt(1 - x^2 - y^2)), x = 2s - 1, y = 2t - 1, and
// reflects the view (0, 0, -1) into r = (2xz, 2yz, 2z^2 - 1). Sky above (r.y > 0), floor below,
// two soft boxes.
Rgb studioTexel(int px, int py) {
    const float x = (px + 0.5f) / 128 * 2 - 1, y = (py + 0.5f) / 128 * 2 - 1;
    const float d2 = x * x + y * y;
    if (d2 > 1) return {0.05f, 0.05f, 0.05f};
    const float z = std::sqrt(1 - d2);
    const float rx = 2 * x * z, ry = 2 * y * z, rz = 2 * z * z - 1;
    Rgb c = ry > 0 ? mix({0.75f, 0.8f, 0.9f}, {0.25f, 0.4f, 0.8f}, ry)
                   : mix({0.45f, 0.35f, 0.25f}, {0.15f, 0.1f, 0.05f}, -ry);
    const float box = std::exp(-((rx - 0.6f) * (rx - 0.6f) + (ry - 0.5f) * (ry - 0.5f)) * 30.f) +
                      std::exp(-((rx + 0.5f) * (rx + 0.5f) + (rz - 0.3f) * (rz - 0.3f)) * 50.f);
    return mix(c, {1, 1, 1}, std::min(1.f, box));
}

// Cube-map face f (+X -X +Y -Y +Z -Z): its own hue with a grid every 8 texels, so seams show.
std::function<Rgb(int, int)> cubeFaceTexel(int f) {
    static const Rgb hues[6] = {{0.9f, 0.3f, 0.3f},  {0.3f, 0.8f, 0.8f},    {0.4f, 0.85f, 0.35f},
                                {0.8f, 0.35f, 0.8f}, {0.35f, 0.45f, 0.95f}, {0.9f, 0.85f, 0.3f}};
    return [f](int x, int y) {
        const bool line = x % 8 == 0 || y % 8 == 0;
        return line ? scale(hues[f], 0.35f) : mix(hues[f], {1, 1, 1}, 0.25f * y / 63.f);
    };
}

// A normal map of round bumps: height h = 0.5 sin(2 pi x / 32) sin(2 pi y / 32) texels * 6,
// n = normalize(-dh/dx, -dh/dy, 1), stored as 0.5 n + 0.5.
Rgb bumpTexel(int x, int y) {
    const float k = 2 * kPi / 32, a = 3.f;
    const float dx = a * k * std::cos(k * x) * std::sin(k * y), dy = a * k * std::sin(k * x) * std::cos(k * y);
    const float len = std::sqrt(dx * dx + dy * dy + 1);
    return {0.5f - 0.5f * dx / len, 0.5f - 0.5f * dy / len, 0.5f + 0.5f / len};
}

// A light map: bright in the middle, dark towards the edges.
Rgb lightmapTexel(int x, int y) {
    const float u = (x + 0.5f) / 64 - 0.5f, v = (y + 0.5f) / 64 - 0.5f;
    const float l = std::max(0.25f, 1.f - 2.2f * (u * u + v * v));
    return {l, l * 0.95f, l * 0.85f};
}

osg::ref_ptr<osg::Texture2D> texture2D(osg::Image* img, osg::Texture::WrapMode wrap) {
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img);
    tex->setWrap(osg::Texture::WRAP_S, wrap);
    tex->setWrap(osg::Texture::WRAP_T, wrap);
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    return tex;
}

// Texture units: a sphere-mapped chrome torus, a cube-mapped (REFLECTION_MAP) sphere, a floor
// with a light map on unit 1, and a DOT3-bump-lit wooden panel (unit 0 normal map, unit 1
// TexEnvCombine DOT3_RGB with the light direction as constant colour, unit 2 the wood MODULATE),
// in front of a mirror that shows the torus and the sphere from behind.
osg::ref_ptr<osg::Node> buildTextureUnits(const std::string& outdir, const Textures& tx) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    root->setName("TextureUnits");
    osg::ref_ptr<osg::Image> studio = writeTexture(outdir, "studio-spheremap", 128, studioTexel);
    osg::ref_ptr<osg::Image> bumps = writeTexture(outdir, "bumps-normal", 64, bumpTexel);
    osg::ref_ptr<osg::Image> lightmap = writeTexture(outdir, "floor-lightmap", 64, lightmapTexel);
    static const char* faceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};

    // Floor: tiles on unit 0 (4 repeats), the light map on unit 1 over the whole floor.
    auto floor = uvQuad("Floor.mesh", osg::Vec3(-3, -2, 0), osg::Vec3(6, 0, 0), osg::Vec3(0, 5, 0), osg::Vec2(0, 0),
                        osg::Vec2(4, 4));
    {
        auto* uv0 = static_cast<osg::Vec2Array*>(floor->getTexCoordArray(0));
        osg::ref_ptr<osg::Vec2Array> uv1 = new osg::Vec2Array;
        for (const osg::Vec2& t : *uv0) uv1->push_back(t * 0.25f);
        floor->setTexCoordArray(1, uv1.get(), osg::Array::BIND_PER_VERTEX);
    }
    auto floorSs = textured(material({0.8f, 0.8f, 0.8f}, {0.85f, 0.85f, 0.85f}, {0, 0, 0}, 1), tx.floor.get());
    floorSs->setTextureAttributeAndModes(1, texture2D(lightmap.get(), osg::Texture::CLAMP_TO_EDGE).get());
    floorSs->setTextureAttribute(1, new osg::TexEnv(osg::TexEnv::MODULATE));
    root->addChild(object("Floor", floor, floorSs).get());

    // Chrome torus: the studio sphere map, SPHERE_MAP texgen, MODULATE with a white material.
    auto chromeSs = material({0.3f, 0.3f, 0.3f}, {1, 1, 1}, {0.6f, 0.6f, 0.6f}, 60);
    chromeSs->setTextureAttributeAndModes(0, texture2D(studio.get(), osg::Texture::CLAMP_TO_EDGE).get());
    osg::ref_ptr<osg::TexGen> sphereGen = new osg::TexGen;
    sphereGen->setMode(osg::TexGen::SPHERE_MAP);
    chromeSs->setTextureAttributeAndModes(0, sphereGen.get());
    chromeSs->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::MODULATE));
    root->addChild(
        transform("ChromeTorus.xf",
                  osg::Matrix::rotate(kPi / 2.6f, osg::Vec3(1, 0, 0)) * osg::Matrix::translate(-1.5f, 0.5f, 1.0f),
                  object("ChromeTorus", torus("ChromeTorus.mesh", 0.6f, 0.22f, 48, 24), chromeSs).get())
            .get());

    // Cube-mapped sphere: REFLECTION_MAP texgen, six gridded faces, REPLACE.
    osg::ref_ptr<osg::TextureCubeMap> cube = new osg::TextureCubeMap;
    for (unsigned f = 0; f < 6; ++f)
        cube->setImage(f, writeTexture(outdir, std::string("cube-") + faceNames[f], 64, cubeFaceTexel(int(f))).get());
    cube->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    cube->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    cube->setWrap(osg::Texture::WRAP_R, osg::Texture::CLAMP_TO_EDGE);
    cube->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    cube->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    auto cubeSs = material({0.2f, 0.2f, 0.2f}, {0.8f, 0.8f, 0.8f}, {0, 0, 0}, 1);
    cubeSs->setTextureAttributeAndModes(0, cube.get());
    osg::ref_ptr<osg::TexGen> reflGen = new osg::TexGen;
    reflGen->setMode(osg::TexGen::REFLECTION_MAP);
    cubeSs->setTextureAttributeAndModes(0, reflGen.get());
    cubeSs->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    root->addChild(
        object("CubeSphere", sphere("CubeSphere.mesh", osg::Vec3(0.4f, 0.6f, 0.8f), 0.7f, 48, 24), cubeSs).get());

    // Bump-lit wood: DOT3 of the normal map with the light (0.3, 0.5, 0.81) in texture space.
    auto panel = uvQuad("BumpPanel.mesh", osg::Vec3(1.5f, -0.2f, 0.2f), osg::Vec3(1.4f, 0, 0), osg::Vec3(0, 0, 1.4f),
                        osg::Vec2(0, 0), osg::Vec2(2, 2));
    panel->setTexCoordArray(1, panel->getTexCoordArray(0), osg::Array::BIND_PER_VERTEX);
    panel->setTexCoordArray(2, panel->getTexCoordArray(0), osg::Array::BIND_PER_VERTEX);
    auto panelSs = material({0.3f, 0.3f, 0.3f}, {0.9f, 0.9f, 0.9f}, {0, 0, 0}, 1);
    panelSs->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    panelSs->setTextureAttributeAndModes(0, texture2D(bumps.get(), osg::Texture::REPEAT).get());
    panelSs->setTextureAttribute(0, new osg::TexEnv(osg::TexEnv::REPLACE));
    panelSs->setTextureAttributeAndModes(1, texture2D(bumps.get(), osg::Texture::REPEAT).get());
    osg::ref_ptr<osg::TexEnvCombine> dot3 = new osg::TexEnvCombine;
    dot3->setCombine_RGB(osg::TexEnvCombine::DOT3_RGB);
    dot3->setSource0_RGB(osg::TexEnvCombine::PREVIOUS);
    dot3->setSource1_RGB(osg::TexEnvCombine::CONSTANT);
    dot3->setConstantColorAsLightDirection(osg::Vec3(0.3f, 0.5f, 0.81f));
    panelSs->setTextureAttribute(1, dot3.get());
    panelSs->setTextureAttributeAndModes(2, texture2D(tx.wood.get(), osg::Texture::REPEAT).get());
    panelSs->setTextureAttribute(2, new osg::TexEnv(osg::TexEnv::MODULATE));
    root->addChild(object("BumpPanel", panel, panelSs).get());

    // The mirror behind them.
    auto mirror = object("Mirror", mirrorQuad("Mirror.mesh", 2.8f, 0.05f, 2.4f, 2.6f),
                         material({0.05f, 0.05f, 0.05f}, {0.1f, 0.1f, 0.1f}, {0, 0, 0}, 1));
    mirror->addDescription(kMirror85);
    root->addChild(mirror.get());
    root->addChild(light(root.get(), "Key.point", 0, osg::Vec4(-2, -3, 4, 1), 0.9f, 0.2f).get());
    return root;
}

void verifyWritten(const std::string& file, unsigned expectedDescriptions) {
    osg::ref_ptr<osg::Node> node = osgDB::readRefNodeFile(file);
    if (!node) fail("cannot read back '" + file + "'");
    struct Verify : osg::NodeVisitor {
        Verify() : osg::NodeVisitor(TRAVERSE_ALL_CHILDREN) {}
        unsigned descriptions = 0, missingImages = 0;
        void apply(osg::Node& n) override {
            for (const std::string& d : n.getDescriptions()) descriptions += d.rfind("Photorealism: ", 0) == 0;
            if (const osg::StateSet* ss = n.getStateSet())
                if (auto* t =
                        dynamic_cast<const osg::Texture2D*>(ss->getTextureAttribute(0, osg::StateAttribute::TEXTURE)))
                    missingImages += !(t->getImage() && t->getImage()->data());
            traverse(n);
        }
    } v;
    node->accept(v);
    if (v.descriptions != expectedDescriptions)
        fail("'" + file + "' has " + std::to_string(v.descriptions) + " descriptions after reading back, expected " +
             std::to_string(expectedDescriptions));
    if (v.missingImages)
        fail("'" + file + "' references " + std::to_string(v.missingImages) + " texture image(s) that do not load");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 3 && std::string(argv[1]) == "--check") return runCheck(argv[2]);
    const bool large = argc == 3 && std::string(argv[2]) == "--large";
    if ((argc != 2 && !large) || argv[1][0] == '-') {
        std::cerr << "usage: " << argv[0] << " OUTDIR [--large]\n       " << argv[0] << " --check FILE.osgt\n";
        return 2;
    }
    const std::string outdir = argv[1];
    const std::string imagedir = osgDB::concatPaths(outdir, "images");
    if (!osgDB::makeDirectory(imagedir) || osgDB::fileType(imagedir) != osgDB::DIRECTORY)
        fail("cannot create directory '" + imagedir + "'");

    Textures tx;
    tx.floor = writeTexture(outdir, "floor-tiles", 512, floorTexel);
    tx.bricks = writeTexture(outdir, "bricks", 256, brickTexel);
    tx.wood = writeTexture(outdir, "wood", 256, woodTexel);
    osg::ref_ptr<osg::Image> card = writeCard(outdir);
    osg::ref_ptr<osg::Image> leaf = writeLeaf(outdir);

    struct Output {
        std::string file;
        osg::ref_ptr<osg::Node> scene;
        unsigned descriptions;
    };
    const std::vector<Output> outputs = {{"mirror-lights.osgt", buildMirrorLights(tx), 2},
                                         {"two-mirrors.osgt", buildTwoMirrors(tx), 2},
                                         {"spot-attenuation.osgt", buildSpotAttenuation(), 0},
                                         {"wrap-texenv.osgt", buildWrapTexEnv(card.get()), 0},
                                         {"glass.osgt", buildGlass(tx), 6},
                                         {"cornell-box.osgt", buildCornellBox(), 3},
                                         {"texture-units.osgt", buildTextureUnits(outdir, tx), 1},
                                         {"fragment-state.osgt", buildFragmentState(leaf.get()), 0}};
    for (const Output& o : outputs) {
        const std::string path = osgDB::concatPaths(outdir, o.file);
        writeScene(path, o.scene.get());
        verifyWritten(path, o.descriptions);
        std::cout << "wrote " << path << "\n";
    }
    if (large) {
        const std::string path = osgDB::concatPaths(outdir, "large-mesh.osgb");
        writeBinaryScene(path, buildLargeMesh(710).get());
        verifyWritten(path, 0);
        std::cout << "wrote " << path << "\n";
    }
    std::cout << "and 13 textures in " << imagedir << "\n";
    return 0;
}
