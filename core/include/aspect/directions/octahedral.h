#pragma once
// Unit vectors in 32 bits: the octahedral map (Meyer et al. 2010, "On floating-point normal
// vectors"), 16 bits per axis. The worst-case angular error is below 1e-4 rad, far under a pixel
// of any camera Aspect accepts, so samples can store absolute directions in 4 bytes.

#include <cstdint>

#include "aspect/util/math.h"

namespace aspect::directions {

// `direction` need not be unit length (it is normalised); it must be finite and non-zero.
uint32_t encodeOctahedral(const Vec3& direction);
Vec3 decodeOctahedral(uint32_t code);  // unit length

}  // namespace aspect::directions
