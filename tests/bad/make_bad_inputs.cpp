// make_bad_inputs.cpp - writes the catalogue of bad inputs the hardening tests feed Specula.
//
//   specula_make_bad_inputs OUTDIR
//
// Deterministic (a fixed-seed xorshift, no clocks): two runs give the same bytes. The
// catalogue (tests/bad/README.md lists it) holds
//   formats/good.{osgt,osgb,ive,obj,iv,3ds}  a small lit, textured scene in every format,
//   formats/*-truncated-*.EXT, *-corrupt-NN.EXT  truncations and byte corruptions of those,
//   scenes/*.osgt|.osgb    hand-made graphs: no geometry, no lights, NaN/Inf/huge
//                          coordinates, indices past the vertex array, arrays of
//                          mismatched length, huge arrays, missing/corrupt/huge textures,
//   misc/*                 empty files, wrong extensions, no extension,
//   presets/*.json         presets with bad syntax, types, ranges and keys.
// Nothing here is large on disk: the "huge" inputs claim their size in headers and counts.
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <limits>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Image>
#include <osg/LightSource>
#include <osg/Material>
#include <osg/Texture2D>
#include <osgDB/ReadFile>
#include <osgDB/Registry>
#include <osgDB/WriteFile>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& msg) {
    std::cerr << "specula_make_bad_inputs: error: " << msg << std::endl;
    std::exit(1);
}

std::string g_out;

std::string outPath(const std::string& rel) {
    fs::path p = fs::path(g_out) / rel;
    fs::create_directories(p.parent_path());
    return p.string();
}

void writeBytes(const std::string& rel, const std::string& bytes) {
    std::ofstream f(outPath(rel), std::ios::binary);
    f << bytes;
    if (!f) fail("cannot write " + rel);
}

std::string readBytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Writes with OSG's writer for the extension; images by reference (their file
/// name), never inline or written out, unless `options` says otherwise.
void writeNode(osg::Node& node, const std::string& rel, const std::string& options = "WriteImageHint=UseExternal") {
    osg::ref_ptr<osgDB::Options> o = options.empty() ? nullptr : new osgDB::Options(options);
    if (!osgDB::writeNodeFile(node, outPath(rel), o.get())) fail("OSG could not write " + rel);
}

struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ull + 1) {}
    uint64_t next() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        return s;
    }
    size_t below(size_t n) { return n ? size_t(next() % n) : 0; }
};

// ---- PNG by hand (so sizes and damage are exact) ----------------------------

void put32(std::string& s, uint32_t v) {
    for (int i = 3; i >= 0; --i) s.push_back(char((v >> (8 * i)) & 0xff));
}

std::string pngChunk(const char* type, const std::string& data) {
    std::string c;
    put32(c, uint32_t(data.size()));
    std::string body = std::string(type, 4) + data;
    c += body;
    put32(c, uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
    return c;
}

/// A PNG of w x h RGB8; `rows` rows of real (zero) data, then the stream just ends.
std::string makePng(uint32_t w, uint32_t h, uint32_t rows) {
    std::string s = "\x89PNG\r\n\x1a\n";
    std::string ihdr;
    put32(ihdr, w);
    put32(ihdr, h);
    ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, no interlace
    s += pngChunk("IHDR", ihdr);
    std::string raw(size_t(rows) * (size_t(w) * 3 + 1), '\0');
    for (uint32_t y = 0; y < rows; ++y)
        for (uint32_t x = 0; x < w; ++x)
            raw[size_t(y) * (size_t(w) * 3 + 1) + 1 + 3 * x] = char((x * 37 + y * 11) & 0xff);
    uLongf n = compressBound(uLong(raw.size()));
    std::string z(n, '\0');
    compress2(reinterpret_cast<Bytef*>(&z[0]), &n, reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()), 9);
    z.resize(n);
    s += pngChunk("IDAT", z);
    if (rows == h) s += pngChunk("IEND", "");
    return s;
}

// ---- scene pieces -------------------------------------------------------------

osg::ref_ptr<osg::Vec3Array> vec3s(std::initializer_list<osg::Vec3> v) {
    osg::ref_ptr<osg::Vec3Array> a = new osg::Vec3Array;
    for (const auto& x : v) a->push_back(x);
    return a;
}
osg::ref_ptr<osg::Vec2Array> vec2s(std::initializer_list<osg::Vec2> v) {
    osg::ref_ptr<osg::Vec2Array> a = new osg::Vec2Array;
    for (const auto& x : v) a->push_back(x);
    return a;
}

