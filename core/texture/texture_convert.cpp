#include "core/texture/texture_convert.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <osg/Image>

#include "core/base/error.h"
#include "core/texture/mip.h"

namespace specula {

namespace {

// GL enums by value: not every one is defined by the GL headers OSG pulls in.
namespace gl {
constexpr unsigned BYTE = 0x1400, UNSIGNED_BYTE = 0x1401, SHORT = 0x1402, UNSIGNED_SHORT = 0x1403, INT = 0x1404,
                   UNSIGNED_INT = 0x1405, FLOAT = 0x1406, DOUBLE = 0x140A, HALF_FLOAT = 0x140B, HALF_FLOAT_OES = 0x8D61;
constexpr unsigned UB_332 = 0x8032, UB_233_REV = 0x8362, US_565 = 0x8363, US_565_REV = 0x8364, US_4444 = 0x8033,
                   US_4444_REV = 0x8365, US_5551 = 0x8034, US_1555_REV = 0x8366, UI_8888 = 0x8035, UI_8888_REV = 0x8367,
                   UI_1010102 = 0x8036, UI_2101010_REV = 0x8368;
constexpr unsigned RED = 0x1903, GREEN = 0x1904, BLUE = 0x1905, ALPHA = 0x1906, RGB = 0x1907, RGBA = 0x1908,
                   LUMINANCE = 0x1909, LUMINANCE_ALPHA = 0x190A, BGR = 0x80E0, BGRA = 0x80E1, RG = 0x8227,
                   INTENSITY = 0x8049, DEPTH_COMPONENT = 0x1902;
constexpr unsigned DXT1_RGB = 0x83F0, DXT1_RGBA = 0x83F1, DXT3 = 0x83F2, DXT5 = 0x83F3, SRGB_DXT1 = 0x8C4C,
                   SRGB_ALPHA_DXT1 = 0x8C4D, SRGB_ALPHA_DXT3 = 0x8C4E, SRGB_ALPHA_DXT5 = 0x8C4F;
}  // namespace gl

std::string hex(unsigned v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%x", v);
    return b;
}

/// What GL's internal format keeps of the RGBA a pixel converts to.
struct InternalFormat {
    BaseFormat base = BaseFormat::RGBA;
    bool keepG = true, keepB = true;  // false for RED / RG textures (base RGB with G or B zero)
    bool isFloat = false;             // float formats are not clamped to [0,1]
    bool srgb = false;                // decoded to linear on lookup
    bool known = true;
};

InternalFormat classifyInternal(unsigned f) {
    InternalFormat r;
    auto is = [&](std::initializer_list<unsigned> l) { return std::find(l.begin(), l.end(), f) != l.end(); };
    // Legacy component counts 1-4, unsized, sized, float (ARB_texture_float), sRGB and compressed forms.
    if (is({gl::ALPHA, 0x803B, 0x803C, 0x803D, 0x803E, 0x84E9}))
        r.base = BaseFormat::Alpha;
    else if (is({0x881C, 0x8816}))
        r.base = BaseFormat::Alpha, r.isFloat = true;
    else if (is({1, gl::LUMINANCE, 0x803F, 0x8040, 0x8041, 0x8042, 0x84EA, gl::DEPTH_COMPONENT, 0x81A5, 0x81A6,
                 0x81A7}))
        r.base = BaseFormat::Luminance;  // GL 2.1 DEPTH_TEXTURE_MODE defaults to LUMINANCE
    else if (is({0x881E, 0x8818, 0x8CAC}))
        r.base = BaseFormat::Luminance, r.isFloat = true;
    else if (is({0x8C46, 0x8C47, 0x8C4A}))
        r.base = BaseFormat::Luminance, r.srgb = true;
    else if (is({2, gl::LUMINANCE_ALPHA, 0x8043, 0x8044, 0x8045, 0x8046, 0x8047, 0x8048, 0x84EB}))
        r.base = BaseFormat::LuminanceAlpha;
    else if (is({0x881F, 0x8819}))
        r.base = BaseFormat::LuminanceAlpha, r.isFloat = true;
    else if (is({0x8C44, 0x8C45, 0x8C4B}))
        r.base = BaseFormat::LuminanceAlpha, r.srgb = true;
    else if (is({gl::INTENSITY, 0x804A, 0x804B, 0x804C, 0x804D, 0x84EC}))
        r.base = BaseFormat::Intensity;
    else if (is({0x881D, 0x8817}))
        r.base = BaseFormat::Intensity, r.isFloat = true;
    else if (is({3, gl::RGB, gl::BGR, 0x2A10, 0x804F, 0x8050, 0x8051, 0x8052, 0x8053, 0x8054, 0x8D62, 0x84ED,
                 gl::DXT1_RGB}))
        r.base = BaseFormat::RGB;
    else if (is({0x881B, 0x8815, 0x8C3A, 0x8C3D}))
        r.base = BaseFormat::RGB, r.isFloat = true;
    else if (is({0x8C40, 0x8C41, 0x8C48, gl::SRGB_DXT1}))
        r.base = BaseFormat::RGB, r.srgb = true;
    else if (is({gl::RED, 0x8229, 0x822A, 0x8DBB}))
        r.base = BaseFormat::RGB, r.keepG = r.keepB = false;
    else if (is({0x822D, 0x822E}))
        r.base = BaseFormat::RGB, r.keepG = r.keepB = false, r.isFloat = true;
    else if (is({gl::RG, 0x822B, 0x822C, 0x8DBD}))
        r.base = BaseFormat::RGB, r.keepB = false;
    else if (is({0x822F, 0x8230}))
        r.base = BaseFormat::RGB, r.keepB = false, r.isFloat = true;
    else if (is({4, gl::RGBA, gl::BGRA, 0x8055, 0x8056, 0x8057, 0x8058, 0x8059, 0x805A, 0x805B, 0x84EE, gl::DXT1_RGBA,
                 gl::DXT3, gl::DXT5}))
        r.base = BaseFormat::RGBA;
    else if (is({0x881A, 0x8814}))
        r.base = BaseFormat::RGBA, r.isFloat = true;
    else if (is({0x8C42, 0x8C43, 0x8C49, gl::SRGB_ALPHA_DXT1, gl::SRGB_ALPHA_DXT3, gl::SRGB_ALPHA_DXT5}))
        r.base = BaseFormat::RGBA, r.srgb = true;
    else
        r.known = false;
    return r;
}

/// The GL internal format OSG would choose when the texture's own is unknown.
InternalFormat fromPixelFormat(unsigned pf) {
    InternalFormat r = classifyInternal(pf);
    if (pf == gl::GREEN || pf == gl::BLUE) r = InternalFormat{BaseFormat::RGB};
    return r;
}

bool isS3tc(unsigned pf) {
    switch (pf) {
        case gl::DXT1_RGB:
        case gl::DXT1_RGBA:
        case gl::DXT3:
        case gl::DXT5:
        case gl::SRGB_DXT1:
        case gl::SRGB_ALPHA_DXT1:
        case gl::SRGB_ALPHA_DXT3:
        case gl::SRGB_ALPHA_DXT5:
            return true;
        default:
            return false;
    }
}

/// Where the values of one pixel of format `pf` go in RGBA (GL 2.1 section
/// 3.6.4, "conversion to RGB/RGBA"): 0-3 = R, G, B, A; 4 = luminance
/// (copied to R, G and B).
bool pixelTargets(unsigned pf, int& n, int target[4]) {
    auto set = [&](std::initializer_list<int> t) {
        n = int(t.size());
        std::copy(t.begin(), t.end(), target);
        return true;
    };
    switch (pf) {
        case gl::RED:
            return set({0});
        case gl::GREEN:
            return set({1});
        case gl::BLUE:
            return set({2});
        case gl::ALPHA:
            return set({3});
        case gl::RG:
            return set({0, 1});
        case gl::RGB:
            return set({0, 1, 2});
        case gl::BGR:
            return set({2, 1, 0});
        case gl::RGBA:
            return set({0, 1, 2, 3});
        case gl::BGRA:
            return set({2, 1, 0, 3});
        case gl::LUMINANCE:
        case gl::INTENSITY:  // not a GL pixel format, but OSG images use it: one value per pixel
        case gl::DEPTH_COMPONENT:
            return set({4});
        case gl::LUMINANCE_ALPHA:
            return set({4, 3});
        default:
            return false;
    }
}

/// Bit widths of a packed type in component order, and whether the first
/// component sits in the low bits (the _REV types).
bool packedLayout(unsigned type, int& bytes, int& count, int widths[4], bool& rev) {
    auto set = [&](int b, std::initializer_list<int> w, bool r) {
        bytes = b;
        count = int(w.size());
        std::copy(w.begin(), w.end(), widths);
        rev = r;
        return true;
    };
    switch (type) {
        case gl::UB_332:
            return set(1, {3, 3, 2}, false);
        case gl::UB_233_REV:
            return set(1, {3, 3, 2}, true);
        case gl::US_565:
            return set(2, {5, 6, 5}, false);
        case gl::US_565_REV:
            return set(2, {5, 6, 5}, true);
        case gl::US_4444:
            return set(2, {4, 4, 4, 4}, false);
        case gl::US_4444_REV:
            return set(2, {4, 4, 4, 4}, true);
        case gl::US_5551:
            return set(2, {5, 5, 5, 1}, false);
        case gl::US_1555_REV:
            return set(2, {5, 5, 5, 1}, true);
        case gl::UI_8888:
            return set(4, {8, 8, 8, 8}, false);
        case gl::UI_8888_REV:
            return set(4, {8, 8, 8, 8}, true);
        case gl::UI_1010102:
            return set(4, {10, 10, 10, 2}, false);
        case gl::UI_2101010_REV:
            return set(4, {10, 10, 10, 2}, true);
        default:
            return false;
    }
}

int elementBytes(unsigned type) {
    switch (type) {
        case gl::BYTE:
        case gl::UNSIGNED_BYTE:
            return 1;
        case gl::SHORT:
        case gl::UNSIGNED_SHORT:
        case gl::HALF_FLOAT:
        case gl::HALF_FLOAT_OES:
            return 2;
        case gl::INT:
        case gl::UNSIGNED_INT:
        case gl::FLOAT:
            return 4;
        case gl::DOUBLE:
            return 8;
        default:
            return 0;
    }
}

float halfToFloat(uint16_t h) {
    const int sign = (h >> 15) & 1, exp = (h >> 10) & 0x1f, man = h & 0x3ff;
    float v;
    if (exp == 0)
        v = std::ldexp(float(man), -24);
    else if (exp == 31)
        v = man ? std::nanf("") : INFINITY;
    else
        v = std::ldexp(float(man | 0x400), exp - 25);
    return sign ? -v : v;
}

/// One element of a non-packed type as GL 2.1 table 2.9 converts it
/// (unsigned: c / (2^b - 1); signed: (2c + 1) / (2^b - 1)).
float readElement(const unsigned char* p, unsigned type) {
    switch (type) {
        case gl::UNSIGNED_BYTE:
            return float(p[0]) / 255.f;
        case gl::BYTE:
            return (2.f * float(int8_t(p[0])) + 1.f) / 255.f;
        case gl::UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return float(v) / 65535.f;
        }
        case gl::SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return (2.f * float(v) + 1.f) / 65535.f;
        }
        case gl::UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return float(double(v) / 4294967295.0);
        }
        case gl::INT: {
            int32_t v;
            std::memcpy(&v, p, 4);
            return float((2.0 * double(v) + 1.0) / 4294967295.0);
        }
        case gl::FLOAT: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        case gl::DOUBLE: {
            double v;
            std::memcpy(&v, p, 8);
            return float(v);
        }
        case gl::HALF_FLOAT:
        case gl::HALF_FLOAT_OES: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return halfToFloat(v);
        }
        default:
            return 0.f;
    }
}

