#pragma once
// The local frame of seed section 4.2 and its stereographic projection of directions.

#include "aspect/util/math.h"

namespace aspect::manifold {

// At a surface point in a chart: T the normalised dX/ds made tangent, N the outward normal,
// B = T x N (the paper's order). (T, N, B) is right-handed.
struct Frame {
  Vec3 T = Vec3::UnitX();
  Vec3 N = Vec3::UnitY();
  Vec3 B = Vec3::UnitZ();

  // Builds the frame from the outward normal and the chart's s tangent; false if degenerate.
  static bool fromNormalAndTangent(const Vec3& normal, const Vec3& dXds, Frame* out);

  Vec3 toLocal(const Vec3& d) const { return {d.dot(T), d.dot(N), d.dot(B)}; }
  Vec3 toWorld(const Vec3& l) const { return l.x() * T + l.y() * N + l.z() * B; }
};

// Stereographic projection from the tip of the inward normal (y_c = 0, y_p = -1): a unit
// direction d (surface to eye) with frame coordinates (x, y, z) goes to (x, z) / (1 + y). The
// outward hemisphere lands in the unit disk; directions up to the far pole stay injective.
Vec2 stereographic(const Frame& frame, const Vec3& direction);
// The inverse: (u, v) -> (2u, 1 - u^2 - v^2, 2v) / (1 + u^2 + v^2) in frame coordinates.
Vec3 inverseStereographic(const Frame& frame, const Vec2& uv);

}  // namespace aspect::manifold
