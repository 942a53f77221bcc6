#include "core/render/camera.h"

#include <cmath>

namespace specula {

PinholeCamera::PinholeCamera(const CameraDef& def, int width, int height)
    : m_eye(def.eye), m_width(width), m_height(height) {
    cameraBasis(def, m_forward, m_right, m_up);
    m_tanHalfY = std::tan(radians(def.fovyDeg) * 0.5f);
    m_aspect = float(width) / float(height);
    m_pixelSpread = 2.f * m_tanHalfY / float(height);
    m_invWidth2 = 2.f / float(width);
    m_invHeight2 = 2.f / float(height);
    m_halfX = m_tanHalfY * m_aspect;
}

}  // namespace specula
