#pragma once
// What both renderers share: ray casting at ss x ss rays per pixel over tiles in parallel,
// colour accumulated per output pixel with its coverage, progress and cancellation. Shared by
// the renderers in render/ and scene/.

#include <functional>
#include <optional>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/progress.h"

namespace aspect::render {

// The supersampling factor the renderers use: at least 1, and never so large that the ray grid
// passes the largest image a camera can have.
int clampSupersampling(const camera::Camera& camera, int supersampling);

// The camera of the fine ray grid: `camera` at ss times its resolution.
camera::Camera fineCamera(const camera::Camera& camera, int ss);

// Shades one hit of the fine ray grid (pixel (x, y) of fineCamera()); called concurrently.
using ShadeHit = std::function<Vec3(int x, int y, const raycast::SurfaceHit& hit)>;

// Casts `camera` at `ss` x `ss` rays per pixel and returns linear RGBA with straight colour and
// alpha = the fraction of the pixel's rays that hit; nullopt if `progress` cancelled.
std::optional<io::ImageRGBA> castSupersampled(const raycast::RayScene& scene,
                                              const camera::Camera& camera, int ss,
                                              const ShadeHit& shade,
                                              const ProgressCallback& progress);

}  // namespace aspect::render
