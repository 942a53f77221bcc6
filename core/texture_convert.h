#pragma once
/// Converts an osg::Texture2D (its image, wrap modes, filters and border
/// colour) into the tracer's Texture. Runs in the prepare stage.
#include "core/texture.h"

#include <osg/Texture2D>

#include <string>

namespace specula {

/// Throws specula::Error naming `where` and the image for images beyond the
/// `maxTexels` budget or in a layout that cannot be read.
Texture convertTexture(const osg::Texture2D& tex, const std::string& where, size_t maxTexels);

}  // namespace specula