/// Decodes uncompressed pixels of one image layout into RGBA.
class PixelReader {
public:
    PixelReader(unsigned pixelFormat, unsigned type, const std::string& what) : m_type(type) {
        if (!pixelTargets(pixelFormat, m_count, m_target))
            throw Error(what + " has pixel format " + hex(pixelFormat) + ", which cannot be read as a texture");
        if (packedLayout(type, m_pixelBytes, m_packedCount, m_widths, m_rev)) {
            m_packed = true;
            if (m_packedCount != m_count)
                throw Error(what + " packs " + std::to_string(m_packedCount) + " components (type " + hex(type) +
                            ") into a format of " + std::to_string(m_count));
        } else {
            m_elemBytes = elementBytes(type);
            if (!m_elemBytes) throw Error(what + " has data type " + hex(type) + ", which cannot be read as a texture");
            m_pixelBytes = m_elemBytes * m_count;
        }
    }
    int pixelBytes() const { return m_pixelBytes; }

    Vec4 read(const unsigned char* p) const {
        float v[4] = {0, 0, 0, 0};
        if (m_packed) {
            uint32_t word = 0;
            if (m_pixelBytes == 1)
                word = p[0];
            else if (m_pixelBytes == 2) {
                uint16_t w;
                std::memcpy(&w, p, 2);
                word = w;
            } else
                std::memcpy(&word, p, 4);
            int total = 0;
            for (int k = 0; k < m_count; ++k) total += m_widths[k];
            int low = 0;  // bits below component k (REV order)
            for (int k = 0; k < m_count; ++k) {
                int w = m_widths[k];
                int shift = m_rev ? low : total - low - w;
                low += w;
                uint32_t mask = (1u << w) - 1u;
                v[k] = float((word >> shift) & mask) / float(mask);
            }
        } else if (m_type == gl::UNSIGNED_BYTE) {
            for (int k = 0; k < m_count; ++k) v[k] = float(p[k]) * (1.f / 255.f);  // the common case, inline
        } else {
            for (int k = 0; k < m_count; ++k) v[k] = readElement(p + k * m_elemBytes, m_type);
        }
        Vec4 c{0, 0, 0, 1};  // missing components: R, G, B = 0, A = 1
        for (int k = 0; k < m_count; ++k) {
            switch (m_target[k]) {
                case 0:
                    c.x = v[k];
                    break;
                case 1:
                    c.y = v[k];
                    break;
                case 2:
                    c.z = v[k];
                    break;
                case 3:
                    c.w = v[k];
                    break;
                default:
                    c.x = c.y = c.z = v[k];
                    break;
            }
        }
        return c;
    }

private:
    unsigned m_type;
    int m_count = 0, m_target[4] = {0, 0, 0, 0};
    bool m_packed = false, m_rev = false;
    int m_packedCount = 0, m_widths[4] = {0, 0, 0, 0};
    int m_elemBytes = 0, m_pixelBytes = 0;
};

