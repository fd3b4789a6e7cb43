#include "aspect/render/reconstruction_render.h"

#include <algorithm>
#include <atomic>
#include <mutex>

namespace aspect::render {

std::optional<io::ImageRGBA> renderReconstruction(const reconstruct::Reconstructor& reconstructor,
                                                  const raycast::RayScene& scene,
                                                  const camera::Camera& camera,
                                                  const ReconstructionRenderOptions& options,
                                                  const ProgressCallback& progress,
                                                  ReconstructionRenderStats* stats) {
  const int ss =
      std::clamp(options.supersampling, 1,
                 std::max(1, camera::kMaxImageSize / std::max(camera.width(), camera.height())));
  const camera::Camera fine =
      ss == 1 ? camera : camera.resized(camera.width() * ss, camera.height() * ss);
  io::ImageRGBA image(camera.width(), camera.height());
  const double sampleWeight = 1.0 / (ss * ss);
  // Fine pixels of one coarse pixel may fall in different tiles: accumulate atomically.
  std::vector<std::atomic<float>> accum(size_t(image.width) * image.height * 4);
  for (auto& a : accum) a.store(0.0f, std::memory_order_relaxed);
  std::atomic<long> hits{0}, holes{0};
  std::mutex progressMutex;
  long donePixels = 0;
  const long totalPixels = long(fine.width()) * fine.height();
  std::atomic<bool> cancelled{false};

  const bool finished = scene.castImage(fine, [&](const raycast::TileHits& tile) {
    long tileHits = 0, tileHoles = 0;
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const auto& hit =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
        if (!hit) continue;
        ++tileHits;
        const Vec3 outgoing = -fine.ray(x + 0.5, y + 0.5).direction;
        const auto colour = reconstructor.radiance(hit->ptex, outgoing, options.reconstruct);
        if (!colour) ++tileHoles;
        const Vec3 c = colour ? *colour : options.holeColour;
        const size_t o = (size_t(y / ss) * image.width + x / ss) * 4;
        for (int k = 0; k < 3; ++k) accum[o + k].fetch_add(float(c[k] * sampleWeight));
        accum[o + 3].fetch_add(float(sampleWeight));
      }
    hits += tileHits;
    holes += tileHoles;
    if (progress) {
      std::lock_guard lock(progressMutex);
      donePixels += long(tile.rect.width()) * tile.rect.height();
      if (!cancelled && !progress(double(donePixels) / totalPixels)) cancelled = true;
    }
    return !cancelled.load();
  });
  if (!finished || cancelled) return std::nullopt;

  for (size_t i = 0; i < accum.size(); i += 4) {
    const float alpha = accum[i + 3].load();
    for (int k = 0; k < 3; ++k)
      image.pixels[i + k] = alpha > 0 ? accum[i + k].load() / alpha : 0.0f;
    image.pixels[i + 3] = std::min(alpha, 1.0f);
  }
  if (stats) {
    stats->rays = totalPixels;
    stats->hits = hits;
    stats->holes = holes;
  }
  return image;
}

}  // namespace aspect::render
