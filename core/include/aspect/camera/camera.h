#pragma once
// A pinhole (or orthographic) camera as a value type: intrinsics K in pixels and the rigid
// transform cameraFromWorld (x_cam = R X + t, camera looks along +z, x right, y down: the
// photogrammetry convention). Pixel (0,0) is the top-left pixel with its centre at (0.5, 0.5).
// Orthographic cameras map x_cam to pixels affinely: pixel = K (x_cam.x, x_cam.y, 1).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::camera {

using Mat34 = Eigen::Matrix<double, 3, 4>;

// Images are at most this many pixels wide and high.
inline constexpr int kMaxImageSize = 16384;

// Every camera that validates makes finite rays that Embree's single-precision tracing accepts
// (it asserts that no origin or direction coordinate exceeds 1.8e18) and that stay well
// conditioned. The limits are far beyond any real view:
// the eye (or an orthographic view's centre) within this distance of the world origin; meshes
// stop at coordinates of 1e15.
inline constexpr double kMaxEyeDistance = 1e16;
// Perspective: the vertical field of view of a look-at, and each axis's of K or P, in degrees.
inline constexpr double kMinFovDegrees = 1e-3, kMaxFovDegrees = 179.0;
// Orthographic: the view's width and height in world units.
inline constexpr double kMinViewSize = 1e-20, kMaxViewSize = 1e16;
// K or P: the principal point within this many image widths (heights) of the image's centre,
// and the skew K[0][1] no larger than the focal length K[0][0].
inline constexpr double kMaxPrincipalPointOffset = 100.0;

struct CameraRay {
  Vec3 origin;
  Vec3 direction;  // unit length
};

class Camera {
 public:
  // Looks from `eye` at `target`; `up` fixes the roll; vertical field of view in degrees.
  static Expected<Camera> lookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                 double fovYDegrees, int width, int height);
  // Orthographic: `heightWorld` is the height of the view in world units.
  static Expected<Camera> orthographicLookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                             double heightWorld, int width, int height);
  // x = K (R X + t). R must be a rotation (orthonormal, det +1) within 1e-6 (it is then made
  // exactly orthonormal); K upper triangular with positive focal lengths (scaled so K(2,2) = 1).
  // Every form also keeps to the limits above.
  static Expected<Camera> fromKRt(const Mat3& K, const Mat3& R, const Vec3& t, int width,
                                  int height);
  // The paper's camera matrix, pixel ~ P [X 1]: decomposed into K [R | t] (RQ decomposition,
  // signs fixed so that K has a positive diagonal and det R = +1). Refuses a singular P.
  static Expected<Camera> fromP(const Mat34& P, int width, int height);

  // Parses camera JSON (DESIGN.md section 5); errors start with `sourceName` and name the field.
  // Unknown fields are refused (they are usually typos).
  static Expected<Camera> fromJson(const nlohmann::json& json, const std::string& sourceName);
  // A camera file (at most kCameraFileLimit bytes), or its text already in memory.
  static Expected<Camera> load(const std::filesystem::path& path);
  static Expected<Camera> parse(std::string_view text, const std::string& sourceName);
  // The eye/target/up form when the intrinsics allow it (square pixels, no skew, centred
  // principal point), otherwise K/R/t; fromJson reads it back to the same camera.
  nlohmann::json toJson() const;

  int width() const { return width_; }
  int height() const { return height_; }
  bool orthographic() const { return orthographic_; }
  const Mat3& K() const { return K_; }
  const Mat3& cameraFromWorldRotation() const { return R_; }
  const Vec3& cameraFromWorldTranslation() const { return t_; }
  Eigen::Isometry3d cameraFromWorld() const;
  Eigen::Isometry3d worldFromCamera() const;
  Vec3 position() const;  // the eye (for orthographic cameras, the centre of the view plane)
  Vec3 forward() const;   // world direction of the optical axis

  // The ray through continuous pixel coordinates (px, py); (i + 0.5, j + 0.5) is pixel (i, j)'s
  // centre.
  CameraRay ray(double px, double py) const;
  // Pixel coordinates of a world point and its depth along the optical axis; nullopt behind.
  std::optional<Vec2> project(const Vec3& world, double* depth = nullptr) const;

  // The same view at another resolution (intrinsics scaled); sizes in [1, kMaxImageSize].
  Camera resized(int width, int height) const;

 private:
  friend class CameraBuilder;
  Camera() = default;
  Mat3 K_ = Mat3::Identity(), Kinv_ = Mat3::Identity();
  Mat3 R_ = Mat3::Identity();
  Vec3 t_ = Vec3::Zero();
  int width_ = 0, height_ = 0;
  bool orthographic_ = false;
};

// A camera that frames `bounds` from a three-quarter view above, for quick pictures. Any bounds a
// mesh can have (coordinates within 1e15, however small) are framed; empty or non-finite bounds
// give a view of the unit sphere.
Camera framingCamera(const Bounds3& bounds, int width, int height);

}  // namespace aspect::camera
