// Fresnel reflectance at oblique angles (core/render/tracer.h): the exact formula's
// two polarisations and their mean, and Schlick's approximation, for light
// going into a denser medium (air to glass, air to water, water to glass) and
// out of one (glass to air, below the critical angle), against values
// computed independently of the engine.
//
// Where the expected values come from. The engine evaluates the cosine form
//   rs = (n1 cos i - n2 cos t) / (n1 cos i + n2 cos t),
//   rp = (n2 cos i - n1 cos t) / (n2 cos i + n1 cos t).
// The table below was computed in double precision from the sine and tangent
// forms of the same equations (Hecht, Optics, section 4.6.2), with the
// refraction angle t = asin(n1 / n2 sin i) by Snell's law:
//   Rs = (sin(i - t) / sin(i + t))^2,   Rp = (tan(i - t) / tan(i + t))^2,
// and Schlick's R = R0 + (1 - R0)(1 - cos c)^5, R0 = ((n1 - n2) / (n1 + n2))^2,
// c = i going into the denser medium and c = t coming out of it.
// One row by hand, air to glass at 45 degrees:
//   sin t = sin 45 / 1.5 = 0.471405, t = 28.1255 deg; i - t = 16.8745, i + t = 73.1255;
//   Rs = (0.290276 / 0.956943)^2 = 0.303337^2 = 0.092013;
//   Rp = (0.303337 / 3.296663)^2 = 0.092013^2 = 0.0084665;
//   R  = (Rs + Rp) / 2 = 0.050240;  Schlick: 0.04 + 0.96 (1 - 0.707107)^5 = 0.042069.
// And Schlick out of glass at 30 degrees: sin t = 1.5 sin 30 = 0.75,
//   cos t = 0.661438, 0.04 + 0.96 (1 - 0.661438)^5 = 0.044270.
// The test also recomputes every row from the sine and tangent forms, so a
// mistyped table entry fails too.
#include <gtest/gtest.h>

#include <cmath>

#include "core/render/tracer.h"

using namespace specula;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Row {
    double n1, n2, degrees;
    double rs, rp, schlick;
};

const Row kRows[] = {
    // air to glass
    {1.0, 1.5, 30, 0.057796105, 0.025249147, 0.040041437},
    {1.0, 1.5, 45, 0.092013363, 0.008466459, 0.042069273},
    {1.0, 1.5, 60, 0.176571488, 0.001801938, 0.070000000},
    {1.0, 1.5, 75, 0.399356027, 0.106765099, 0.254729884},
    {1.0, 1.5, 85, 0.732345479, 0.493253812, 0.648491718},
    // glass to air, below the critical angle of 41.81 degrees
    {1.5, 1.0, 20, 0.059063226, 0.024393811, 0.040054707},
    {1.5, 1.0, 30, 0.105772791, 0.004607543, 0.044270349},
    {1.5, 1.0, 40, 0.390518109, 0.100064300, 0.245583351},
    // air to water
    {1.0, 1.33, 30, 0.030488445, 0.011736471, 0.020101609},
    {1.0, 1.33, 45, 0.052306769, 0.002735998, 0.022171567},
    {1.0, 1.33, 60, 0.113897896, 0.004353302, 0.050682459},
    {1.0, 1.33, 80, 0.455190293, 0.238641900, 0.397653009},
    // water to glass
    {1.33, 1.5, 30, 0.005960044, 0.001840801, 0.003651493},
    {1.33, 1.5, 45, 0.011698989, 0.000136866, 0.005756200},
    {1.33, 1.5, 60, 0.033120548, 0.004053642, 0.034745720},
    {1.33, 1.5, 80, 0.270246948, 0.182070631, 0.387541065},
};

double rad(double deg) {
    return deg * kPi / 180;
}

