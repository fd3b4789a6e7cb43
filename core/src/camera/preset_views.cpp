#include "aspect/camera/preset_views.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aspect::camera {
namespace {

// The report's drawings are framed alike: every eye at one distance, the model filling 75% of
// the frame along its larger extent (examples/fish-views/README.md).
constexpr double kDistanceInHalfDiagonals = 2.4;
constexpr double kFill = 0.75;
constexpr double kTiltDegrees = 40.0;  // the "-up" and "-down" views' angle to the flank

struct Direction {
  const char* name;
  Vec3 towardEye;  // from the centre
  Vec3 up;
};

std::vector<Direction> directions() {
  const double tilt = kTiltDegrees * std::numbers::pi / 180.0;
  const double c = std::cos(tilt), s = std::sin(tilt);
  const Vec3 yUp = Vec3::UnitY();
  // "Left" and "right" are the model's own: facing +x with +y up, its right side faces +z. From
  // above, the left side is at the top of the picture and the nose points right.
  return {
      {"top", Vec3::UnitY(), -Vec3::UnitZ()}, {"front", Vec3::UnitX(), yUp},
      {"back", -Vec3::UnitX(), yUp},          {"left", -Vec3::UnitZ(), yUp},
      {"right", Vec3::UnitZ(), yUp},          {"left-up", Vec3(0, -s, -c), yUp},
      {"left-down", Vec3(0, s, -c), yUp},     {"right-up", Vec3(0, -s, c), yUp},
      {"right-down", Vec3(0, s, c), yUp},
  };
}

}  // namespace

const std::vector<std::string>& presetViewNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Direction& d : directions()) out.push_back(d.name);
    return out;
  }();
  return names;
}

std::vector<PresetView> presetViews(std::span<const float> xyz, const LocalFrame& frame, int width,
                                    int height) {
  // In the points' own frame until the cameras are made: precise anywhere and at any size.
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (size_t i = 0; i + 2 < xyz.size(); i += 3) {
    const Vec3 p(xyz[i], xyz[i + 1], xyz[i + 2]);
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!(lo.array() <= hi.array()).all()) return {};
  const Vec3 centre = 0.5 * (lo + hi);
  const double halfDiagonal = 0.5 * (hi - lo).norm();  // (a single point: 1)
  const double distance = kDistanceInHalfDiagonals * (halfDiagonal > 0.0 ? halfDiagonal : 1.0);
  const double aspect = double(width) / double(height);
  std::vector<PresetView> views;
  for (const Direction& d : directions()) {
    const Vec3 eye = centre + distance * d.towardEye;
    const Vec3 forward = -d.towardEye, right = forward.cross(d.up).normalized();
    const Vec3 down = forward.cross(right);
    // The widest angle any point needs, vertically or (over the aspect ratio) horizontally.
    double tanHalf = 1e-6;
    for (size_t i = 0; i + 2 < xyz.size(); i += 3) {
      const Vec3 q = Vec3(xyz[i], xyz[i + 1], xyz[i + 2]) - eye;
      const double z = q.dot(forward);
      if (!(z > 0.0)) continue;  // only a point behind the eye (never, at this distance)
      tanHalf = std::max({tanHalf, std::abs(q.dot(down)) / z / kFill,
                          std::abs(q.dot(right)) / z / (kFill * aspect)});
    }
    const double fov = std::clamp(2.0 * std::atan(tanHalf) * 180.0 / std::numbers::pi,
                                  kMinFovDegrees, kMaxFovDegrees);
    auto camera =
        Camera::lookAt(frame.toWorld(eye), frame.toWorld(centre), d.up, fov, width, height);
    if (camera) views.push_back({d.name, *camera});
  }
  return views;
}

}  // namespace aspect::camera
