#include "aspect/camera/image_alignment.h"

#include <cmath>
#include <numbers>
#include <string>

namespace aspect::camera {

Expected<Camera> aligned(const Camera& camera, const ImageAlignment& alignment) {
  if (alignment.isIdentity()) return camera;
  if (camera.orthographic())
    return Error{"an orthographic view's image cannot be aligned (give the camera instead)"};
  if (!(alignment.scale > 0.0) || !std::isfinite(alignment.scale) ||
      !alignment.offset.allFinite() || !std::isfinite(alignment.rotationDegrees))
    return Error{"an alignment's scale must be positive and its numbers finite"};
  // M moves image points: about the centre c, scale and turn (counter-clockwise on screen is
  // clockwise in y-down pixels), then shift. A surface point the camera put at q is now under
  // the moved image's pixel M q, so the new camera is M P.
  const double angle = -alignment.rotationDegrees * std::numbers::pi / 180.0;
  const double c = std::cos(angle) * alignment.scale, s = std::sin(angle) * alignment.scale;
  const Vec2 centre(0.5 * camera.width(), 0.5 * camera.height());
  Mat3 M;
  M << c, -s, 0, s, c, 0, 0, 0, 1;
  const Vec2 shift = centre + alignment.offset - M.topLeftCorner<2, 2>() * centre;
  M.topRightCorner<2, 1>() = shift;
  Mat34 P;
  P.leftCols<3>() = camera.K() * camera.cameraFromWorldRotation();
  P.col(3) = camera.K() * camera.cameraFromWorldTranslation();
  auto moved = Camera::fromP(M * P, camera.width(), camera.height());
  if (!moved)
    return Error{"the aligned camera is not one Aspect can trace (" + moved.error().message + ")"};
  return moved;
}

}  // namespace aspect::camera
