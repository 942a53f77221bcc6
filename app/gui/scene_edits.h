#pragma once
/// The workbench's graph edits live in the engine (core/scene/graph_edits.h),
/// shared with the Python module; named here in the workbench's namespace.
#include "core/scene/graph_edits.h"

namespace specula::gui {

using specula::addLight;
using specula::addMaterial;
using specula::countTriangles;
using specula::effectiveMaterial;
using specula::findLights;
using specula::kMaxGlLights;
using specula::lightEnabledAtRoot;
using specula::LightNode;
using specula::MaterialSlot;
using specula::photorealismKey;
using specula::removeLight;
using specula::removePhotorealismValue;
using specula::saveSceneAtomic;
using specula::setLightEnabledAtRoot;
using specula::setPhotorealismValue;
using specula::TransformEdit;
using specula::TransformParts;

}  // namespace specula::gui
