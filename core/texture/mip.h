#pragma once
/// Mip pyramids the way GL on this machine builds them for an OSG texture,
/// and the power-of-two resize OSG applies to NPOT images first. Run once per
/// image in the prepare stage (core/texture/texture_convert.cpp).
#include <vector>

#include "core/texture/texture.h"

namespace specula {

/// The next level down: max(1, w/2) x max(1, h/2) (GL's floor sizes), each
/// texel a bilinear, clamp-to-edge sample of `src` at the texel's centre.
/// That is what Mesa's glGenerateMipmap does (gallium's util_gen_mipmap
/// blits each level with a linear filter), and OSG asks GL for its mipmaps
/// when an image brings none. For even sizes it is the exact 2x2 box.
TextureLevel reduceLevel(const TextureLevel& src);

/// Appends reduced levels to `levels` (which holds level 0) down to 1x1.
void buildMipChain(std::vector<TextureLevel>& levels);

/// `src` resampled to w x h as gluScaleImage does it (OSG's
/// Image::scaleImage, used to resize NPOT images to a power of two when the
/// texture's ResizeNonPowerOfTwoHint is on, OSG's default): each output texel
/// averages the source box it covers, one source texel wide when enlarging,
/// with indices wrapping around the image as GLU's scale_internal does.
TextureLevel scaleLevelLikeGlu(const TextureLevel& src, int width, int height);

}  // namespace specula
