#include "core/texture/mip.h"

#include <algorithm>
#include <cmath>

namespace specula {

namespace {

struct Tap {
    int index;
    float weight;
};

/// GLU scale_internal's box along one axis: which source texels output texel
/// j covers, and how much of each (normalised to sum 1).
std::vector<std::vector<Tap>> gluBoxTaps(int in, int out) {
    std::vector<std::vector<Tap>> taps(static_cast<size_t>(out));
    const float conv = float(in) / float(out);
    for (int j = 0; j < out; ++j) {
        const float x = conv * (float(j) + 0.5f);
        const float half = in > out ? conv * 0.5f : 0.5f;
        const float low = x - half, high = x + half;
        float pos = low, total = 0;
        int xi = int(std::floor(pos));
        while (pos < high) {
            float pct = high < float(xi + 1) ? high - pos : float(xi + 1) - pos;
            int idx = ((xi % in) + in) % in;
            taps[size_t(j)].push_back({idx, pct});
            total += pct;
            ++xi;
            pos = float(xi);
        }
        for (Tap& t : taps[size_t(j)]) t.weight /= total;
    }
    return taps;
}

}  // namespace

TextureLevel reduceLevel(const TextureLevel& src) {
    TextureLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.resize(size_t(dst.width) * size_t(dst.height));
    if (src.width == 2 * dst.width && src.height == 2 * dst.height) {
        // Exact halving: every sample sits at the centre of a 2x2 block
        // (a = b = 1/2 below), so it is the block's mean, summed in the same
        // order with the same weights as the general case, bit for bit.
        for (int y = 0; y < dst.height; ++y) {
            const Vec4* r0 = &src.texels[size_t(2 * y) * size_t(src.width)];
            const Vec4* r1 = r0 + src.width;
            Vec4* out = &dst.texels[size_t(y) * size_t(dst.width)];
            for (int x = 0; x < dst.width; ++x)
                out[x] = r0[2 * x] * 0.25f + r0[2 * x + 1] * 0.25f + r1[2 * x] * 0.25f + r1[2 * x + 1] * 0.25f;
        }
        return dst;
    }
    const float sx = float(src.width) / float(dst.width), sy = float(src.height) / float(dst.height);
    for (int y = 0; y < dst.height; ++y) {
        const float fv = (float(y) + 0.5f) * sy - 0.5f;
        const int y0 = int(std::floor(fv));
        const float b = fv - float(y0);
        const int ya = std::clamp(y0, 0, src.height - 1), yb = std::clamp(y0 + 1, 0, src.height - 1);
        for (int x = 0; x < dst.width; ++x) {
            const float fu = (float(x) + 0.5f) * sx - 0.5f;
            const int x0 = int(std::floor(fu));
            const float a = fu - float(x0);
            const int xa = std::clamp(x0, 0, src.width - 1), xb = std::clamp(x0 + 1, 0, src.width - 1);
            dst.texels[size_t(y) * size_t(dst.width) + size_t(x)] =
                src.at(xa, ya) * ((1 - a) * (1 - b)) + src.at(xb, ya) * (a * (1 - b)) + src.at(xa, yb) * ((1 - a) * b) +
                src.at(xb, yb) * (a * b);
        }
    }
    return dst;
}

void buildMipChain(std::vector<TextureLevel>& levels) {
    while (levels.back().width > 1 || levels.back().height > 1) levels.push_back(reduceLevel(levels.back()));
}

TextureLevel scaleLevelLikeGlu(const TextureLevel& src, int width, int height) {
    TextureLevel dst;
    dst.width = width;
    dst.height = height;
    dst.texels.resize(size_t(width) * size_t(height));
    const auto tx = gluBoxTaps(src.width, width), ty = gluBoxTaps(src.height, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            Vec4 sum{0, 0, 0, 0};
            for (const Tap& b : ty[size_t(y)])
                for (const Tap& a : tx[size_t(x)]) sum = sum + src.at(a.index, b.index) * (a.weight * b.weight);
            dst.texels[size_t(y) * size_t(width) + size_t(x)] = sum;
        }
    return dst;
}

}  // namespace specula
