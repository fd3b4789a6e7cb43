#pragma once
// The first picture a user sees: the limit surface ray cast from a camera, shaded, and coloured by
// chart, each pixel mixing its charts' colours by their blend weights so the overlaps show.

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/manifold/atlas.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/progress.h"

namespace aspect::render {

struct ChartImageOptions {
  int supersampling = 2;          // rays per pixel along each axis (antialiasing)
  bool showControlEdges = true;   // darken the images of the control mesh's edges
};

// A distinct, stable colour for a chart (linear RGB): hue from the chart id, lightness by kind.
Vec3 chartColour(const manifold::Atlas& atlas, int chart);

// RGBA, linear; alpha is the fraction of the pixel the surface covers. Returns nullopt if cancelled.
std::optional<io::ImageRGBA> renderChartImage(const manifold::Atlas& atlas,
                                              const raycast::RayScene& scene,
                                              const camera::Camera& camera,
                                              const ChartImageOptions& options = {},
                                              const ProgressCallback& progress = {});

}  // namespace aspect::render
