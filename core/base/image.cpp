#include "core/base/image.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/base/error.h"

namespace specula {

namespace fs = std::filesystem;

uint8_t toByte(float v) {
    if (!(v > 0.f)) return 0;  // also NaN
    if (v >= 1.f) return 255;
    return uint8_t(std::lround(v * 255.f));
}

std::vector<uint8_t> toRGB8(const Image& img) {
    std::vector<uint8_t> out(img.pixels.size() * 3);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        out[3 * i + 0] = toByte(img.pixels[i].x);
        out[3 * i + 1] = toByte(img.pixels[i].y);
        out[3 * i + 2] = toByte(img.pixels[i].z);
    }
    return out;
}

namespace {

/// A temporary name beside `path` that keeps its extension (OIIO picks the
/// writer by extension) and is unique to this process.
std::string tempNameFor(const std::string& path) {
    fs::path p(path);
    std::string name = "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + p.extension().string();
    return (p.parent_path() / name).string();
}

void checkWritableTarget(const std::string& path) {
    fs::path p(path);
    fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(path + ": cannot write: folder '" + dir.string() + "' does not exist");
    if (fs::is_directory(p, ec)) throw Error(path + ": cannot write: it is a folder");
}

void commitTemp(const std::string& tmp, const std::string& path) {
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        int e = errno;
        std::remove(tmp.c_str());
        throw Error(path + ": cannot write: " + std::strerror(e));
    }
}

/// Writes `data` to a new file `tmp`; on any failure removes it and throws
/// an Error naming `path`.
void writeBytesChecked(const std::string& tmp, const std::string& path, const unsigned char* data, size_t size) {
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(path + ": cannot write: " + std::strerror(errno));
    size_t done = 0;
    while (done < size) {
        ssize_t n = ::write(fd, data + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            int e = n < 0 ? errno : EIO;
            ::close(fd);
            std::remove(tmp.c_str());
            throw Error(path + ": cannot write: " + std::strerror(e));
        }
        done += size_t(n);
    }
    if (::close(fd) != 0) {
        int e = errno;
        std::remove(tmp.c_str());
        throw Error(path + ": cannot write: " + std::strerror(e));
    }
}

}  // namespace

void checkImageOutputPath(const std::string& path) {
    checkWritableTarget(path);
    std::string ext = fs::path(path).extension().string();
    for (auto& c : ext) c = char(std::tolower(c));
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".tif" && ext != ".tiff" && ext != ".exr" &&
        ext != ".hdr")
        throw Error(path + ": cannot write: unknown image extension '" + ext + "' (use .png, .jpg, .tif or .exr)");
}

void checkTextOutputPath(const std::string& path) {
    checkWritableTarget(path);
}

void writeImage(const Image& img, const std::string& path) {
    checkImageOutputPath(path);
    std::string ext = fs::path(path).extension().string();
    for (auto& c : ext) c = char(std::tolower(c));
    bool isFloat = ext == ".exr" || ext == ".hdr";
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error(path + ": cannot write: no image writer for '" + ext + "': " + OIIO::geterror());
    std::string tmp = tempNameFor(path);
    OIIO::ImageSpec spec(img.width, img.height, 3, isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    // Encode into memory and write the bytes here, checking every write:
    // OIIO's PNG writer reports success when the disk fills (the truncated
    // file then replaced the old one) and its JPEG writer hangs
    // (tests/hardening_test.cpp, HardeningFaults).
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput memory(encoded);
    const bool inMemory = out->supports("ioproxy") && out->set_ioproxy(&memory);
    bool ok = out->open(tmp, spec);
    if (ok) {
        if (isFloat) {
            ok = out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data());
        } else {
            std::vector<uint8_t> bytes = toRGB8(img);
            ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
        }
        ok = out->close() && ok;
    }
    if (!ok) {
        std::string why = out->geterror();
        std::remove(tmp.c_str());
        throw Error(path + ": cannot write: " + (why.empty() ? std::string("write failed") : why));
    }
    if (inMemory) writeBytesChecked(tmp, path, encoded.data(), encoded.size());
    commitTemp(tmp, path);
}

Image readImage(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error(path + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || size_t(spec.width) * size_t(spec.height) > (size_t(1) << 28))
        throw Error(path + ": image size out of range");
    Image img(spec.width, spec.height);
    std::vector<float> buf(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, buf.data()))
        throw Error(path + ": cannot read image: " + in->geterror());
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        const float* p = &buf[i * size_t(spec.nchannels)];
        img.pixels[i] = spec.nchannels >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
    }
    return img;
}

void writeTextFileAtomic(const std::string& path, const std::string& text) {
    checkWritableTarget(path);
    std::string tmp = tempNameFor(path);
    {
        std::ofstream f(tmp, std::ios::binary);
        if (!f) throw Error(path + ": cannot write: " + std::strerror(errno));
        f << text;
        f.flush();
        if (!f) {
            f.close();
            std::remove(tmp.c_str());
            throw Error(path + ": cannot write: " + std::strerror(errno));
        }
    }
    commitTemp(tmp, path);
}

}  // namespace specula