osg::ref_ptr<osg::Geometry> quad(const osg::Vec3& a, const osg::Vec3& b, const osg::Vec3& c, const osg::Vec3& d) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(vec3s({a, b, c, d}).get());
    g->setNormalArray(vec3s({osg::Vec3(0, 0, 1)}).get(), osg::Array::BIND_OVERALL);
    g->setTexCoordArray(0, vec2s({{0, 0}, {1, 0}, {1, 1}, {0, 1}}).get(), osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
    return g;
}

osg::ref_ptr<osg::Geometry> floorQuad(float s = 1) {
    return quad({-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0});
}

osg::ref_ptr<osg::LightSource> light() {
    osg::ref_ptr<osg::LightSource> ls = new osg::LightSource;
    ls->getLight()->setLightNum(0);
    ls->getLight()->setPosition({0, -1, 2, 1});
    ls->getLight()->setDiffuse({1, 1, 1, 1});
    return ls;
}

/// A root with a light (enabled), a material, and the given drawables in one Geode.
osg::ref_ptr<osg::Group> litScene(const std::vector<osg::ref_ptr<osg::Geometry>>& geoms, bool withLight = true) {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osg::Geode> geode = new osg::Geode;
    geode->setName("geode");
    for (auto& g : geoms) geode->addDrawable(g.get());
    osg::ref_ptr<osg::Material> m = new osg::Material;
    m->setDiffuse(osg::Material::FRONT_AND_BACK, {0.8f, 0.7f, 0.6f, 1});
    geode->getOrCreateStateSet()->setAttributeAndModes(m.get());
    root->addChild(geode.get());
    if (withLight) {
        osg::ref_ptr<osg::LightSource> ls = light();
        ls->setStateSetModes(*root->getOrCreateStateSet(), osg::StateAttribute::ON);
        root->addChild(ls.get());
    }
    return root;
}

osg::ref_ptr<osg::Group> texturedScene(const std::string& imageFile) {
    osg::ref_ptr<osg::Group> root = litScene({floorQuad()});
    osg::ref_ptr<osg::Image> img = new osg::Image;
    img->setFileName(imageFile);  // written as an external reference
    img->allocateImage(2, 2, 1, GL_RGB, GL_UNSIGNED_BYTE);
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(img.get());
    root->getChild(0)->getOrCreateStateSet()->setTextureAttributeAndModes(0, tex.get());
    return root;
}

// ---- the catalogue ------------------------------------------------------------

void formats() {
    // The good scene: textured, lit, two drawables.
    writeBytes("formats/checker.png", makePng(8, 8, 8));
    osg::ref_ptr<osg::Group> root = texturedScene("checker.png");
    root->getChild(0)->asGeode()->addDrawable(quad({-1, 1, 0}, {1, 1, 0}, {1, 1, 1}, {-1, 1, 1}).get());
    for (const char* ext : {"osgt", "osgb", "ive", "obj", "iv", "3ds"}) {
        std::string rel = std::string("formats/good.") + ext;
        writeNode(*root, rel);
        std::string bytes = readBytes(outPath(rel));
        if (bytes.size() < 64) fail("the " + std::string(ext) + " writer wrote almost nothing");
        auto variant = [&](const std::string& name, const std::string& b) {
            writeBytes("formats/" + std::string(ext) + "-" + name + "." + ext, b);
        };
        variant("truncated-16", bytes.substr(0, 16));
        variant("truncated-half", bytes.substr(0, bytes.size() / 2));
        variant("truncated-minus1", bytes.substr(0, bytes.size() - 1));
        // Byte corruptions, four kinds in turn: random bytes, a zeroed run, a 0xff run
        // (counts become huge), a copied run (structure repeated out of place).
        for (int k = 0; k < 24; ++k) {
            Rng rng(uint64_t(k) * 1000 + uint64_t(ext[0]) * 7 + uint64_t(ext[1]));
            std::string b = bytes;
            size_t at = 8 + rng.below(b.size() - 16);
            size_t len = 1 + rng.below(std::min<size_t>(64, b.size() - at));
            switch (k % 4) {
                case 0:
                    for (int i = 0; i < 12; ++i) b[8 + rng.below(b.size() - 8)] = char(rng.next());
                    break;
                case 1:
                    std::fill(b.begin() + long(at), b.begin() + long(at + len), '\0');
                    break;
                case 2:
                    std::fill(b.begin() + long(at), b.begin() + long(at + len), char(0xff));
                    break;
                default: {
                    size_t from = rng.below(b.size() - len);
                    b.replace(at, len, bytes.substr(from, len));
                }
            }
            char name[32];
            std::snprintf(name, sizeof name, "corrupt-%02d", k);
            variant(name, b);
        }
    }
}

