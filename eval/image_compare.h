#pragma once
/// Image differences as a researcher reports them: RMSE, PSNR, maximum
/// error, and the share of pixels off by more than one 8-bit step. Values
/// are compared clamped to [0, 1], the range an 8-bit image shows.
#include <limits>
#include <string>

#include "core/base/image.h"

namespace specula {

struct ImageError {
    double rmse = 0;           // over all channels
    double psnr = 0;           // dB, peak 1; +inf for identical images
    double maxError = 0;       // largest channel difference
    double fracOver1_255 = 0;  // share of pixels with any channel off by > 1/255
    size_t nonFinite = 0;      // pixels with NaN or Inf in `test`
    // Perceptual figures (eval/perceptual.h), NaN where not computed.
    double ssim = std::numeric_limits<double>::quiet_NaN();  // mean SSIM, 1 for identical images
    double flip = std::numeric_limits<double>::quiet_NaN();  // mean LDR-FLIP, 0 for identical images
};

/// Compares `test` against `reference` (same size, else specula::Error).
ImageError compareImages(const Image& test, const Image& reference);

/// The figure a Pareto front is taken on (`--metric`).
enum class ErrorMetric { Rmse, Psnr, Ssim, Flip };
/// "rmse", "psnr", "ssim", "flip"; parseErrorMetric throws specula::Error naming `who` and the text.
const char* toString(ErrorMetric m);
ErrorMetric parseErrorMetric(const std::string& text, const std::string& who);
/// The metric's value of `e`, as a cost: lower is better (PSNR and SSIM negated;
/// an infinite PSNR is the best).
double metricCost(const ImageError& e, ErrorMetric m);
/// The metric's value as reported (PSNR and SSIM not negated).
double metricValue(const ImageError& e, ErrorMetric m);

}  // namespace specula