/// Decodes one S3TC level into RGBA, as Mesa's s3tc decoder does: 565
/// end points expanded to 8 bits by bit replication, then integer
/// interpolation (DXT1 three-colour mode when color0 <= color1, its fourth
/// code transparent black for the RGBA variants).
std::vector<Vec4> decodeS3tc(const unsigned char* data, int w, int h, unsigned pf) {
    const bool dxt1 = pf == gl::DXT1_RGB || pf == gl::DXT1_RGBA || pf == gl::SRGB_DXT1 || pf == gl::SRGB_ALPHA_DXT1;
    const bool dxt1Alpha = pf == gl::DXT1_RGBA || pf == gl::SRGB_ALPHA_DXT1;
    const bool dxt3 = pf == gl::DXT3 || pf == gl::SRGB_ALPHA_DXT3;
    const int blockBytes = dxt1 ? 8 : 16;
    const int bw = (w + 3) / 4, bh = (h + 3) / 4;
    std::vector<Vec4> out(size_t(w) * size_t(h));
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            const unsigned char* blk = data + (size_t(by) * size_t(bw) + size_t(bx)) * size_t(blockBytes);
            const unsigned char* col = dxt1 ? blk : blk + 8;
            const unsigned c0 = unsigned(col[0]) | unsigned(col[1]) << 8, c1 = unsigned(col[2]) | unsigned(col[3]) << 8;
            const uint32_t bits =
                uint32_t(col[4]) | uint32_t(col[5]) << 8 | uint32_t(col[6]) << 16 | uint32_t(col[7]) << 24;
            auto expand = [](unsigned c, int ch) {
                if (ch == 0) return int(((c >> 8) & 0xf8) | ((c >> 13) & 0x7));
                if (ch == 1) return int(((c >> 3) & 0xfc) | ((c >> 9) & 0x3));
                return int(((c << 3) & 0xf8) | ((c >> 2) & 0x7));
            };
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const int x = bx * 4 + i, y = by * 4 + j;
                    if (x >= w || y >= h) continue;
                    const int code = int(bits >> (2 * (j * 4 + i))) & 3;
                    int rgb[3], a = 255;
                    for (int ch = 0; ch < 3; ++ch) {
                        const int e0 = expand(c0, ch), e1 = expand(c1, ch);
                        const bool four = !dxt1 || c0 > c1;
                        switch (code) {
                            case 0:
                                rgb[ch] = e0;
                                break;
                            case 1:
                                rgb[ch] = e1;
                                break;
                            case 2:
                                rgb[ch] = four ? (e0 * 2 + e1) / 3 : (e0 + e1) / 2;
                                break;
                            default:
                                rgb[ch] = four ? (e0 + e1 * 2) / 3 : 0;
                                break;
                        }
                    }
                    if (dxt1 && code == 3 && c0 <= c1 && dxt1Alpha) a = 0;
                    const int p = j * 4 + i;
                    if (dxt3) {
                        const int nib = (blk[p / 2] >> (4 * (p & 1))) & 0xf;
                        a = nib << 4 | nib;
                    } else if (!dxt1) {
                        const int a0 = blk[0], a1 = blk[1];
                        const int bitPos = p * 3, byte = 2 + bitPos / 8, sh = bitPos & 7;
                        const int lo = blk[byte], hi = byte + 1 < 8 ? blk[byte + 1] : 0;
                        const int ac = ((lo >> sh) | (hi << (8 - sh))) & 7;
                        if (ac == 0)
                            a = a0;
                        else if (ac == 1)
                            a = a1;
                        else if (a0 > a1)
                            a = (a0 * (8 - ac) + a1 * (ac - 1)) / 7;
                        else if (ac < 6)
                            a = (a0 * (6 - ac) + a1 * (ac - 1)) / 5;
                        else
                            a = ac == 6 ? 0 : 255;
                    }
                    out[size_t(y) * size_t(w) + size_t(x)] = {rgb[0] / 255.f, rgb[1] / 255.f, rgb[2] / 255.f,
                                                              a / 255.f};
                }
        }
    return out;
}

