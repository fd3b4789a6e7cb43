#include "camera_args.h"

#include <cstdio>

#include "aspect/camera/image_alignment.h"
#include "aspect/camera/resection.h"
#include "cli_support.h"

namespace aspect::cli {

void addCameraFitOptions(CLI::App& command, CameraFitArgs& args) {
  command
      .add_option("--offset", args.offset,
                  "Move the image over the model by X,Y pixels (x right, y down): the camera "
                  "changes to match, the image stays as drawn")
      ->expected(2)
      ->delimiter(',');
  command.add_option("--scale", args.scale, "Scale the image over the model about its centre")
      ->check(CLI::Range(1e-3, 1e3));
  command
      .add_option("--rotation", args.rotationDegrees,
                  "Turn the image over the model about its centre, degrees counter-clockwise")
      ->check(CLI::Range(-360.0, 360.0));
  command.add_option("--points", args.points,
                     "Solve the camera from four or more points picked on the image and on the "
                     "surface: JSON [{\"pixel\": [x, y], \"surface\": [x, y, z]}, ...]");
}

camera::Camera fittedCamera(const camera::Camera& start, const CameraFitArgs& args) {
  camera::ImageAlignment alignment;
  if (!args.offset.empty()) alignment.offset = Vec2(args.offset[0], args.offset[1]);
  alignment.scale = args.scale;
  alignment.rotationDegrees = args.rotationDegrees;
  auto aligned = camera::aligned(start, alignment);
  if (!aligned) throw BadInput{"cannot align the image: " + aligned.error().message};
  if (args.points.empty()) return *aligned;
  const std::vector<camera::Correspondence> points =
      orBadInput(camera::loadCorrespondences(args.points));
  auto solved = camera::solveCamera(*aligned, points);
  if (!solved) throw BadInput{args.points + ": " + solved.error().message};
  std::printf("camera solved from %zu points: %.2f pixels RMS, %.2f at worst\n", points.size(),
              solved->rmsErrorPixels, solved->worstErrorPixels);
  return solved->camera;
}

}  // namespace aspect::cli
