#include "core/scene/home_camera.h"

#include <cmath>

namespace specula {

float radians(float deg) {
    constexpr float kPi = 3.14159265358979323846f;
    return deg * kPi / 180.f;
}

CameraDef homeCamera(Vec3 center, float radius, float aspect, float fovyDeg) {
    // StandardManipulator derives the distance from the projection frustum:
    // the half-angle of the narrower of the two fields of view.
    float tanHalfY = std::tan(radians(fovyDeg) * 0.5f);
    float tanHalfX = tanHalfY * aspect;
    float viewAngle = std::atan(std::fmin(tanHalfX, tanHalfY));
    float dist = radius > 0 ? radius / std::sin(viewAngle) : 1.f;
    CameraDef cam;
    cam.center = center;
    cam.eye = center - Vec3(0, dist, 0);
    cam.up = Vec3(0, 0, 1);
    cam.fovyDeg = fovyDeg;
    return cam;
}

CameraDef applyOverride(const CameraDef& base, const CameraOverride& o, Vec3d origin) {
    CameraDef c = base;
    if (o.eye) c.eye = (*o.eye - origin).toFloat();
    if (o.center) c.center = (*o.center - origin).toFloat();
    if (o.up) c.up = *o.up;
    if (o.fovyDeg) c.fovyDeg = *o.fovyDeg;
    return c;
}

void cameraBasis(const CameraDef& def, Vec3& forward, Vec3& right, Vec3& up) {
    forward = normalize(def.center - def.eye);
    right = cross(forward, def.up);
    if (length(right) < 1e-12f) {
        // Up parallel to the view direction: pick any perpendicular axis.
        Vec3 alt = std::fabs(forward.z) < 0.9f ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
        right = cross(forward, alt);
    }
    right = normalize(right);
    up = cross(right, forward);
}

}  // namespace specula
