#pragma once
// Snapshot capture (seed section 6): an image and the camera it was taken or drawn from give one
// sample per covered pixel for each chart containing the surface point the pixel's centre ray
// hits first (so occluded surface gets nothing).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/manifold/atlas.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/samples/sample.h"
#include "aspect/util/progress.h"

namespace aspect::capture {

struct SnapshotOptions {
  // A pixel counts when its alpha (and the mask's first channel, if there is a mask) is at least
  // this: straight alpha from a drawing program or a matte, not a weight.
  float alphaThreshold = 0.5f;          // in [0, 1]
  const io::ImageRGBA* mask = nullptr;  // same size as the image
  std::string maskName;                 // the mask's file, for messages
  // Only the pixels inside (a stroke's latest dabs); an empty result is then no error.
  std::optional<raycast::PixelRect> region;
  // When set, receives each sample's pixel (y * width + x), in the samples' order.
  std::vector<uint32_t>* samplePixels = nullptr;
};

struct SnapshotStats {
  long pixels = 0;         // pixels of the image
  long countedPixels = 0;  // pixels the alpha and mask let through
  long hitPixels = 0;      // counted pixels whose ray hits the surface
  long samples = 0;        // samples written (about three per hit)
};

// Refuses, with `imageName` in the message: an image whose size differs from the camera's, a
// threshold outside [0, 1] (or NaN), a mask of another size (named by `maskName`), non-finite
// colours, an image with no counted pixel (all transparent or
// masked out), and a view in which no counted pixel sees the surface. Returns the samples
// (nullopt-free: an empty result is an error) or, if cancelled, an error saying so.
Expected<std::vector<samples::Sample>> captureSnapshot(
    const manifold::Atlas& atlas, const raycast::RayScene& scene, const camera::Camera& camera,
    const io::ImageRGBA& image, samples::SourceId source, const std::string& imageName,
    const SnapshotOptions& options = {}, const ProgressCallback& progress = {},
    SnapshotStats* stats = nullptr);

}  // namespace aspect::capture
