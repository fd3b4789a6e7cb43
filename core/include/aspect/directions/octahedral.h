#pragma once
// Unit vectors in 32 bits: the octahedral map (Meyer et al. 2010, "On floating-point normal
// vectors"), 16 bits per axis as snorm int16 (the square's u in the low half, v in the high;
// -1, 0 and 1 are exact, so the six axes round trip exactly).
// Encoding picks the best of the four codes around the exact point (their "precise" variant).
// The worst-case angular error is below 1e-4 rad, far under a pixel of any camera Aspect accepts,
// so samples can store absolute directions in 4 bytes. Measured: 4.31e-5 rad (0.0025 degrees)
// worst over 10^8 random directions, mean 2.1e-5; plain rounding would give 6.45e-5.
// encode(decode(code)) == code for every code the encoder makes.

#include <cstdint>

#include "aspect/util/math.h"

namespace aspect::directions {

// `direction` need not be unit length (it is normalised); it must be finite and non-zero.
uint32_t encodeOctahedral(const Vec3& direction);
Vec3 decodeOctahedral(uint32_t code);  // unit length, for any of the 2^32 codes

}  // namespace aspect::directions
