#include "viewport/orbit_camera.h"

#include <algorithm>
#include <cmath>

#include "aspect/util/check.h"

namespace aspect::editor {
namespace {

constexpr double kMaxPitch = 89.5 * kPi / 180.0;
constexpr double kFrameMargin = 1.15;

double wrapAngle(double a) {
  return std::remainder(a, 2.0 * kPi);
}

double radiusOf(const Bounds3& bounds) {
  return bounds.empty() || !(bounds.diagonal() > 0.0) ? 1.0 : 0.5 * bounds.diagonal();
}

}  // namespace

Vec3 OrbitCamera::towardEye() const {
  return Vec3(std::sin(yaw_) * std::cos(pitch_), std::sin(pitch_),
              std::cos(yaw_) * std::cos(pitch_));
}

Vec3 OrbitCamera::eye() const {
  return locked_ ? locked_->position() : Vec3(pivot_ + distance_ * towardEye());
}

void OrbitCamera::unlock() {
  if (!locked_) return;
  // Keep the eye and the direction; the roll goes (a turntable has none).
  const Vec3 forward = locked_->forward();
  const Vec3 position = locked_->position();
  pitch_ = std::clamp(std::asin(std::clamp(-forward.y(), -1.0, 1.0)), -kMaxPitch, kMaxPitch);
  yaw_ = std::atan2(-forward.x(), -forward.z());
  pivot_ = position - distance_ * towardEye();
  if (!locked_->orthographic())
    fovY_ = 2.0 * std::atan(0.5 * locked_->height() / locked_->K()(1, 1)) * 180.0 / kPi;
  locked_.reset();
}

void OrbitCamera::frame(const Bounds3& bounds) {
  unlock();
  pivot_ = bounds.empty() ? Vec3::Zero() : bounds.center();
  const double half = 0.5 * fovY_ * kPi / 180.0;
  // The viewport is usually wider than tall: the height decides.
  distance_ = kFrameMargin * radiusOf(bounds) / std::sin(half);
  modelRadius_ = radiusOf(bounds);
}

void OrbitCamera::orbit(double yaw, double pitch) {
  unlock();
  yaw_ = wrapAngle(yaw_ + yaw);
  pitch_ = std::clamp(pitch_ + pitch, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(double dx, double dy, int viewportHeight) {
  unlock();
  // World units per pixel at the pivot's depth.
  const double perPixel =
      2.0 * distance_ * std::tan(0.5 * fovY_ * kPi / 180.0) / std::max(1, viewportHeight);
  const Vec3 back = towardEye();
  const Vec3 right = Vec3::UnitY().cross(back).normalized();
  const Vec3 up = back.cross(right);
  pivot_ += perPixel * (-dx * right + dy * up);
}

void OrbitCamera::zoom(double factor) {
  unlock();
  // Between a thousandth and a million times the model's size away, whatever its size.
  distance_ = std::clamp(distance_ * factor, 1e-3 * modelRadius_, 1e6 * modelRadius_);
}

void OrbitCamera::lookAlong(Axis axis, const Bounds3& bounds) {
  unlock();
  switch (axis) {
    case Axis::Front:
      yaw_ = 0.0, pitch_ = 0.0;
      break;
    case Axis::Back:
      yaw_ = kPi, pitch_ = 0.0;
      break;
    case Axis::Right:
      yaw_ = 0.5 * kPi, pitch_ = 0.0;
      break;
    case Axis::Left:
      yaw_ = -0.5 * kPi, pitch_ = 0.0;
      break;
    case Axis::Top:
      yaw_ = 0.0, pitch_ = kMaxPitch;
      break;
    case Axis::Bottom:
      yaw_ = 0.0, pitch_ = -kMaxPitch;
      break;
  }
  frame(bounds);
}

void OrbitCamera::lock(const camera::Camera& camera, const Bounds3& bounds) {
  locked_ = camera;
  const Vec3 centre = bounds.empty() ? Vec3::Zero() : bounds.center();
  // Orbiting from a view turns about the model's centre, at the depth it has in the view.
  modelRadius_ = radiusOf(bounds);
  distance_ = std::max(1e-3 * modelRadius_, (centre - camera.position()).dot(camera.forward()));
  pivot_ = camera.position() + distance_ * camera.forward();
  // An orthographic view is shown from its direction in perspective: the viewport's camera is
  // always a pinhole.
  if (camera.orthographic()) unlock();
}

camera::Camera OrbitCamera::camera(int width, int height) const {
  width = std::clamp(width, 1, camera::kMaxImageSize);
  height = std::clamp(height, 1, camera::kMaxImageSize);
  if (locked_) return fittedInto(*locked_, width, height);
  auto c = camera::Camera::lookAt(eye(), pivot_, Vec3::UnitY(), fovY_, width, height);
  ASPECT_CHECK_MSG(c.ok(), c.ok() ? "" : c.error().message);
  return std::move(c).value();
}

OrbitCamera OrbitCamera::between(const OrbitCamera& a, const OrbitCamera& b, double t) {
  if (t >= 1.0) return b;
  OrbitCamera from = a, to = b;
  from.unlock();
  to.unlock();
  OrbitCamera c;  // unlocked
  c.pivot_ = from.pivot_ + t * (to.pivot_ - from.pivot_);
  c.distance_ = from.distance_ * std::pow(to.distance_ / from.distance_, t);
  c.yaw_ = wrapAngle(from.yaw_ + t * wrapAngle(to.yaw_ - from.yaw_));
  c.pitch_ = from.pitch_ + t * (to.pitch_ - from.pitch_);
  c.fovY_ = from.fovY_ + t * (to.fovY_ - from.fovY_);
  return c;
}

camera::Camera fittedInto(const camera::Camera& camera, int width, int height) {
  const double scale = std::min(double(width) / camera.width(), double(height) / camera.height());
  Mat3 K = camera.K();
  K.row(0) *= scale;
  K.row(1) *= scale;
  K(0, 2) += 0.5 * (width - scale * camera.width());
  K(1, 2) += 0.5 * (height - scale * camera.height());
  auto fitted = camera::Camera::fromKRt(K, camera.cameraFromWorldRotation(),
                                        camera.cameraFromWorldTranslation(), width, height);
  ASPECT_CHECK_MSG(fitted.ok(), fitted.ok() ? "" : fitted.error().message);
  return std::move(fitted).value();
}

}  // namespace aspect::editor
