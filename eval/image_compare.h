#pragma once
/// Image differences as a researcher reports them: RMSE, PSNR, maximum
/// error, and the share of pixels off by more than one 8-bit step. Values
/// are compared clamped to [0, 1], the range an 8-bit image shows.
#include "core/base/image.h"

namespace specula {

struct ImageError {
    double rmse = 0;           // over all channels
    double psnr = 0;           // dB, peak 1; +inf for identical images
    double maxError = 0;       // largest channel difference
    double fracOver1_255 = 0;  // share of pixels with any channel off by > 1/255
    size_t nonFinite = 0;      // pixels with NaN or Inf in `test`
};

/// Compares `test` against `reference` (same size, else specula::Error).
ImageError compareImages(const Image& test, const Image& reference);

}  // namespace specula
