#pragma once
/// Embree device reuse (core/accel/embree_accel.cpp): an accelerator takes
/// the device the last released one left idle, when there is one, instead
/// of creating its own. A device serves one accelerator (and those sharing
/// its bottom levels) at a time, and its memory count starts at zero again,
/// so Accelerator::memoryBytes stays per accelerator.
#include <cstdint>

namespace specula {

/// How many Embree devices the process has created so far.
uint64_t embreeDevicesCreated();

}  // namespace specula
