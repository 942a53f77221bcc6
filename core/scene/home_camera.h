#pragma once
/// Where the camera is before the user moves it: OSG's home position, and
/// the user's override applied to it. Extraction sets the scene's camera with
/// these; the tracer's ray generation is core/render/camera.h.
#include "core/base/options.h"
#include "core/scene/scene.h"

namespace specula {

/// Degrees to radians in float, as the camera's field of view is given.
float radians(float deg);

/// OSG's home position for a bounding sphere (osgGA::StandardManipulator::
/// computeHomePosition with the viewer's default 30° vertical perspective):
/// the eye at centre - (0, dist, 0) with dist = r / sin(half the narrower
/// field of view), looking at the centre, Z up.
CameraDef homeCamera(Vec3 center, float radius, float aspect, float fovyDeg = 30.f);

/// The camera after applying the user's overrides (world coordinates) to
/// `base` (scene frame, whose world position is `origin`).
CameraDef applyOverride(const CameraDef& base, const CameraOverride& o, Vec3d origin = {});

/// The camera's unit basis: forward towards the centre, right and up
/// perpendicular to it (up replaced by another axis when it is parallel to
/// the view). The tracer's rays and extraction's view matrix both use it.
void cameraBasis(const CameraDef& def, Vec3& forward, Vec3& right, Vec3& up);

}  // namespace specula
