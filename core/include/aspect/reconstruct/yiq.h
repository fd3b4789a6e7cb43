#pragma once
// NTSC YIQ (FCC 1953 matrix): intensity Y and chroma I, Q, for reconstructing intensity from
// samples that point the right way and colour from samples nearest on the surface (seed
// section 5). Applied to linear RGB; the transform is linear, so it round-trips exactly.

#include "aspect/util/math.h"

namespace aspect::reconstruct {

Vec3 rgbToYiq(const Vec3& rgb);
Vec3 yiqToRgb(const Vec3& yiq);

}  // namespace aspect::reconstruct
