#pragma once
// Fixture: a scene header allowed to include OSG (extraction).
#include <osg/Node>