float srgbToLinear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

/// RGBA (after pixel transfer) -> what the internal format keeps -> texel form.
Vec4 toTexel(Vec4 c, const InternalFormat& f) {
    if (!f.isFloat) {
        auto cl = [](float v) { return std::isnan(v) ? 0.f : std::clamp(v, 0.f, 1.f); };
        c = {cl(c.x), cl(c.y), cl(c.z), cl(c.w)};
    }
    if (f.srgb) c = {srgbToLinear(c.x), srgbToLinear(c.y), srgbToLinear(c.z), c.w};
    switch (f.base) {
        case BaseFormat::Alpha:
            return {0, 0, 0, c.w};
        case BaseFormat::Luminance:
            return {c.x, c.x, c.x, 1};
        case BaseFormat::LuminanceAlpha:
            return {c.x, c.x, c.x, c.w};
        case BaseFormat::Intensity:
            return {c.x, c.x, c.x, c.x};
        case BaseFormat::RGB:
            return {c.x, f.keepG ? c.y : 0.f, f.keepB ? c.z : 0.f, 1};
        case BaseFormat::RGBA:
            return c;
    }
    return c;
}

std::string layoutName(const osg::Image& img) {
    const unsigned pf = img.getPixelFormat(), dt = img.getDataType();
    switch (pf) {
        case gl::DXT1_RGB:
        case gl::SRGB_DXT1:
            return "DXT1";
        case gl::DXT1_RGBA:
        case gl::SRGB_ALPHA_DXT1:
            return "DXT1A";
        case gl::DXT3:
        case gl::SRGB_ALPHA_DXT3:
            return "DXT3";
        case gl::DXT5:
        case gl::SRGB_ALPHA_DXT5:
            return "DXT5";
        default:
            break;
    }
    std::string base;
    switch (pf) {
        case gl::RED:
            base = "R";
            break;
        case gl::GREEN:
            base = "G";
            break;
        case gl::BLUE:
            base = "B";
            break;
        case gl::RG:
            base = "RG";
            break;
        case gl::RGB:
            base = "RGB";
            break;
        case gl::BGR:
            base = "BGR";
            break;
        case gl::RGBA:
            base = "RGBA";
            break;
        case gl::BGRA:
            base = "BGRA";
            break;
        case gl::LUMINANCE:
            base = "L";
            break;
        case gl::LUMINANCE_ALPHA:
            base = "LA";
            break;
        case gl::ALPHA:
            base = "A";
            break;
        case gl::INTENSITY:
            base = "I";
            break;
        case gl::DEPTH_COMPONENT:
            base = "D";
            break;
        default:
            base = hex(pf);
    }
    switch (dt) {
        case gl::UNSIGNED_BYTE:
            return base + "8";
        case gl::BYTE:
            return base + "8S";
        case gl::UNSIGNED_SHORT:
            return base + "16";
        case gl::SHORT:
            return base + "16S";
        case gl::UNSIGNED_INT:
            return base + "32";
        case gl::INT:
            return base + "32S";
        case gl::FLOAT:
            return base + "32F";
        case gl::HALF_FLOAT:
        case gl::HALF_FLOAT_OES:
            return base + "16F";
        case gl::DOUBLE:
            return base + "64F";
        case gl::UB_332:
        case gl::UB_233_REV:
            return base + "332";
        case gl::US_565:
        case gl::US_565_REV:
            return base + "565";
        case gl::US_4444:
        case gl::US_4444_REV:
            return base + "4444";
        case gl::US_5551:
        case gl::US_1555_REV:
            return base + "5551";
        case gl::UI_8888:
        case gl::UI_8888_REV:
            return base + "8888";
        case gl::UI_1010102:
        case gl::UI_2101010_REV:
            return base + "1010102";
        default:
            return base + "/" + hex(dt);
    }
}

