#include "core/texture_convert.h"

#include "core/error.h"

#include <osg/Image>

namespace specula {

namespace {

Wrap toWrap(osg::Texture::WrapMode m) {
    switch (m) {
    case osg::Texture::MIRROR: return Wrap::Mirror;
    case osg::Texture::CLAMP: return Wrap::Clamp;
    case osg::Texture::CLAMP_TO_EDGE: return Wrap::ClampToEdge;
    case osg::Texture::CLAMP_TO_BORDER: return Wrap::ClampToBorder;
    default: return Wrap::Repeat;
    }
}

std::string formatName(const osg::Image& img) {
    std::string base;
    switch (img.getPixelFormat()) {
    case GL_RGB: base = "RGB"; break;
    case GL_BGR: base = "BGR"; break;
    case GL_RGBA: base = "RGBA"; break;
    case GL_BGRA: base = "BGRA"; break;
    case GL_LUMINANCE: base = "L"; break;
    case GL_LUMINANCE_ALPHA: base = "LA"; break;
    case GL_ALPHA: base = "A"; break;
    case GL_INTENSITY: base = "I"; break;
    default: base = "0x" + [&] {
        char b[16];
        std::snprintf(b, sizeof b, "%x", unsigned(img.getPixelFormat()));
        return std::string(b);
    }();
    }
    switch (img.getDataType()) {
    case GL_UNSIGNED_BYTE: return base + "8";
    case GL_UNSIGNED_SHORT: return base + "16";
    case GL_FLOAT: return base + "32F";
    case GL_HALF_FLOAT: return base + "16F";
    default: return base;
    }
}

}  // namespace

Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels) {
    const osg::Image* img = tex.getImage();
    if (!img) throw Error(where + ": texture without an image");
    Texture t;
    t.name = img->getFileName().empty() ? "<embedded>" : img->getFileName();
    t.format = formatName(*img);
    const int w = img->s(), h = img->t();
    if (w <= 0 || h <= 0 || !img->data())
        throw Error(where + ": texture image '" + t.name + "' has no pixels (was the file found?)");
    if (size_t(w) * size_t(h) > maxTexels)
        throw Error(where + ": texture image '" + t.name + "' is " + std::to_string(w) + "x" + std::to_string(h) +
                    ", beyond the budget of " + std::to_string(maxTexels) + " texels");
    t.wrapS = toWrap(tex.getWrap(osg::Texture::WRAP_S));
    t.wrapT = toWrap(tex.getWrap(osg::Texture::WRAP_T));
    const osg::Vec4& bc = tex.getBorderColor();
    t.borderColor = {float(bc.r()), float(bc.g()), float(bc.b()), float(bc.a())};
    auto mag = tex.getFilter(osg::Texture::MAG_FILTER);
    t.magFilter = mag == osg::Texture::NEAREST ? Filter::Nearest : Filter::Linear;
    auto min = tex.getFilter(osg::Texture::MIN_FILTER);
    t.minFilter = (min == osg::Texture::NEAREST || min == osg::Texture::NEAREST_MIPMAP_NEAREST ||
                   min == osg::Texture::NEAREST_MIPMAP_LINEAR)
                      ? Filter::Nearest
                      : Filter::Linear;
    t.minMipmapped = min != osg::Texture::NEAREST && min != osg::Texture::LINEAR;

    TextureLevel level;
    level.width = w;
    level.height = h;
    level.texels.resize(size_t(w) * size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            osg::Vec4 c = img->getColor(unsigned(x), unsigned(y));
            level.texels[size_t(y) * size_t(w) + size_t(x)] = {c.r(), c.g(), c.b(), c.a()};
        }
    t.levels.push_back(std::move(level));
    return t;
}

}  // namespace specula
