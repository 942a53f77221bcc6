#pragma once
/// The pinhole camera: the primary ray through each pixel centre.
#include "core/scene/home_camera.h"
#include "core/scene/scene.h"

namespace specula {

/// Precomputed ray generation for one image size.
class PinholeCamera {
public:
    PinholeCamera(const CameraDef& def, int width, int height);
    /// Unit direction through image point (px, py) in pixels, (0,0) the top-left corner.
    /// Inline, and multiplications only: this runs once per primary ray.
    Vec3 direction(float px, float py) const {
        const float sx = (px * m_invWidth2 - 1.f) * m_halfX;
        const float sy = (1.f - py * m_invHeight2) * m_tanHalfY;
        return normalizeByReciprocal(m_forward + m_right * sx + m_up * sy);
    }
    const Vec3& eye() const { return m_eye; }
    Vec3 forward() const { return m_forward; }
    /// The spread angle of one pixel (for ray cones): 2 tan(fovy/2) / height.
    float pixelSpread() const { return m_pixelSpread; }
    /// tan of half the vertical and the horizontal field of view: the frustum's slopes.
    float tanHalfY() const { return m_tanHalfY; }
    float tanHalfX() const { return m_halfX; }
    /// The world-space view matrix, row-major, that maps world to eye space.
    void viewBasis(Vec3& right, Vec3& up, Vec3& back) const {
        right = m_right;
        up = m_up;
        back = -m_forward;
    }

private:
    Vec3 m_eye, m_forward, m_right, m_up;
    float m_tanHalfY = 0, m_aspect = 1, m_pixelSpread = 0;
    float m_invWidth2 = 2, m_invHeight2 = 2, m_halfX = 0;  // 2 / width, 2 / height, tan(fovx / 2)
    int m_width = 1, m_height = 1;
};

}  // namespace specula