Wrap toWrap(osg::Texture::WrapMode m) {
    switch (m) {
        case osg::Texture::MIRROR:
            return Wrap::Mirror;
        case osg::Texture::CLAMP:
            return Wrap::Clamp;
        case osg::Texture::CLAMP_TO_EDGE:
            return Wrap::ClampToEdge;
        case osg::Texture::CLAMP_TO_BORDER:
            return Wrap::ClampToBorder;
        default:
            return Wrap::Repeat;
    }
}

/// A key for "this image converted the same way" (pyramid sharing).
unsigned conversionKey(const InternalFormat& f, bool resized) {
    return unsigned(f.base) | unsigned(f.keepG) << 3 | unsigned(f.keepB) << 4 | unsigned(f.isFloat) << 5 |
           unsigned(f.srgb) << 6 | unsigned(resized) << 7;
}

/// Reads every level the image brings (level 0 only, unless it is mip-mapped).
std::vector<TextureLevel> readImageLevels(const osg::Image& img, const InternalFormat& fmt, const std::string& what) {
    const unsigned pf = img.getPixelFormat(), dt = img.getDataType();
    const int levels = img.isMipmap() ? int(img.getNumMipmapLevels()) : 1;
    const size_t totalBytes = img.getTotalSizeInBytesIncludingMipmaps();
    std::vector<TextureLevel> out;
    for (int l = 0; l < levels; ++l) {
        TextureLevel lv;
        lv.width = std::max(1, img.s() >> l);
        lv.height = std::max(1, img.t() >> l);
        const unsigned char* base = img.getMipmapData(unsigned(l));
        const size_t offset = img.getMipmapOffset(unsigned(l));
        if (l > 0 && offset == 0) break;  // a level list shorter than it claims: keep what is there
        lv.texels.resize(size_t(lv.width) * size_t(lv.height));
        if (isS3tc(pf)) {
            const size_t need =
                size_t((lv.width + 3) / 4) * size_t((lv.height + 3) / 4) *
                ((pf == gl::DXT1_RGB || pf == gl::DXT1_RGBA || pf == gl::SRGB_DXT1 || pf == gl::SRGB_ALPHA_DXT1) ? 8
                                                                                                                 : 16);
            if (offset + need > totalBytes)
                throw Error(what + ": mip level " + std::to_string(l) + " lies beyond the image data");
            std::vector<Vec4> rgba = decodeS3tc(base, lv.width, lv.height, pf);
            for (size_t i = 0; i < rgba.size(); ++i) lv.texels[i] = toTexel(rgba[i], fmt);
        } else if (img.isCompressed()) {
            throw Error(what + " is compressed as " + hex(pf) + "; only S3TC/DXT1-5 compressed textures are read");
        } else {
            PixelReader reader(pf, dt, what);
            const size_t rowStep = l == 0 ? img.getRowStepInBytes()
                                          : osg::Image::computeRowWidthInBytes(lv.width, pf, dt, int(img.getPacking()));
            const size_t need = rowStep * size_t(lv.height - 1) + size_t(reader.pixelBytes()) * size_t(lv.width);
            if (l > 0 && offset + need > totalBytes)
                throw Error(what + ": mip level " + std::to_string(l) + " lies beyond the image data");
            // 8-bit RGB(A) into a linear RGB(A) format, the common texture:
            // each byte b becomes b * (1/255), as read() and toTexel() make
            // it (already in [0, 1]: the clamp changes nothing), without their
            // per-component dispatch. Two loops, each with a constant stride:
            // one loop with the stride and alpha as variables made the default
            // scene's prepare 1.3 -> 1.7 ms.
            const bool rgb8 = dt == gl::UNSIGNED_BYTE && (pf == gl::RGB || pf == gl::RGBA) && !fmt.isFloat &&
                              !fmt.srgb &&
                              ((fmt.base == BaseFormat::RGB && fmt.keepG && fmt.keepB) ||
                               (fmt.base == BaseFormat::RGBA && pf == gl::RGBA));
            for (int y = 0; y < lv.height; ++y) {
                const unsigned char* row = base + rowStep * size_t(y);
                Vec4* out = &lv.texels[size_t(y) * size_t(lv.width)];
                if (rgb8 && pf == gl::RGB) {
                    for (int x = 0; x < lv.width; ++x, row += 3)
                        out[x] = {float(row[0]) * (1.f / 255.f), float(row[1]) * (1.f / 255.f),
                                  float(row[2]) * (1.f / 255.f), 1.f};
                } else if (rgb8) {  // RGBA into RGB drops the alpha: {r, g, b, 1}
                    const bool keepAlpha = fmt.base == BaseFormat::RGBA;
                    for (int x = 0; x < lv.width; ++x, row += 4)
                        out[x] = {float(row[0]) * (1.f / 255.f), float(row[1]) * (1.f / 255.f),
                                  float(row[2]) * (1.f / 255.f), keepAlpha ? float(row[3]) * (1.f / 255.f) : 1.f};
                } else {
                    for (int x = 0; x < lv.width; ++x)
                        out[x] = toTexel(reader.read(row + size_t(x) * size_t(reader.pixelBytes())), fmt);
                }
            }
        }
        out.push_back(std::move(lv));
        if (out.back().width == 1 && out.back().height == 1) break;
    }
    return out;
}

}  // namespace

Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels) {
    return convertTexture(tex, where, maxTexels, {});
}

Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels,
                       const std::vector<Texture>& converted) {
    return convertTextureImage(tex, tex.getImage(), where, maxTexels, converted);
}