void scenes() {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    writeNode(*litScene({}), "scenes/no-geometry.osgt");
    {
        // Only a light and an empty Geode: still nothing to trace.
        osg::ref_ptr<osg::Group> g = new osg::Group;
        g->addChild(light().get());
        writeNode(*g, "scenes/light-only.osgt");
    }
    writeNode(*litScene({floorQuad()}, false), "scenes/no-lights.osgt");
    // Binary keeps NaN and Inf exactly; the text writer prints "nan"/"inf".
    writeNode(*litScene({quad({0, 0, 0}, {1, 0, 0}, {1, nan, 0}, {0, 1, 0})}), "scenes/nan-vertex.osgb");
    writeNode(*litScene({quad({0, 0, 0}, {1, 0, 0}, {1, inf, 0}, {0, 1, 0})}), "scenes/inf-vertex.osgb");
    writeNode(*litScene({quad({0, 0, 0}, {1, 0, 0}, {1, nan, 0}, {0, 1, 0})}), "scenes/nan-vertex.osgt");
    writeNode(*litScene({floorQuad(3e38f)}), "scenes/huge-coords.osgt");
    writeNode(*litScene({floorQuad(1e-30f)}), "scenes/tiny-coords.osgt");
    {
        osg::ref_ptr<osg::Geometry> g = floorQuad();
        g->setNormalArray(vec3s({osg::Vec3(nan, 0, 1)}).get(), osg::Array::BIND_OVERALL);
        writeNode(*litScene({g}), "scenes/nan-normal.osgb");
    }
    {
        osg::ref_ptr<osg::Geometry> g = floorQuad();
        g->removePrimitiveSet(0);
        osg::ref_ptr<osg::DrawElementsUInt> de = new osg::DrawElementsUInt(GL_TRIANGLES);
        for (unsigned i : {0u, 1u, 2u, 0u, 2u, 999u}) de->push_back(i);
        g->addPrimitiveSet(de.get());
        writeNode(*litScene({g}), "scenes/index-past-end.osgt");
        osg::ref_ptr<osg::Geometry> h = floorQuad();
        h->removePrimitiveSet(0);
        h->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 2, 9));  // first + count past 4 vertices
        writeNode(*litScene({h}), "scenes/drawarrays-past-end.osgt");
    }
    {
        osg::ref_ptr<osg::Geometry> g = floorQuad();
        g->setNormalArray(vec3s({osg::Vec3(0, 0, 1), osg::Vec3(0, 0, 1)}).get(), osg::Array::BIND_PER_VERTEX);
        osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
        c->push_back(osg::Vec4(1, 0, 0, 1));
        g->setColorArray(c.get(), osg::Array::BIND_PER_VERTEX);
        g->setTexCoordArray(0, vec2s({{0, 0}}).get(), osg::Array::BIND_PER_VERTEX);
        writeNode(*litScene({g}), "scenes/mismatched-arrays.osgt");
    }
    // Textures: missing, corrupt, truncated, and beyond the 16384^2 budget.
    writeNode(*texturedScene("does-not-exist.png"), "scenes/missing-texture.osgt");
    {
        std::string junk(300, '\0');
        Rng rng(7);
        for (auto& c : junk) c = char(rng.next());
        writeBytes("scenes/corrupt.png", "\x89PNG\r\n\x1a\n" + junk);
        writeNode(*texturedScene("corrupt.png"), "scenes/corrupt-texture.osgt");
        std::string png = makePng(64, 64, 64);
        writeBytes("scenes/truncated.png", png.substr(0, png.size() / 2));
        writeNode(*texturedScene("truncated.png"), "scenes/truncated-texture.osgt");
        writeBytes("scenes/huge-16385.png", makePng(16385, 16384, 4));
        writeNode(*texturedScene("huge-16385.png"), "scenes/huge-texture.osgt");
        writeBytes("scenes/absurd.png", makePng(1000000, 1000000, 1));
        writeNode(*texturedScene("absurd.png"), "scenes/absurd-texture.osgt");
        writeNode(*texturedScene("folder-texture.png"), "scenes/texture-is-folder.osgt");
        // Named like an image, so the read policy lets it through to the check that it is a file.
        fs::create_directories(outPath("scenes/folder-texture.png/x"));
    }
    {
        // An image embedded in the scene file with a huge size: osgDB allocates it
        // while reading, before anything can look at its header.
        osg::ref_ptr<osg::Group> root = litScene({floorQuad()});
        osg::ref_ptr<osg::Image> img = new osg::Image;
        img->allocateImage(4, 4, 1, GL_RGB, GL_UNSIGNED_BYTE);
        root->getChild(0)->getOrCreateStateSet()->setTextureAttributeAndModes(0, new osg::Texture2D(img.get()));
        std::fill(img->data(), img->data() + 48, 0xab);
        writeNode(*root, "scenes/inline-image.osgb", "WriteImageHint=IncludeData");
        // The same with the size of the image data patched to 3.75 GB.
        std::string b = readBytes(outPath("scenes/inline-image.osgb"));
        std::string key = std::string("\x30\x00\x00\x00", 4) + std::string(48, char(0xab));
        size_t at = b.find(key);
        if (at == std::string::npos) fail("no inline image data in inline-image.osgb");
        b.replace(at, 4, std::string("\x00\x00\x00\xf0", 4));
        writeBytes("scenes/inline-image-huge.osgb", b);
    }
    {
        // A sound 4096x4096 texture (48 MB decoded, 50 kB on disk): loads within the
        // default budget, runs out of memory under a small one.
        writeBytes("scenes/big-4096.png", makePng(4096, 4096, 4096));
        writeNode(*texturedScene("big-4096.png"), "scenes/big-texture.osgt");
    }
    {
        // A vertex array claiming two billion elements (24 GB), the rest of the file gone.
        std::string t = readBytes(outPath("scenes/no-lights.osgt"));
        size_t at = t.find("vector 4 {");
        if (at == std::string::npos) fail("no 'vector 4 {' in no-lights.osgt");
        writeBytes("scenes/huge-array.osgt", t.substr(0, at) + "vector 2000000000 {\n 0 0 0\n 1 0 0\n");
        // A primitive list claiming a billion entries.
        size_t p = t.find("PrimitiveSetList 1");
        if (p == std::string::npos) fail("no 'PrimitiveSetList 1' in no-lights.osgt");
        writeBytes("scenes/huge-primitive-list.osgt", t.substr(0, p) + "PrimitiveSetList 1000000000 {\n");
    }
}

