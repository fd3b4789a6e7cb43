#pragma once
// What add-view and set share to fit a view's camera to its image: an alignment (the image moved
// over the model, camera/image_alignment.h) and points picked on the image and on the surface
// (camera/resection.h), applied to the camera the command starts from.

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "aspect/camera/camera.h"

namespace aspect::cli {

struct CameraFitArgs {
  std::vector<double> offset;  // x, y pixels
  double scale = 1.0;
  double rotationDegrees = 0.0;
  std::string points;  // correspondences JSON
  bool given() const {
    return !offset.empty() || scale != 1.0 || rotationDegrees != 0.0 || !points.empty();
  }
};
void addCameraFitOptions(CLI::App& command, CameraFitArgs& args);

// `camera` aligned, then solved from the points (starting from the aligned camera); prints the
// solve's error. Throws BadInput naming what does not fit.
camera::Camera fittedCamera(const camera::Camera& camera, const CameraFitArgs& args);

}  // namespace aspect::cli
