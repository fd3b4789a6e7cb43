// Camera JSON: a camera that loads must make rays Embree accepts, and must save (as a project's
// manifest stores it, Camera::toJson) to text that loads again as the same camera.

#include <nlohmann/json.hpp>

#include <cmath>

#include "aspect/camera/camera.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

constexpr const char* kName = "fuzz.camera.json";
// Embree asserts that no ray coordinate exceeds this (camera.h).
constexpr double kEmbreeLimit = 1.8e18;

void checkRays(const camera::Camera& c) {
  const double w = c.width(), h = c.height();
  for (const auto& [px, py] : {std::pair{0.0, 0.0}, {w, 0.0}, {0.0, h}, {w, h}, {w / 2, h / 2}}) {
    const camera::CameraRay r = c.ray(px, py);
    const std::string where =
        "the ray through (" + std::to_string(px) + ", " + std::to_string(py) + ")";
    ASPECT_CHECK_MSG(r.origin.allFinite() && r.direction.allFinite(), where + " is not finite");
    ASPECT_CHECK_MSG(r.origin.cwiseAbs().maxCoeff() < kEmbreeLimit, where + " starts too far");
    ASPECT_CHECK_MSG(std::abs(r.direction.norm() - 1.0) < 1e-9, where + " is not unit length");
  }
}

// |a - b| within `tolerance` of the larger of 1 and |b|, coefficient by coefficient.
template <class M>
bool near(const M& a, const M& b, double tolerance) {
  return (a - b).cwiseAbs().maxCoeff() <= tolerance * std::max(1.0, b.cwiseAbs().maxCoeff());
}

void checkRoundTrip(const camera::Camera& c) {
  const std::string text = c.toJson().dump();
  auto back = camera::Camera::parse(text, "saved camera");
  ASPECT_CHECK_MSG(back.ok(), "a loaded camera saves to JSON that does not load (" + text +
                                  "): " + back.error().message);
  ASPECT_CHECK_EQ(back->width(), c.width());
  ASPECT_CHECK_EQ(back->height(), c.height());
  ASPECT_CHECK_EQ(back->orthographic(), c.orthographic());
  ASPECT_CHECK_MSG(near(back->K(), c.K(), 1e-6), "K changed in " + text);
  ASPECT_CHECK_MSG(near(back->cameraFromWorldRotation(), c.cameraFromWorldRotation(), 1e-6),
                   "R changed in " + text);
  ASPECT_CHECK_MSG(near(back->position(), c.position(), 1e-6), "the eye moved in " + text);
}

}  // namespace

bool cameraTarget(Bytes input) {
  auto c = camera::Camera::parse(asText(input), kName);
  if (!c) return refused(c.error(), kName);
  checkRays(*c);
  checkRoundTrip(*c);
  return true;
}

}  // namespace aspect::fuzz
