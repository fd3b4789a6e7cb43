#pragma once
// Small vector types shared by every module (Eigen fixed-size types).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace aspect {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3d;

inline constexpr double kPi = 3.14159265358979323846;

// An axis-aligned box; empty until a point is added.
struct Bounds3 {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  void add(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return !(min.x() <= max.x()); }
  Vec3 center() const { return 0.5 * (min + max); }
  Vec3 extent() const { return max - min; }
  double diagonal() const { return empty() ? 0.0 : extent().norm(); }
};

// Where single-precision geometry lives: world = origin + unit * local. With the origin at the
// model's centre and the unit a power of two near its size, float coordinates keep their
// precision wherever the model lies and whatever its size (at 10^6 from the origin a float's
// step is 0.06; a model 10^-9 across is below the sizes Embree resolves barycentrics at).
struct LocalFrame {
  Vec3 origin = Vec3::Zero();
  double unit = 1.0;  // a power of two, so scaling by it is exact

  // The frame for geometry within `bounds` (the identity for empty or non-finite bounds).
  static LocalFrame around(const Bounds3& bounds) {
    LocalFrame frame;
    const double size = bounds.diagonal();
    if (bounds.empty() || !bounds.center().allFinite() || !(size > 0.0) || !std::isfinite(size))
      return frame;
    frame.origin = bounds.center();
    frame.unit = std::exp2(std::round(std::log2(size)));
    return frame;
  }
  Vec3 toWorld(const Vec3& local) const { return origin + unit * local; }
  Vec3 toLocal(const Vec3& world) const { return (world - origin) / unit; }
};

}  // namespace aspect
