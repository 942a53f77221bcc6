#pragma once
// Fixture for the layer check: a base header that reaches up into the
// renderer. The checker must refuse it (tests/CMakeLists.txt, Layers.*).
#include "core/render/tracer.h"
