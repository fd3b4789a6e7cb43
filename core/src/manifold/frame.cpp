#include "aspect/manifold/frame.h"

#include <algorithm>

namespace aspect::manifold {

bool Frame::fromNormalAndTangent(const Vec3& normal, const Vec3& dXds, Frame* out) {
  const double nn = normal.norm();
  if (!(nn > 0.0)) return false;
  const Vec3 n = normal / nn;
  Vec3 t = dXds - dXds.dot(n) * n;
  const double tn = t.norm();
  if (!(tn > 1e-300)) return false;
  out->N = n;
  out->T = t / tn;
  out->B = out->T.cross(out->N);
  return true;
}

Vec2 stereographic(const Frame& frame, const Vec3& direction) {
  const Vec3 l = frame.toLocal(direction);
  // The far pole (the inward normal) has no image; keep it finite rather than dividing by zero.
  const double denom = std::max(1.0 + l.y(), 1e-12);
  return {l.x() / denom, l.z() / denom};
}

Vec3 inverseStereographic(const Frame& frame, const Vec2& uv) {
  const double r2 = uv.squaredNorm();
  const Vec3 local(2.0 * uv.x(), 1.0 - r2, 2.0 * uv.y());
  return frame.toWorld(local / (1.0 + r2));
}

}  // namespace aspect::manifold
