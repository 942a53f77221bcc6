#include "core/texture/texture.h"

#include <algorithm>
#include <cmath>

#include "core/base/mutant.h"

namespace specula {

float wrapCoord(float s, Wrap wrap, int size) {
    const float half = 0.5f / float(size);
    switch (wrap) {
        case Wrap::Repeat:
            // "The integer part of s is ignored": also keeps huge coordinates out of int range.
            return s - std::floor(s);
        case Wrap::Mirror: {
            // ARB_texture_mirrored_repeat (core in GL 1.4): mirror the fractional
            // part on odd periods, then clamp as CLAMP_TO_EDGE does.
            float fl = std::floor(s);
            float f = s - fl;
            if (std::fmod(fl, 2.f) != 0.f && !SPECULA_MUTANT("wrap-mirror-as-repeat")) f = 1.f - f;
            return std::clamp(f, half, 1.f - half);
        }
        case Wrap::Clamp:
            return std::clamp(s, 0.f, 1.f);
        case Wrap::ClampToEdge:
            return std::clamp(s, half, 1.f - half);
        case Wrap::ClampToBorder:
            return std::clamp(s, -half, 1.f + half);
    }
    return s;
}

int wrapTexel(int i, int size, Wrap wrap) {
    // Every mode leaves an index inside the level as it is: the common case,
    // answered without the integer division below.
    if (unsigned(i) < unsigned(size)) return i;
    switch (wrap) {
        case Wrap::Repeat: {
            int m = i % size;
            return m < 0 ? m + size : m;
        }
        case Wrap::Mirror:
        case Wrap::ClampToEdge:
            // The coordinate clamp keeps every weighted texel inside; i0 + 1 can
            // step past the edge only with weight 0 (or a rounding hair above it).
            return std::clamp(i, 0, size - 1);
        case Wrap::Clamp:
        case Wrap::ClampToBorder:
            // GL_CLAMP clamps s to [0,1], so a linear filter at the edge reaches
            // half a texel into the border: those texels are the border colour.
            return (i < 0 || i >= size) ? -1 : i;
    }
    return 0;
}

namespace {

Vec4 fetch(const Texture& tex, const TextureLevel& lv, int x, int y) {
    int sx = wrapTexel(x, lv.width, tex.wrapS);
    int sy = wrapTexel(y, lv.height, tex.wrapT);
    if (sx < 0 || sy < 0) return tex.borderColor;
    return lv.at(sx, sy);
}

/// GL 2.1 eq. 3.23 for NEAREST: i = floor(u), except i = N-1 at s = 1 exactly.
int nearestIndex(float s, float u, int size, Wrap wrap) {
    if (s == 1.f && wrap != Wrap::Repeat && !SPECULA_MUTANT("nearest-no-edge-rule")) return size - 1;
    return int(std::floor(u));
}

Vec4 mix(Vec4 a, Vec4 b, float f) {
    return a * (1.f - f) + b * f;
}

}  // namespace

Vec4 Texture::sampleLevel(int levelIndex, Vec2 uv, Filter filter) const {
    const TextureLevel& lv = level(std::clamp(levelIndex, 0, levelCount() - 1));
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return borderColor;
    const float s = wrapCoord(uv.x, wrapS, lv.width);
    const float t = wrapCoord(uv.y, wrapT, lv.height);
    const float u = s * float(lv.width), v = t * float(lv.height);
    if (filter == Filter::Nearest)
        return fetch(*this, lv, nearestIndex(s, u, lv.width, wrapS), nearestIndex(t, v, lv.height, wrapT));
    const float half = SPECULA_MUTANT("bilinear-no-half-texel") ? 0.f : 0.5f;
    const float fu = u - half, fv = v - half;
    const float x0f = std::floor(fu), y0f = std::floor(fv);
    const float a = fu - x0f, b = fv - y0f;
    const int x0 = int(x0f), y0 = int(y0f);
    Vec4 c00 = fetch(*this, lv, x0, y0), c10 = fetch(*this, lv, x0 + 1, y0);
    Vec4 c01 = fetch(*this, lv, x0, y0 + 1), c11 = fetch(*this, lv, x0 + 1, y0 + 1);
    return c00 * ((1 - a) * (1 - b)) + c10 * (a * (1 - b)) + c01 * ((1 - a) * b) + c11 * (a * b);
}

Vec4 Texture::sample(Vec2 uv, float lambda, Filter minWithin, MipFilter mip, int* levelOut) const {
    if (levelOut) *levelOut = 0;
    // GL 2.1 eq. 3.18: bias, then clamp to [TEXTURE_MIN_LOD, TEXTURE_MAX_LOD].
    // A NaN lambda survives the clamps and falls to magnification below.
    lambda = std::min(std::max(lambda + lodBias, minLod), maxLod);
    lambda = std::min(lambda, 1000.f);  // keeps the level arithmetic in int range
    // Section 3.8.8: c = 0.5 for a LINEAR mag filter with NEAREST_MIPMAP_*,
    // so that the switch-over point does not depend on the direction.
    const float c =
        (magFilter == Filter::Linear && mip != MipFilter::None && minWithin == Filter::Nearest) ? 0.5f : 0.f;
    if (!(lambda > c)) return sampleLevel(0, uv, magFilter);
    const int q = levelCount() - 1;
    if (mip == MipFilter::None || q == 0) return sampleLevel(0, uv, minWithin);
    if (mip == MipFilter::Nearest) {
        int d = lambda <= 0.5f ? 0 : int(std::ceil(lambda + 0.5f)) - (SPECULA_MUTANT("mip-nearest-level-up") ? 0 : 1);
        d = std::min(d, q);
        if (levelOut) *levelOut = d;
        return sampleLevel(d, uv, minWithin);
    }
    if (lambda >= float(q)) {
        if (levelOut) *levelOut = q;
        return sampleLevel(q, uv, minWithin);
    }
    const int d1 = int(std::floor(lambda));
    const float f = lambda - float(d1);
    if (levelOut) *levelOut = d1;
    return mix(sampleLevel(d1, uv, minWithin), sampleLevel(d1 + 1, uv, minWithin), f);
}

const char* toString(Wrap w) {
    switch (w) {
        case Wrap::Repeat:
            return "REPEAT";
        case Wrap::Mirror:
            return "MIRROR";
        case Wrap::Clamp:
            return "CLAMP";
        case Wrap::ClampToEdge:
            return "CLAMP_TO_EDGE";
        case Wrap::ClampToBorder:
            return "CLAMP_TO_BORDER";
    }
    return "?";
}

const char* toString(BaseFormat f) {
    switch (f) {
        case BaseFormat::Alpha:
            return "ALPHA";
        case BaseFormat::Luminance:
            return "LUMINANCE";
        case BaseFormat::LuminanceAlpha:
            return "LUMINANCE_ALPHA";
        case BaseFormat::Intensity:
            return "INTENSITY";
        case BaseFormat::RGB:
            return "RGB";
        case BaseFormat::RGBA:
            return "RGBA";
    }
    return "?";
}

std::string minFilterName(Filter within, MipFilter mip) {
    std::string s = within == Filter::Nearest ? "NEAREST" : "LINEAR";
    if (mip == MipFilter::Nearest) s += "_MIPMAP_NEAREST";
    if (mip == MipFilter::Linear) s += "_MIPMAP_LINEAR";
    return s;
}

}  // namespace specula
