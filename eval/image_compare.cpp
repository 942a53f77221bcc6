#include "eval/image_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace specula {

ImageError compareImages(const Image& test, const Image& reference) {
    if (test.width != reference.width || test.height != reference.height)
        throw Error("compare: image sizes differ (" + std::to_string(test.width) + "x" + std::to_string(test.height) +
                    " vs " + std::to_string(reference.width) + "x" + std::to_string(reference.height) + ")");
    ImageError e;
    double sum2 = 0;
    size_t over = 0;
    auto c01 = [](float v) { return std::isfinite(v) ? std::clamp(v, 0.f, 1.f) : 1.f; };
    for (size_t i = 0; i < test.pixels.size(); ++i) {
        const Vec3& a = test.pixels[i];
        const Vec3& b = reference.pixels[i];
        if (!isFinite(a)) ++e.nonFinite;
        double m = 0;
        for (int c = 0; c < 3; ++c) {
            double d = std::fabs(double(c01(a[c])) - double(c01(b[c])));
            sum2 += d * d;
            m = std::max(m, d);
        }
        e.maxError = std::max(e.maxError, m);
        if (m > 1.0 / 255.0 + 1e-9) ++over;
    }
    size_t n = std::max<size_t>(1, test.pixels.size());
    e.rmse = std::sqrt(sum2 / double(3 * n));
    e.psnr = e.rmse > 0 ? 20.0 * std::log10(1.0 / e.rmse) : std::numeric_limits<double>::infinity();
    e.fracOver1_255 = double(over) / double(n);
    return e;
}

}  // namespace specula

namespace specula {

const char* toString(ErrorMetric m) {
    switch (m) {
        case ErrorMetric::Rmse:
            return "rmse";
        case ErrorMetric::Psnr:
            return "psnr";
        case ErrorMetric::Ssim:
            return "ssim";
        case ErrorMetric::Flip:
            return "flip";
    }
    return "rmse";
}

ErrorMetric parseErrorMetric(const std::string& text, const std::string& who) {
    for (ErrorMetric m : {ErrorMetric::Rmse, ErrorMetric::Psnr, ErrorMetric::Ssim, ErrorMetric::Flip})
        if (text == toString(m)) return m;
    throw Error(who + ": '" + text + "' is not a metric (rmse, psnr, ssim or flip)");
}

double metricValue(const ImageError& e, ErrorMetric m) {
    switch (m) {
        case ErrorMetric::Rmse:
            return e.rmse;
        case ErrorMetric::Psnr:
            return e.psnr;
        case ErrorMetric::Ssim:
            return e.ssim;
        case ErrorMetric::Flip:
            return e.flip;
    }
    return e.rmse;
}

double metricCost(const ImageError& e, ErrorMetric m) {
    double v = metricValue(e, m);
    return m == ErrorMetric::Psnr || m == ErrorMetric::Ssim ? -v : v;
}

}  // namespace specula
