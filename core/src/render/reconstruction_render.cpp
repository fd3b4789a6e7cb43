#include "aspect/render/reconstruction_render.h"

#include "aspect/render/supersampled_cast.h"

#include <algorithm>
#include <atomic>
#include <mutex>

namespace aspect::render {

std::optional<io::ImageRGBA> renderRadiance(const RadianceFunction& radiance,
                                            const raycast::RayScene& scene,
                                            const camera::Camera& camera,
                                            const ReconstructionRenderOptions& options,
                                            const ProgressCallback& progress,
                                            ReconstructionRenderStats* stats) {
  const int ss = clampSupersampling(camera, options.supersampling);
  const camera::Camera fine = fineCamera(camera, ss);
  std::atomic<long> hits{0}, holes{0};
  auto image = castSupersampled(
      scene, camera, ss,
      [&](int x, int y, const raycast::SurfaceHit& hit) {
        hits.fetch_add(1, std::memory_order_relaxed);
        const Vec3 outgoing = -fine.ray(x + 0.5, y + 0.5).direction;
        const auto colour = radiance(hit.ptex, outgoing);
        if (colour) return *colour;
        holes.fetch_add(1, std::memory_order_relaxed);
        return options.holeColour;
      },
      progress);
  if (image && stats) {
    stats->rays = long(fine.width()) * fine.height();
    stats->hits = hits;
    stats->holes = holes;
  }
  return image;
}

std::optional<io::ImageRGBA> renderReconstruction(const reconstruct::Reconstructor& reconstructor,
                                                  const raycast::RayScene& scene,
                                                  const camera::Camera& camera,
                                                  const ReconstructionRenderOptions& options,
                                                  const ProgressCallback& progress,
                                                  ReconstructionRenderStats* stats) {
  return renderRadiance(
      [&](const subd::PtexCoord& p, const Vec3& outgoing) {
        return reconstructor.radiance(p, outgoing, options.reconstruct);
      },
      scene, camera, options, progress, stats);
}

}  // namespace aspect::render
