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
  // M moves the image over the picture the camera makes: its pixel p now lies over the point the
  // camera put at M p. So the new camera takes a surface point to M^-1 of where it was: M^-1 P.
  const double angle = -alignment.rotationDegrees * std::numbers::pi / 180.0;  // y runs down
  const double c = std::cos(angle) * alignment.scale, s = std::sin(angle) * alignment.scale;
  const Vec2 centre(0.5 * camera.width(), 0.5 * camera.height());
  Mat3 M;
  M << c, -s, 0, s, c, 0, 0, 0, 1;
  M.topRightCorner<2, 1>() = centre + alignment.offset - M.topLeftCorner<2, 2>() * centre;
  Mat34 P;
  P.leftCols<3>() = camera.K() * camera.cameraFromWorldRotation();
  P.col(3) = camera.K() * camera.cameraFromWorldTranslation();
  auto moved = Camera::fromP(M.inverse() * P, camera.width(), camera.height());
  if (!moved)
    return Error{"the aligned camera is not one Aspect can trace (" + moved.error().message + ")"};
  return moved;
}

}  // namespace aspect::camera
