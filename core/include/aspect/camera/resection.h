#pragma once
// A photograph's camera from points picked on it and on the model (camera resection): the pose
// and focal length that put each surface point under its image point. The starting camera's
// pixel shape is kept and the principal point is the image's centre, so four points (eight
// equations, seven unknowns) are enough; the starting camera is the view's own, usually roughly
// right already.

#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/util/expected.h"

namespace aspect::camera {

struct Correspondence {
  Vec2 pixel;  // on the image, in pixels (x right, y down, (0.5, 0.5) the top-left pixel's centre)
  Vec3 world;  // on the surface
};

struct Resection {
  Camera camera;
  double rmsErrorPixels = 0.0;  // of the points, reprojected by the solved camera
  double worstErrorPixels = 0.0;
};

inline constexpr int kMinCorrespondences = 4;

// The camera (at `initial`'s size) that best fits the correspondences, in the least-squares
// sense over their pixel errors. Refused with fewer than four, with the surface points all on a
// line, and when no camera in front of every point fits.
Expected<Resection> solveCamera(const Camera& initial, std::span<const Correspondence> points);

// Picked points as JSON, a list of {"pixel": [x, y], "surface": [x, y, z]}; errors start with
// `sourceName` and name the point and the field. load() reads a file of at most 1 MiB.
Expected<std::vector<Correspondence>> parseCorrespondences(std::string_view text,
                                                           const std::string& sourceName);
Expected<std::vector<Correspondence>> loadCorrespondences(const std::filesystem::path& path);
std::string correspondencesToJson(std::span<const Correspondence> points);

}  // namespace aspect::camera
