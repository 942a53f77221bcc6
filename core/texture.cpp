#include "core/texture.h"

#include <algorithm>
#include <cmath>

namespace specula {

int wrapTexel(int i, int size, Wrap wrap) {
    switch (wrap) {
    case Wrap::Repeat: {
        int m = i % size;
        return m < 0 ? m + size : m;
    }
    case Wrap::Mirror: {
        // GL_MIRRORED_REPEAT: period 2*size, second half reversed.
        int period = 2 * size;
        int m = i % period;
        if (m < 0) m += period;
        return m < size ? m : period - 1 - m;
    }
    case Wrap::ClampToEdge:
    case Wrap::Clamp:
        // GL_CLAMP blends with the border when filtering linearly at the
        // edge; handled in sampleLevel. Texel lookup itself clamps.
        return std::clamp(i, 0, size - 1);
    case Wrap::ClampToBorder:
        return (i < 0 || i >= size) ? -1 : i;
    }
    return 0;
}

namespace {

Vec4 fetch(const Texture& tex, const TextureLevel& lv, int x, int y) {
    int sx = wrapTexel(x, lv.width, tex.wrapS);
    int sy = wrapTexel(y, lv.height, tex.wrapT);
    // GL_CLAMP: coordinates clamp to [0,1], so a linear filter reaches half a
    // texel into the border; texels outside [0,size) are the border colour.
    if (tex.wrapS == Wrap::Clamp && (x < 0 || x >= lv.width)) sx = -1;
    if (tex.wrapT == Wrap::Clamp && (y < 0 || y >= lv.height)) sy = -1;
    if (sx < 0 || sy < 0) return tex.borderColor;
    return lv.at(sx, sy);
}

float clampCoord(float c, Wrap w, int size) {
    // GL clamps s to [0,1] for CLAMP, to [1/2N, 1-1/2N] for CLAMP_TO_EDGE,
    // and to [-1/2N, 1+1/2N] for CLAMP_TO_BORDER before filtering.
    float half = 0.5f / float(size);
    switch (w) {
    case Wrap::Clamp: return std::clamp(c, 0.f, 1.f);
    case Wrap::ClampToEdge: return std::clamp(c, half, 1.f - half);
    case Wrap::ClampToBorder: return std::clamp(c, -half, 1.f + half);
    default: return c;
    }
}

}  // namespace

Vec4 Texture::sampleLevel(int level, Vec2 uv, Filter filter) const {
    const TextureLevel& lv = levels[size_t(std::clamp(level, 0, int(levels.size()) - 1))];
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return borderColor;
    float s = clampCoord(uv.x, wrapS, lv.width) * float(lv.width);
    float t = clampCoord(uv.y, wrapT, lv.height) * float(lv.height);
    // Keep huge repeat coordinates in int range; the texel pattern is periodic.
    if (std::fabs(s) > 1e7f) s = std::fmod(s, float(2 * lv.width));
    if (std::fabs(t) > 1e7f) t = std::fmod(t, float(2 * lv.height));
    if (filter == Filter::Nearest) {
        return fetch(*this, lv, int(std::floor(s)), int(std::floor(t)));
    }
    float fs = s - 0.5f, ft = t - 0.5f;
    int x0 = int(std::floor(fs)), y0 = int(std::floor(ft));
    float a = fs - float(x0), b = ft - float(y0);
    Vec4 c00 = fetch(*this, lv, x0, y0), c10 = fetch(*this, lv, x0 + 1, y0);
    Vec4 c01 = fetch(*this, lv, x0, y0 + 1), c11 = fetch(*this, lv, x0 + 1, y0 + 1);
    return c00 * ((1 - a) * (1 - b)) + c10 * (a * (1 - b)) + c01 * ((1 - a) * b) + c11 * (a * b);
}

}  // namespace specula
