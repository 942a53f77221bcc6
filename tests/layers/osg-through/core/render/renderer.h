#pragma once
// Fixture for the layer check: a renderer header that reaches OSG through a
// scene header that may include it. The checker must refuse it
// (tests/CMakeLists.txt, Layers.*).
#include "core/scene/extract.h"