void misc() {
    writeBytes("misc/empty.osgt", "");
    writeBytes("misc/empty.obj", "");
    writeBytes("misc/osgb-named.osgt", readBytes(outPath("formats/good.osgb")));
    writeBytes("misc/osgt-named.osgb", readBytes(outPath("formats/good.osgt")));
    writeBytes("misc/osgt-named.3ds", readBytes(outPath("formats/good.osgt")));
    writeBytes("misc/png-named.osgt", readBytes(outPath("formats/checker.png")));
    writeBytes("misc/text-named.ive", "this is not an ive file\n");
    writeBytes("misc/no-extension", readBytes(outPath("formats/good.osgt")));
    writeBytes("misc/unknown.xyz", readBytes(outPath("formats/good.osgt")));
    writeBytes("misc/whitespace.obj", "   \n\n\t\n");
    writeBytes("misc/garbage.obj", "v 1 2\nf 1 2 3 4 5\nv nan nan nan\nf -7 0 99999999999\nvt x y\n");
    writeBytes("misc/binary-zeros.osgt", std::string(4096, '\0'));
    fs::create_directories(outPath("misc/folder.osgt/x"));
    // An unterminated quoted string: OSG 3.6.5's osgt reader loops for ever at
    // the end of the file (found by the fuzzer).
    std::string t = readBytes(outPath("formats/good.osgt"));
    size_t q = t.find("Name \"");
    if (q == std::string::npos) fail("no Name in good.osgt");
    writeBytes("misc/unterminated-quote.osgt", t.substr(0, q + 8));
}

void presets() {
    writeBytes("presets/syntax.json", "{\"width\": 64, \"depth\": }\n");
    writeBytes("presets/type-string.json", "{\"width\": \"wide\"}\n");
    writeBytes("presets/type-float.json", "{\"depth\": 2.5}\n");
    writeBytes("presets/range-depth.json", "{\"depth\": -1}\n");
    writeBytes("presets/range-width.json", "{\"width\": 1000000000}\n");
    writeBytes("presets/unknown-key.json", "{\"widht\": 64}\n");
    writeBytes("presets/not-object.json", "[64, 48]\n");
    writeBytes("presets/bad-accel.json", "{\"accel\": \"optix\"}\n");
    writeBytes("presets/bad-camera.json", "{\"camera\": {\"fovy\": 500}}\n");
    writeBytes("presets/bad-vector.json", "{\"camera\": {\"eye\": [1, 2]}}\n");
    writeBytes("presets/empty.json", "");
    writeBytes("presets/binary.json", std::string("\x00\xff\xfe{", 4));
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) fail("usage: specula_make_bad_inputs OUTDIR");
    g_out = argv[1];
    fs::create_directories(g_out);
    formats();
    scenes();
    misc();
    presets();
    std::ofstream(outPath("STAMP")) << "specula bad inputs v1\n";
    return 0;
}
