#pragma once
// The reference renderer: every pixel's ray cast onto the surface and the emitted-light function
// reconstructed there toward the eye (seed section 5). Slow and exact; the interactive preview
// bakes textures instead.

#include <functional>
#include <optional>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/util/progress.h"

namespace aspect::render {

struct ReconstructionRenderOptions {
  reconstruct::ReconstructOptions reconstruct;
  int supersampling = 1;  // rays per pixel along each axis; 1 reproduces an imported view's pixels
  // Where a ray hits surface that no sample describes (a hole), this linear colour is drawn.
  Vec3 holeColour = Vec3(0.5, 0.0, 0.5);
};

struct ReconstructionRenderStats {
  long rays = 0;
  long hits = 0;
  long holes = 0;  // hits with no samples near them
};

// The emitted light of a surface point toward a direction (unit, surface to eye); nullopt where
// nothing is known. Called concurrently. LWR and the image representation both answer it.
using RadianceFunction = std::function<std::optional<Vec3>(const subd::PtexCoord&, const Vec3&)>;

// RGBA, linear; alpha is the fraction of the pixel the surface covers (holes included). Returns
// nullopt if cancelled. options.reconstruct is not used: `radiance` has its own settings.
std::optional<io::ImageRGBA> renderRadiance(const RadianceFunction& radiance,
                                            const raycast::RayScene& scene,
                                            const camera::Camera& camera,
                                            const ReconstructionRenderOptions& options = {},
                                            const ProgressCallback& progress = {},
                                            ReconstructionRenderStats* stats = nullptr);

// renderRadiance with LWR at options.reconstruct.
std::optional<io::ImageRGBA> renderReconstruction(const reconstruct::Reconstructor& reconstructor,
                                                  const raycast::RayScene& scene,
                                                  const camera::Camera& camera,
                                                  const ReconstructionRenderOptions& options = {},
                                                  const ProgressCallback& progress = {},
                                                  ReconstructionRenderStats* stats = nullptr);

}  // namespace aspect::render
