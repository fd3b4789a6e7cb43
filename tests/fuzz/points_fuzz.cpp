// Picked points JSON (aspect add-view/set --points): points that load either solve a camera that
// is finite and within Aspect's limits, with finite errors, or are refused by name.

#include <cmath>

#include "aspect/camera/resection.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {

bool pointsTarget(Bytes input) {
  constexpr const char* kName = "fuzz.points.json";
  auto points = camera::parseCorrespondences(asText(input), kName);
  if (!points) return refused(points.error(), kName);
  static const camera::Camera start =
      camera::Camera::lookAt(Vec3(2, 1.5, 3), Vec3(0, 0, 0), Vec3::UnitY(), 40.0, 64, 48).value();
  auto solved = camera::solveCamera(start, *points);
  if (!solved) return false;  // a refusal says why; the file is named by the caller
  ASPECT_CHECK(std::isfinite(solved->rmsErrorPixels) && std::isfinite(solved->worstErrorPixels));
  ASPECT_CHECK(solved->camera.K().allFinite() && solved->camera.position().allFinite());
  const camera::CameraRay ray = solved->camera.ray(32, 24);
  ASPECT_CHECK(ray.origin.allFinite() && std::abs(ray.direction.norm() - 1.0) < 1e-9);
  return true;
}

}  // namespace aspect::fuzz
