#pragma once
/// The float RGB image the tracer produces, its 8-bit form, and writing it
/// atomically (temporary file in the same folder, then rename) through
/// OpenImageIO: PNG, JPEG, TIFF, EXR (EXR keeps the float values).
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace specula {

struct Image {
    int width = 0, height = 0;
    std::vector<Vec3> pixels;  // row-major, row 0 at the top
    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h)) {}
    Vec3& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    const Vec3& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

/// The byte an 8-bit image stores for a channel value: round(clamp(v) * 255).
uint8_t toByte(float v);
std::vector<uint8_t> toRGB8(const Image& img);

/// Writes the image; the format follows the extension. Throws specula::Error
/// naming the path on any failure, leaving no partial file behind and any
/// existing file at `path` untouched.
void writeImage(const Image& img, const std::string& path);

/// Throws the specula::Error writeImage would throw for `path` before any
/// pixel exists (missing folder, a folder, an unknown extension), so a
/// front end can refuse a bad output path before spending a render on it.
void checkImageOutputPath(const std::string& path);
/// The same for writeTextFileAtomic (missing folder, a folder).
void checkTextOutputPath(const std::string& path);

/// Reads an image file into float RGB (for tests and comparisons).
Image readImage(const std::string& path);

/// Writes `text` to `path` atomically (temporary file, then rename).
void writeTextFileAtomic(const std::string& path, const std::string& text);

}  // namespace specula