Texture convertTextureImage(const osg::Texture& tex, const osg::Image* img, const std::string& where, size_t maxTexels,
                            const std::vector<Texture>& converted) {
    if (!img) throw Error(where + ": texture without an image");
    // The .osgt reader resolves UniqueID references without checking the
    // type: a corrupt file can make the Image field name a StateSet.
    // Looked at as the osg::Object it surely is (single inheritance: the
    // Object is at offset 0), so no typed access happens through the
    // possibly wrong Image pointer (UBSan's vptr check would rightly object).
    const osg::Object* asObject = reinterpret_cast<const osg::Object*>(img);
    if (!dynamic_cast<const osg::Image*>(asObject))
        throw Error(where + ": the texture's image refers to a " + std::string(asObject->className()) +
                    ", not an image (a corrupt object reference in the file)");
    Texture t;
    t.name = img->getFileName().empty() ? "<embedded>" : img->getFileName();
    const std::string what = where + ": texture image '" + t.name + "'";
    t.format = layoutName(*img);
    const int w = img->s(), h = img->t();
    if (w <= 0 || h <= 0 || !img->data()) throw Error(what + " has no pixels (was the file found?)");
    if (size_t(w) * size_t(h) > maxTexels)
        throw Error(what + " is " + std::to_string(w) + "x" + std::to_string(h) + ", beyond the budget of " +
                    std::to_string(maxTexels) + " texels");
    t.imageWidth = w;
    t.imageHeight = h;

    // The internal format GL gets: the texture's (OSG computes it from the
    // image unless the user set one), else what the pixel format implies.
    InternalFormat fmt = classifyInternal(unsigned(tex.getInternalFormat()));
    if (!fmt.known) fmt = fromPixelFormat(img->getPixelFormat());
    if (!fmt.known)
        throw Error(what + " has internal format " + hex(unsigned(tex.getInternalFormat())) + " and pixel format " +
                    hex(img->getPixelFormat()) + ", neither of which fixed-function texturing can sample");
    t.baseFormat = fmt.base;

    // OSG resizes NPOT images to the nearest power of two unless told not to;
    // it refuses (draws untextured) mip-mapped or compressed NPOT images, which
    // we keep as given rather than drop.
    int tw = w, th = h;
    if (tex.getResizeNonPowerOfTwoHint() && !img->isMipmap() && !img->isCompressed()) {
        tw = osg::Image::computeNearestPowerOfTwo(w);
        th = osg::Image::computeNearestPowerOfTwo(h);
    }
    const bool resize = tw != w || th != h;
    if (size_t(tw) * size_t(th) > maxTexels)
        throw Error(what + " would be resized to " + std::to_string(tw) + "x" + std::to_string(th) +
                    ", beyond the budget of " + std::to_string(maxTexels) + " texels");

    t.sourceImage = img;
    t.sourceModifiedCount = img->getModifiedCount();
    const unsigned key = conversionKey(fmt, resize);
    for (const Texture& other : converted)
        if (other.sourceImage == img && other.sourceModifiedCount == t.sourceModifiedCount &&
            other.sourceConversion == key && other.pyramid) {
            t.pyramid = other.pyramid;
            break;
        }
    t.sourceConversion = key;
    if (!t.pyramid) {
        auto start = std::chrono::steady_clock::now();
        auto pyr = std::make_shared<MipPyramid>();
        pyr->levels = readImageLevels(*img, fmt, what);
        if (resize) pyr->levels = {scaleLevelLikeGlu(pyr->levels[0], tw, th)};
        pyr->levelsFromImage = pyr->levels.size() > 1;
        if (!pyr->levelsFromImage) buildMipChain(pyr->levels);
        pyr->buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        t.pyramid = std::move(pyr);
    }

    t.wrapS = toWrap(tex.getWrap(osg::Texture::WRAP_S));
    t.wrapT = toWrap(tex.getWrap(osg::Texture::WRAP_T));
    const osg::Vec4d& bc = tex.getBorderColor();
    // GL clamps TEXTURE_BORDER_COLOR to [0,1] and converts it like a texel
    // of the internal format (GL 2.1 section 3.8.4).
    InternalFormat borderFmt = fmt;
    borderFmt.isFloat = false;
    borderFmt.srgb = false;
    t.borderColor = toTexel({float(bc.r()), float(bc.g()), float(bc.b()), float(bc.a())}, borderFmt);

    t.magFilter = tex.getFilter(osg::Texture::MAG_FILTER) == osg::Texture::NEAREST ? Filter::Nearest : Filter::Linear;
    switch (tex.getFilter(osg::Texture::MIN_FILTER)) {
        case osg::Texture::NEAREST:
            t.minFilter = Filter::Nearest, t.minMip = MipFilter::None;
            break;
        case osg::Texture::LINEAR:
            t.minFilter = Filter::Linear, t.minMip = MipFilter::None;
            break;
        case osg::Texture::NEAREST_MIPMAP_NEAREST:
            t.minFilter = Filter::Nearest, t.minMip = MipFilter::Nearest;
            break;
        case osg::Texture::NEAREST_MIPMAP_LINEAR:
            t.minFilter = Filter::Nearest, t.minMip = MipFilter::Linear;
            break;
        case osg::Texture::LINEAR_MIPMAP_NEAREST:
            t.minFilter = Filter::Linear, t.minMip = MipFilter::Nearest;
            break;
        default:
            t.minFilter = Filter::Linear, t.minMip = MipFilter::Linear;
            break;
    }
    t.lodBias = tex.getLODBias();
    t.maxAnisotropy = tex.getMaxAnisotropy() > 1.f ? tex.getMaxAnisotropy() : 1.f;  // a NaN is GL's default 1
    // OSG passes MIN/MAX_LOD to GL only for a valid range (its default max is -1).
    if (tex.getMaxLOD() - tex.getMinLOD() >= 0.f) {
        t.minLod = tex.getMinLOD();
        t.maxLod = tex.getMaxLOD();
    }
    return t;
}

}  // namespace specula
