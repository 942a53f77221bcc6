#pragma once
/// A texture as the tracer samples it: the image converted once to linear
/// float RGBA (values as GL would see them, 0..1), the wrap mode per axis,
/// the border colour and the min/mag filters of the osg::Texture2D.
/// Mip levels live here too (level 0 is the image itself).
#include "core/vec.h"

#include <string>
#include <vector>

namespace specula {

enum class Wrap { Repeat, Mirror, Clamp, ClampToEdge, ClampToBorder };
enum class Filter { Nearest, Linear };

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<Vec4> texels;  // row-major, row 0 = t near 0 (GL's first row)
    const Vec4& at(int x, int y) const { return texels[size_t(y) * size_t(width) + size_t(x)]; }
};

struct Texture {
    std::string name;       // image file name, or "<embedded>"
    std::string format;     // "RGB8", "RGBA8", "L8", "LA16", "RGBA32F", ...
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    Filter magFilter = Filter::Linear;
    Filter minFilter = Filter::Linear;  // the level-0 part of the min filter
    bool minMipmapped = false;          // the texture's own min filter uses mips
    Vec4 borderColor{0, 0, 0, 0};
    std::vector<TextureLevel> levels;   // levels[0] always present

    int width() const { return levels.empty() ? 0 : levels[0].width; }
    int height() const { return levels.empty() ? 0 : levels[0].height; }

    /// Samples one level with the given filter and the texture's wrap modes.
    Vec4 sampleLevel(int level, Vec2 uv, Filter filter) const;
};

/// Maps an integer texel coordinate to [0, size) or -1 (border) per GL's wrap rules.
int wrapTexel(int i, int size, Wrap wrap);

}  // namespace specula
