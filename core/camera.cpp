#include "core/camera.h"

#include <cmath>

namespace specula {

namespace {
constexpr float kPi = 3.14159265358979323846f;
float radians(float deg) { return deg * kPi / 180.f; }
}  // namespace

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

PinholeCamera::PinholeCamera(const CameraDef& def, int width, int height)
    : m_eye(def.eye), m_width(width), m_height(height) {
    m_forward = normalize(def.center - def.eye);
    m_right = cross(m_forward, def.up);
    if (length(m_right) < 1e-12f) {
        // Up parallel to the view direction: pick any perpendicular axis.
        Vec3 alt = std::fabs(m_forward.z) < 0.9f ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
        m_right = cross(m_forward, alt);
    }
    m_right = normalize(m_right);
    m_up = cross(m_right, m_forward);
    m_tanHalfY = std::tan(radians(def.fovyDeg) * 0.5f);
    m_aspect = float(width) / float(height);
    m_pixelSpread = 2.f * m_tanHalfY / float(height);
    m_invWidth2 = 2.f / float(width);
    m_invHeight2 = 2.f / float(height);
    m_halfX = m_tanHalfY * m_aspect;
}

}  // namespace specula
