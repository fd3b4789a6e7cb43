#include "aspect/render/supersampled_cast.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <vector>

namespace aspect::render {

int clampSupersampling(const camera::Camera& camera, int supersampling) {
  return std::clamp(supersampling, 1,
                    std::max(1, camera::kMaxImageSize / std::max(camera.width(), camera.height())));
}

camera::Camera fineCamera(const camera::Camera& camera, int ss) {
  return ss == 1 ? camera : camera.resized(camera.width() * ss, camera.height() * ss);
}

std::optional<io::ImageRGBA> castSupersampled(const raycast::RayScene& scene,
                                              const camera::Camera& camera, int ss,
                                              const ShadeHit& shade,
                                              const ProgressCallback& progress) {
  const camera::Camera fine = fineCamera(camera, ss);
  io::ImageRGBA image(camera.width(), camera.height());
  const double sampleWeight = 1.0 / (ss * ss);
  // Tiles touch disjoint output pixels only when tile edges align with ss; accumulate per fine
  // ray into its output pixel atomically instead of assuming that.
  std::vector<std::atomic<float>> accum(size_t(image.width) * image.height * 4);
  for (auto& a : accum) a.store(0.0f, std::memory_order_relaxed);
  std::mutex progressMutex;  // the callback sees one call at a time, with rising fractions
  long donePixels = 0;
  const long totalPixels = long(fine.width()) * fine.height();
  std::atomic<bool> cancelled{false};

  const bool finished = scene.castImage(fine, [&](const raycast::TileHits& tile) {
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const auto& hit =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
        if (!hit) continue;
        const Vec3 colour = shade(x, y, *hit);
        const size_t o = (size_t(y / ss) * image.width + x / ss) * 4;
        for (int c = 0; c < 3; ++c) accum[o + c].fetch_add(float(colour[c] * sampleWeight));
        accum[o + 3].fetch_add(float(sampleWeight));
      }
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
    // Un-premultiply: colours are stored straight, alpha carries the coverage.
    for (int c = 0; c < 3; ++c)
      image.pixels[i + c] = alpha > 0 ? accum[i + c].load() / alpha : 0.0f;
    image.pixels[i + 3] = std::min(alpha, 1.0f);
  }
  return image;
}

}  // namespace aspect::render
