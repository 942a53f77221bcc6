#pragma once
/// Small float vector types for the hot paths of the tracer. OSG's own
/// vectors stay at the scene-graph boundary (extraction); everything the
/// tracer touches per ray uses these.
#include <cmath>
#include <cstdint>

namespace specula {

struct Vec2 {
    float x = 0, y = 0;
    Vec2() = default;
    constexpr Vec2(float x_, float y_) : x(x_), y(y_) {}
};

struct Vec3 {
    float x = 0, y = 0, z = 0;
    Vec3() = default;
    constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
    constexpr explicit Vec3(float s) : x(s), y(s), z(s) {}
    float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

inline Vec3 operator+(Vec3 a, Vec3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator-(Vec3 a) {
    return {-a.x, -a.y, -a.z};
}
inline Vec3 operator*(Vec3 a, Vec3 b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
inline Vec3 operator*(Vec3 a, float s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(float s, Vec3 a) {
    return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator/(Vec3 a, float s) {
    return {a.x / s, a.y / s, a.z / s};
}
inline Vec3& operator+=(Vec3& a, Vec3 b) {
    a = a + b;
    return a;
}
inline Vec3& operator*=(Vec3& a, float s) {
    a = a * s;
    return a;
}
inline bool operator==(Vec3 a, Vec3 b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}
inline bool operator!=(Vec3 a, Vec3 b) {
    return !(a == b);
}

inline float dot(Vec3 a, Vec3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) {
    return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
    float l = length(a);
    return l > 0 ? a / l : a;
}
/// normalize() with one division and three multiplications instead of three
/// divisions (may differ from it in the last bit): for the per-ray hot paths.
inline Vec3 normalizeByReciprocal(Vec3 a) {
    float l = length(a);
    return l > 0 ? a * (1.f / l) : a;
}
inline bool isFinite(Vec3 a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
/// std::fmax's answer (a NaN argument gives the other one) without its
/// library call, which baseline x86-64 cannot inline.
inline float fmaxInline(float a, float b) {
    return (a >= b || b != b) ? a : b;
}
inline float maxComponent(Vec3 a) {
    return fmaxInline(a.x, fmaxInline(a.y, a.z));
}
inline Vec3 clamp01(Vec3 a) {
    auto c = [](float v) { return v < 0.f ? 0.f : (v > 1.f ? 1.f : v); };
    return {c(a.x), c(a.y), c(a.z)};
}
/// Mirror direction of d about the unit normal n (d points towards the surface).
inline Vec3 reflect(Vec3 d, Vec3 n) {
    return d - n * (2.f * dot(d, n));
}

/// A double-precision point, for world coordinates far from the origin: the
/// scene frame's origin (RenderScene::origin) and camera positions given by
/// the user. Converted to Vec3 only after the origin is subtracted.
struct Vec3d {
    double x = 0, y = 0, z = 0;
    Vec3d() = default;
    constexpr Vec3d(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
    constexpr Vec3d(Vec3 v) : x(v.x), y(v.y), z(v.z) {}  // exact
    /// Rounded to float: only for values of scene-frame size.
    Vec3 toFloat() const { return {float(x), float(y), float(z)}; }
};
inline Vec3d operator+(Vec3d a, Vec3d b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3d operator-(Vec3d a, Vec3d b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline bool operator==(Vec3d a, Vec3d b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}
inline bool operator!=(Vec3d a, Vec3d b) {
    return !(a == b);
}
inline double length(Vec3d a) {
    return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
}
inline bool isFinite(Vec3d a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

struct Vec4 {
    float x = 0, y = 0, z = 0, w = 0;
    Vec4() = default;
    constexpr Vec4(float x_, float y_, float z_, float w_) : x(x_), y(y_), z(z_), w(w_) {}
    constexpr Vec4(Vec3 v, float w_) : x(v.x), y(v.y), z(v.z), w(w_) {}
    Vec3 xyz() const { return {x, y, z}; }
};
inline Vec4 operator+(Vec4 a, Vec4 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w};
}
inline Vec4 operator*(Vec4 a, Vec4 b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z, a.w * b.w};
}
inline Vec4 operator*(Vec4 a, float s) {
    return {a.x * s, a.y * s, a.z * s, a.w * s};
}
inline bool operator==(Vec4 a, Vec4 b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w;
}

}  // namespace specula
