#pragma once
/// The transform inspector: the selected osg::MatrixTransform or
/// osg::PositionAttitudeTransform (or the nearest one above the selected
/// node) as translation, rotation (Euler degrees about X, Y, Z, or axis and
/// angle) and scale fields. An edit goes to Session::applyTransformEdit as
/// a new local matrix; a refused value (NaN, a scale of 0) is shown with why.
#include <osg/Matrixd>
#include <osg/Transform>

#include "app/gui/app_state.h"
#include "app/gui/commands.h"

namespace specula::gui::transform_panel {

void draw(AppState& app, Commands& cmd);

/// The fields of transform `t` (a MatrixTransform: its matrix as scale,
/// rotation, translation; a PositionAttitudeTransform: its scale, attitude
/// and position, the pivot kept aside).
void fillFields(TransformFields& f, const osg::Transform& t);
/// The local matrix the fields stand for (not validated: NaN or a scale of 0
/// give a matrix Session::applyTransformEdit refuses).
osg::Matrixd fieldsMatrix(const TransformFields& f, const osg::Transform& t);
/// What the panel does with edited fields: a non-finite value or a scale of
/// 0 is refused here, named by field (AppState::transformError and the log);
/// else the fields' matrix is queued as an edit. False when refused.
bool submitFields(AppState& app, Commands& cmd, osg::Transform& t);

}  // namespace specula::gui::transform_panel
