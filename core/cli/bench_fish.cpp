#include "bench_fish.h"

#include <algorithm>
#include <mutex>
#include <random>
#include <string>

#include "aspect/capture/snapshot.h"

namespace aspect::cli {

FishViews captureFishViews(const LoadedSurface& surface, const raycast::RayScene& scene,
                           const std::filesystem::path& views, samples::SampleStore& store) {
  FishViews fish;
  for (const char* name : kFishViews) {
    const auto base = views / name;
    fish.cameras.push_back(orBadInput(camera::Camera::load(base.string() + ".camera.json")));
    fish.drawings.push_back(orBadInput(io::readImage(base.string() + ".png")));
    const samples::SourceId source = samples::SourceId(fish.cameras.size());
    store.setSource(source,
                    orBadInput(capture::captureSnapshot(*surface.atlas, scene, fish.cameras.back(),
                                                        fish.drawings.back(), source, name)));
  }
  return fish;
}

std::vector<camera::Camera> fishBetweenCameras(const std::filesystem::path& views) {
  std::vector<camera::Camera> cameras;
  for (const char* name : kFishBetween)
    cameras.push_back(
        orBadInput(camera::Camera::load((views / "between" / name).string() + ".camera.json")));
  return cameras;
}

std::vector<SurfaceQuery> betweenQueries(const raycast::RayScene& scene,
                                         const std::filesystem::path& views, size_t count) {
  std::vector<SurfaceQuery> queries;
  for (const camera::Camera& cam : fishBetweenCameras(views)) {
    std::mutex mutex;
    scene.castImage(cam, [&](const raycast::TileHits& tile) {
      std::vector<SurfaceQuery> local;
      for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
        for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
          const auto& hit =
              tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
          if (hit) local.push_back({hit->ptex, -cam.ray(x + 0.5, y + 0.5).direction});
        }
      std::lock_guard lock(mutex);
      queries.insert(queries.end(), local.begin(), local.end());
      return true;
    });
  }
  std::sort(queries.begin(), queries.end(), [](const SurfaceQuery& a, const SurfaceQuery& b) {
    return std::tie(a.ptex.face, a.ptex.u, a.ptex.v) < std::tie(b.ptex.face, b.ptex.u, b.ptex.v);
  });
  std::shuffle(queries.begin(), queries.end(), std::mt19937(7));
  queries.resize(std::min(queries.size(), count));
  return queries;
}

}  // namespace aspect::cli
