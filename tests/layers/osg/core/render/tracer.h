#pragma once
// Fixture for the layer check: a tracer header that includes OSG. The checker
// must refuse it (tests/CMakeLists.txt, Layers.*).
#include <osg/Node>
