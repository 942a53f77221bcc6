#pragma once
/// A texture as the tracer samples it (docs/rendering-model.md, section 6): the image
/// converted once to float texels as GL's texture unit sees them, its mip
/// pyramid (shared by every texture made from the same osg::Image), the wrap
/// mode per axis, the border colour, the min/mag filters, the LOD bias and
/// clamps of the osg::Texture2D, and GL's base internal format (which the
/// texture environment needs).
///
/// Texels are stored in GL's "texture source colour" form of their base
/// format: ALPHA (0,0,0,A), LUMINANCE (L,L,L,1), LUMINANCE_ALPHA (L,L,L,A),
/// INTENSITY (I,I,I,I), RGB (R,G,B,1), RGBA as is. Filtering works on that
/// form; applyTexEnv (core/render/texture_sampling.h) picks the components the GL
/// 2.1 table uses for the base format.
#include <memory>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace specula {

enum class Wrap { Repeat, Mirror, Clamp, ClampToEdge, ClampToBorder };
/// The within-level filter: GL's NEAREST or LINEAR.
enum class Filter { Nearest, Linear };
/// The between-level part of a minification filter: none (GL_NEAREST,
/// GL_LINEAR), nearest level (*_MIPMAP_NEAREST), blend of two (*_MIPMAP_LINEAR).
enum class MipFilter { None, Nearest, Linear };
/// GL 2.1's base internal formats (table 3.15).
enum class BaseFormat { Alpha, Luminance, LuminanceAlpha, Intensity, RGB, RGBA };

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<Vec4> texels;  // row-major, row 0 = t near 0 (GL's first row)
    const Vec4& at(int x, int y) const { return texels[size_t(y) * size_t(width) + size_t(x)]; }
};

/// The levels of one image, built once in the prepare stage.
struct MipPyramid {
    std::vector<TextureLevel> levels;  // levels[0] is the image; each next level half size (floor, >= 1)
    bool levelsFromImage = false;      // the image brought its own levels (DDS), used as given
    double buildSeconds = 0;           // decoding plus pyramid building
};

struct Texture {
    std::string name;    // image file name, or "<embedded>"
    std::string format;  // the image layout: "RGB8", "RGBA8", "L8", "LA16", "RGBA32F", "DXT1", ...
    BaseFormat baseFormat = BaseFormat::RGBA;
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    Filter magFilter = Filter::Linear;
    Filter minFilter = Filter::Linear;     // the within-level part of the min filter
    MipFilter minMip = MipFilter::Linear;  // the between-level part of the min filter
    Vec4 borderColor{0, 0, 0, 0};          // in texel form (clamped, converted to the base format)
    float lodBias = 0;                     // osg::Texture LOD bias, added to lambda
    /// osg::Texture's maximum anisotropy (EXT_texture_filter_anisotropic):
    /// above 1, GL filters a mip-mapped minification anisotropically with at
    /// most this many taps (--mip gl does too).
    float maxAnisotropy = 1;
    float minLod = -1000, maxLod = 1000;  // GL's lambda clamps
    int imageWidth = 0, imageHeight = 0;  // of the osg::Image; differs from width() when OSG resizes NPOT
    std::shared_ptr<const MipPyramid> pyramid;
    /// The osg::Image (and its modified count) the pyramid came from: only a
    /// key for sharing pyramids in the prepare stage, never dereferenced.
    const void* sourceImage = nullptr;
    unsigned sourceModifiedCount = 0;
    unsigned sourceConversion = 0;  // how the image was converted (base format, sRGB, resize)

    int width() const { return levelCount() ? level(0).width : 0; }
    int height() const { return levelCount() ? level(0).height : 0; }
    int levelCount() const { return pyramid ? int(pyramid->levels.size()) : 0; }
    const TextureLevel& level(int i) const { return pyramid->levels[size_t(i)]; }

    /// Samples one level (clamped to the pyramid) with `filter` and the
    /// texture's wrap modes and border colour, per GL 2.1 section 3.8.8.
    Vec4 sampleLevel(int level, Vec2 uv, Filter filter) const;

    /// GL 2.1 texture lookup at level of detail `lambda` (log2 of the
    /// footprint in level-0 texels): magnification filter when lambda <= c,
    /// else the minification filter made of `minWithin` and `mip`. The LOD
    /// bias and clamps are applied here. `levelOut` (optional) gets the
    /// finest level read.
    Vec4 sample(Vec2 uv, float lambda, Filter minWithin, MipFilter mip, int* levelOut = nullptr) const;
};

/// GL 2.1's coordinate wrap of s before filtering (REPEAT: fractional part;
/// MIRROR: mirrored fractional part, then clamped as CLAMP_TO_EDGE; CLAMP to
/// [0,1]; CLAMP_TO_EDGE to [1/2N, 1-1/2N]; CLAMP_TO_BORDER to [-1/2N, 1+1/2N]).
float wrapCoord(float s, Wrap wrap, int size);
/// Maps an integer texel index to [0, size), or -1 for a border texel.
int wrapTexel(int i, int size, Wrap wrap);

const char* toString(Wrap w);
const char* toString(BaseFormat f);
/// GL's name of a min filter: "NEAREST", "LINEAR_MIPMAP_NEAREST", ...
std::string minFilterName(Filter within, MipFilter mip);

}  // namespace specula
