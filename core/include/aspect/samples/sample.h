#pragma once
// A sample of the emitted-light function (seed section 5): which chart, where in its domain,
// the direction it was seen from, the colour seen, and where it came from.

#include <cstdint>

#include "aspect/directions/octahedral.h"
#include "aspect/util/math.h"

namespace aspect::samples {

// The view or paint layer a sample came from, so one source can be removed, replaced or
// re-weighted without recapturing the others.
using SourceId = uint16_t;

// 32 bytes: the paper's (chart, s, t, direction, colour) plus the source. The direction is
// absolute (world coordinates) and outgoing: from the surface point toward the eye. Colour is
// linear RGB.
struct Sample {
  uint32_t chart = 0;
  float s = 0.0f, t = 0.0f;
  uint32_t direction = 0;  // directions::encodeOctahedral
  float rgb[3] = {0.0f, 0.0f, 0.0f};
  SourceId source = 0;
  uint16_t reserved = 0;  // zero; keeps the layout explicit on disk

  Vec3 outgoing() const { return directions::decodeOctahedral(direction); }
  Vec3 colour() const { return {rgb[0], rgb[1], rgb[2]}; }
};
static_assert(sizeof(Sample) == 32, "Sample is 32 bytes on disk and in memory");

}  // namespace aspect::samples
