#pragma once
// The viewport's camera: a turntable around a pivot with +y up (the fish's and OBJ's up), the
// convention of Blender's default navigation: middle-drag (or Alt+left-drag) orbits,
// Shift+middle-drag pans, the wheel zooms toward the pivot, F frames the model, and the numeric
// keypad's 1, 3 and 7 (with Ctrl: the opposite side) look along the axes.
//
// A view's own camera (its principal point, roll, aspect) is kept exactly while the viewport
// shows that view (`locked`), fitted inside the viewport with bars where the aspects differ, so
// what the artist sees there is what the view's image covers; the first orbit, pan or zoom turns
// it into a turntable camera with the same eye and direction.

#include <optional>

#include "aspect/camera/camera.h"
#include "aspect/util/math.h"

namespace aspect::editor {

enum class Axis { Front, Back, Right, Left, Top, Bottom };

class OrbitCamera {
 public:
  // Looks at all of `bounds` from the current direction (from a three-quarter view at first).
  void frame(const Bounds3& bounds);
  // Turntable: yaw about +y through the pivot, pitch about the camera's right axis (held short of
  // the poles). Radians.
  void orbit(double yaw, double pitch);
  // Moves the eye and the pivot across the view, by pixels of a viewport `viewportHeight` tall
  // (the pivot follows the mouse).
  void pan(double dx, double dy, int viewportHeight);
  // Distance to the pivot times `factor` (< 1 nearer).
  void zoom(double factor);
  void lookAlong(Axis axis, const Bounds3& bounds);
  // Shows `camera` exactly (see the file comment); `bounds` sets the pivot's distance.
  void lock(const camera::Camera& camera, const Bounds3& bounds);
  bool locked() const { return locked_.has_value(); }

  // The camera for a viewport of width x height pixels.
  camera::Camera camera(int width, int height) const;
  Vec3 eye() const;
  const Vec3& pivot() const { return pivot_; }
  double distance() const { return distance_; }
  double yaw() const { return yaw_; }
  double pitch() const { return pitch_; }
  double fovYDegrees() const { return fovY_; }

  // The camera a fraction t of the way from a to b (eye and pivot straight, angles the short
  // way), for an animated move; t = 1 gives b exactly, locked or not.
  static OrbitCamera between(const OrbitCamera& a, const OrbitCamera& b, double t);

 private:
  void unlock();
  Vec3 towardEye() const;

  Vec3 pivot_ = Vec3::Zero();
  double distance_ = 5.0;
  double yaw_ = 35.0 * kPi / 180.0;    // 0: the eye on +z, looking at -z
  double pitch_ = 25.0 * kPi / 180.0;  // up from the horizon
  double fovY_ = 40.0;
  double modelRadius_ = 1.0;  // of the bounds last framed or locked to: the zoom's scale
  std::optional<camera::Camera> locked_;
};

// `camera` fitted inside a width x height viewport: the same rays through the middle of the
// viewport, scaled to fit and centred, with bars along the longer sides.
// `camera` must be a pinhole camera.
camera::Camera fittedInto(const camera::Camera& camera, int width, int height);

}  // namespace aspect::editor
