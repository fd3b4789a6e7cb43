#pragma once
// Lining an imported image up with the model. A scan seldom sits exactly where its view's camera
// says: moving, scaling or turning the image over the model is the same as changing the camera
// (its focal length, principal point and roll), so an aligned image is a view with a new camera
// and the image itself stays as it was drawn.

#include "aspect/camera/camera.h"
#include "aspect/util/expected.h"

namespace aspect::camera {

// How the image moves over the model, about the image's centre: shifted by `offset` pixels
// (x right, y down), scaled by `scale`, turned by `rotationDegrees` counter-clockwise as seen.
struct ImageAlignment {
  Vec2 offset = Vec2::Zero();
  double scale = 1.0;
  double rotationDegrees = 0.0;
  bool isIdentity() const {
    return offset == Vec2::Zero() && scale == 1.0 && rotationDegrees == 0.0;
  }
};

// The camera under which each pixel of the image shows the surface point it lies over once moved:
// seen through the new camera, with the image where it was, the model has moved the other way. Refused for an orthographic camera, a scale that is not positive and finite, and a
// result outside the cameras Aspect traces (camera.h's limits).
Expected<Camera> aligned(const Camera& camera, const ImageAlignment& alignment);

}  // namespace aspect::camera
