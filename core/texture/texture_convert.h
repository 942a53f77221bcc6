#pragma once
/// Converts an osg::Texture2D (its image, wrap modes, filters, LOD settings
/// and border colour) into the tracer's Texture. Runs in the prepare stage.
///
/// The image is read the way GL would receive it from OSG: every pixel
/// format (RGB, BGR, RGBA, BGRA, RED, RG, LUMINANCE, LUMINANCE_ALPHA, ALPHA),
/// every data type (8/16/32-bit signed and unsigned, half, float, double,
/// the packed 332/565/4444/5551/8888/1010102 types and their REV forms), the
/// S3TC/DXT1-5 compressed formats (decoded as Mesa does), row packing and
/// row length; then reduced to the texture's base internal format (GL 2.1
/// table 3.15) and stored in texel form (core/texture/texture.h). As OSG does by
/// default, NPOT images are resized to the nearest power of two when the
/// texture's ResizeNonPowerOfTwoHint is on. Images that bring their own mip
/// levels (DDS) keep them as given; others get a pyramid built as
/// glGenerateMipmap builds it (core/texture/mip.h).
#include <osg/Texture2D>
#include <string>
#include <vector>

#include "core/texture/texture.h"

namespace specula {

/// Throws specula::Error naming `where` and the image for images beyond the
/// `maxTexels` budget or in a layout that cannot be read.
Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels);

/// As above, but shares the pyramid of any texture in `converted` made from
/// the same osg::Image (same modified count, same conversion): an image used
/// by several Texture2D objects (other wraps or filters) is decoded and
/// mip-mapped once.
Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels,
                       const std::vector<Texture>& converted);

/// As above for any texture object's image `img` (a cube map's face), with
/// that texture's wrap modes, filters and LOD settings.
Texture convertTextureImage(const osg::Texture& tex, const osg::Image* img, const std::string& where, size_t maxTexels,
                            const std::vector<Texture>& converted);

}  // namespace specula
