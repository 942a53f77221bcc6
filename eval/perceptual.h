#pragma once
/// Perceptual image differences, implemented from their papers
/// (docs/testing.md, "Perceptual error"):
///
/// - SSIM (Wang, Bovik, Sheikh, Simoncelli 2004): an 11x11 Gaussian window
///   of sigma 1.5, K1 = 0.01, K2 = 0.03, L = 1, per RGB channel on the
///   clamped values; the map is the mean of the three channel maps. 1 for
///   identical images, symmetric in its two arguments.
/// - LDR-FLIP (Andersson et al. 2020): sRGB -> linear -> YCxCz, contrast
///   sensitivity filters from the pixels per degree, Hunt-adjusted L*a*b*,
///   HyAB distance, colour redistribution (q_c 0.7, p_c 0.4, p_t 0.95),
///   edge and point features (q_f 0.5), error = colour^(1 - feature).
///   0 for identical images, in [0, 1].
///
/// Both take Specula's float images as the display shows them: each channel
/// clamped to [0, 1] (NaN and Inf as 1, as compareImages counts them), which
/// is the value an 8-bit PNG stores and a monitor shows as sRGB-encoded.
#include <vector>

#include "core/base/image.h"
#include "eval/image_compare.h"

namespace specula {

/// A per-pixel scalar map, row-major like Image.
struct ErrorMap {
    int width = 0, height = 0;
    std::vector<float> values;
    double mean() const;
};

struct SsimParams {
    int radius = 5;      // window 2r+1 = 11
    double sigma = 1.5;  // of the Gaussian window
    double k1 = 0.01, k2 = 0.03, range = 1;
};
/// SSIM of `a` against `b` (same size, else specula::Error), per pixel. At
/// the border the window is cut to the image and its weights renormalised,
/// so the map has the image's size (the paper's code crops the border).
ErrorMap ssimMap(const Image& a, const Image& b, const SsimParams& p = {});

struct FlipParams {
    /// Pixels per degree of visual angle: the paper's default 0.7 m from a
    /// 0.7 m wide 3840-pixel monitor, 3840 * pi / 180 = 67.02.
    double ppd = 67.0206;
    double qc = 0.7, pc = 0.4, pt = 0.95, qf = 0.5;
};
/// The number of pixels per degree of a monitor `widthMetres` wide with
/// `pixels` across, seen from `distanceMetres`.
double pixelsPerDegree(double distanceMetres, double widthMetres, int pixels);

/// LDR-FLIP of `test` against `reference` (same size), per pixel in [0, 1].
ErrorMap flipMap(const Image& test, const Image& reference, const FlipParams& p = {});

/// compareImages with `ssim` and `flip` filled in; the FLIP map goes to
/// `flipOut` when given.
ImageError compareImagesPerceptual(const Image& test, const Image& reference, ErrorMap* flipOut = nullptr);

/// The FLIP map as a picture: 0 black, through purple, red and orange, to
/// 1 pale yellow (five stops of a magma-like ramp, linearly interpolated;
/// the stops are heatStops()). The values are written as stored (no sRGB
/// encoding), so a PNG shows the ramp's colours.
Image heatMapImage(const ErrorMap& m);
/// The ramp's stops: value, colour.
std::vector<std::pair<float, Vec3>> heatStops();

/// Pieces of FLIP, for the tests and the docs.
namespace flip {
/// sRGB-encoded [0, 1] to linear, per channel (IEC 61966-2-1).
double srgbToLinear(double v);
/// Linear sRGB (D65) to CIE XYZ.
Vec3d linearRgbToXyz(const Vec3d& rgb);
/// XYZ to YCxCz (relative to the white of linear RGB (1, 1, 1)) and back.
Vec3d xyzToYcxcz(const Vec3d& xyz);
Vec3d ycxczToXyz(const Vec3d& ycc);
/// XYZ to CIE L*a*b* (same white).
Vec3d xyzToLab(const Vec3d& xyz);
/// Hunt adjustment: a*, b* scaled by L*/100.
Vec3d hunt(const Vec3d& lab);
/// |dL| + sqrt(da^2 + db^2).
double hyab(const Vec3d& x, const Vec3d& y);
/// The largest colour distance: HyAB of Hunt-adjusted pure green and blue.
double maxColourDistance();
/// The colour error in [0, 1] of a HyAB distance (power q_c, then the
/// two-segment remap at p_c * cmax onto [0, p_t] and [p_t, 1]).
double redistribute(double hyabDistance, const FlipParams& p = {});

/// A separable 2D filter: `terms` of (weight, 1D kernel) summed; each kernel
/// has 2r+1 taps, centre at r; a tap's 2D weight is weight * k[x] * k[y].
struct SeparableFilter {
    struct Term {
        double weight;
        std::vector<double> kx, ky;
    };
    std::vector<Term> terms;
    int radius() const;
    /// The 2D weight at offset (dx, dy).
    double at(int dx, int dy) const;
};
/// The contrast sensitivity filter of channel 0 (achromatic, on Y), 1 (red-
/// green, on Cx) or 2 (blue-yellow, on Cz), normalised to sum 1.
SeparableFilter csfFilter(int channel, double ppd);
/// The edge (first derivative of a Gaussian along x) or point (second
/// derivative) detector, positive weights normalised to sum 1 and negative
/// ones to -1. The y filter is its transpose.
SeparableFilter featureFilter(bool point, double ppd);
/// Convolves one channel with `f`; outside the image the image is mirrored
/// (sample -1 is sample 0, -2 is 1, ...).
std::vector<double> convolve(const std::vector<double>& img, int w, int h, const SeparableFilter& f);
}  // namespace flip

}  // namespace specula