/// The sine and tangent forms, in double, for the table's self-check.
void sineTangentForms(double n1, double n2, double deg, double& rs, double& rp, double& schlick) {
    const double i = rad(deg), t = std::asin(n1 / n2 * std::sin(i));
    rs = std::pow(std::sin(i - t) / std::sin(i + t), 2);
    rp = std::pow(std::tan(i - t) / std::tan(i + t), 2);
    const double r0 = std::pow((n1 - n2) / (n1 + n2), 2);
    schlick = r0 + (1 - r0) * std::pow(1 - std::cos(n1 <= n2 ? i : t), 5);
}

// Float evaluation against double references: a few 1e-7 of rounding.
constexpr double kTol = 2e-6;

}  // namespace

TEST(FresnelOblique, TheTableMatchesTheSineAndTangentForms) {
    for (const Row& r : kRows) {
        double rs, rp, sch;
        sineTangentForms(r.n1, r.n2, r.degrees, rs, rp, sch);
        EXPECT_NEAR(rs, r.rs, 1e-9) << r.n1 << "->" << r.n2 << " at " << r.degrees;
        EXPECT_NEAR(rp, r.rp, 1e-9) << r.n1 << "->" << r.n2 << " at " << r.degrees;
        EXPECT_NEAR(sch, r.schlick, 1e-9) << r.n1 << "->" << r.n2 << " at " << r.degrees;
    }
}

TEST(FresnelOblique, ExactBothPolarisationsAndTheirMean) {
    for (const Row& r : kRows) {
        const float cosI = float(std::cos(rad(r.degrees)));
        const FresnelPolarised f = fresnelExactPolarised(cosI, float(r.n1), float(r.n2));
        EXPECT_NEAR(f.s, r.rs, kTol) << "s-polarised, " << r.n1 << "->" << r.n2 << " at " << r.degrees;
        EXPECT_NEAR(f.p, r.rp, kTol) << "p-polarised, " << r.n1 << "->" << r.n2 << " at " << r.degrees;
        EXPECT_NEAR(fresnelExact(cosI, float(r.n1), float(r.n2)), 0.5 * (r.rs + r.rp), kTol)
            << "unpolarised, " << r.n1 << "->" << r.n2 << " at " << r.degrees;
    }
}

TEST(FresnelOblique, Schlick) {
    for (const Row& r : kRows) {
        const float cosI = float(std::cos(rad(r.degrees)));
        EXPECT_NEAR(fresnelSchlick(cosI, float(r.n1), float(r.n2)), r.schlick, kTol)
            << r.n1 << "->" << r.n2 << " at " << r.degrees;
    }
}

TEST(FresnelOblique, BrewstersAngleReflectsOnlyTheSPolarisation) {
    // tan(i_B) = n2 / n1: the reflected and refracted rays are perpendicular, so Rp = 0
    // while Rs = sin^2(i_B - t_B) stays clearly positive (t_B = 90 deg - i_B).
    for (auto [n1, n2] : {std::pair{1.0, 1.5}, {1.5, 1.0}, {1.0, 1.33}, {1.33, 1.5}}) {
        const double iB = std::atan(n2 / n1), tB = kPi / 2 - iB;
        const FresnelPolarised f = fresnelExactPolarised(float(std::cos(iB)), float(n1), float(n2));
        EXPECT_NEAR(f.p, 0.0, 1e-6) << n1 << "->" << n2;
        const double rs = std::pow(std::sin(iB - tB), 2);
        EXPECT_GT(rs, 0.005) << n1 << "->" << n2;
        EXPECT_NEAR(f.s, rs, kTol) << n1 << "->" << n2;
    }
}

TEST(FresnelOblique, TotalInternalReflectionIsOneForBothPolarisations) {
    const float cos50 = float(std::cos(rad(50)));  // beyond glass's critical angle of 41.8 degrees
    const FresnelPolarised f = fresnelExactPolarised(cos50, 1.5f, 1.f);
    EXPECT_EQ(f.s, 1.f);
    EXPECT_EQ(f.p, 1.f);
}
