#include "aspect/capture/snapshot.h"

#include <tbb/concurrent_vector.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "aspect/directions/octahedral.h"

namespace aspect::capture {
namespace {

bool counted(const io::ImageRGBA& image, const SnapshotOptions& options, int x, int y) {
  if (!(image.at(x, y)[3] >= options.alphaThreshold)) return false;
  return !options.mask || options.mask->at(x, y)[0] >= options.alphaThreshold;
}

std::string sizeText(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Expected<std::vector<samples::Sample>> captureSnapshot(
    const manifold::Atlas& atlas, const raycast::RayScene& scene, const camera::Camera& camera,
    const io::ImageRGBA& image, samples::SourceId source, const std::string& imageName,
    const SnapshotOptions& options, const ProgressCallback& progress, SnapshotStats* stats) {
  if (image.width != camera.width() || image.height != camera.height())
    return Error{imageName + ": the image is " + sizeText(image.width, image.height) +
                 " but its camera is " + sizeText(camera.width(), camera.height())};
  if (!(options.alphaThreshold >= 0.0f && options.alphaThreshold <= 1.0f)) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", double(options.alphaThreshold));
    return Error{imageName + ": the alpha threshold must be a number in [0, 1] (got " + got + ")"};
  }
  if (options.mask && (options.mask->width != image.width || options.mask->height != image.height))
    return Error{(options.maskName.empty() ? std::string("the mask") : options.maskName) +
                 ": the mask is " + sizeText(options.mask->width, options.mask->height) +
                 " but the image " + imageName + " is " + sizeText(image.width, image.height)};
  // The pixels looked at: the whole image, or the region clipped to it.
  raycast::PixelRect area{0, 0, image.width, image.height};
  if (options.region) {
    area = {std::max(area.x0, options.region->x0), std::max(area.y0, options.region->y0),
            std::min(area.x1, options.region->x1), std::min(area.y1, options.region->y1)};
    if (area.x1 <= area.x0 || area.y1 <= area.y0) {
      if (options.samplePixels) options.samplePixels->clear();
      if (stats) *stats = {long(image.width) * image.height, 0, 0, 0};
      return std::vector<samples::Sample>();
    }
  }
  auto inArea = [&](int x, int y) {
    return x >= area.x0 && x < area.x1 && y >= area.y0 && y < area.y1;
  };
  long countedPixels = 0;
  for (int y = area.y0; y < area.y1; ++y)
    for (int x = area.x0; x < area.x1; ++x) {
      const float* p = image.at(x, y);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) ||
          !std::isfinite(p[3]))
        return Error{imageName + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                     ") has a non-finite colour"};
      if (counted(image, options, x, y)) ++countedPixels;
    }
  if (countedPixels == 0 && !options.region)
    return Error{imageName + (options.mask ? ": no pixel is both opaque and inside the mask"
                                           : ": every pixel is transparent")};

  const mesh::ControlMesh& mesh = atlas.mesh();
  // Tiles finish in any order; keeping each tile's samples apart and concatenating them in tile
  // order makes the result independent of scheduling.
  struct TileSamples {
    long key;
    long hits;
    std::vector<samples::Sample> samples;
    std::vector<uint32_t> pixels;  // when asked for
  };
  tbb::concurrent_vector<TileSamples> tiles;
  std::mutex progressMutex;
  long donePixels = 0;
  const long totalPixels = long(image.width) * image.height;
  std::atomic<bool> cancelled{false};
  scene.castImage(
      camera,
      [&](const raycast::TileHits& tile) {
        TileSamples out{long(tile.rect.y0) * camera.width() + tile.rect.x0, 0, {}, {}};
        out.samples.reserve(size_t(tile.rect.width()) * tile.rect.height());
        for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
          for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
            const auto& hit =
                tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
            if (!hit || !inArea(x, y) || !counted(image, options, x, y)) continue;
            ++out.hits;
            const float* rgb = image.at(x, y);
            const uint32_t direction =
                directions::encodeOctahedral(-camera.ray(x + 0.5, y + 0.5).direction);
            for (const manifold::ChartPoint& cp :
                 atlas.chartsAt(manifold::cornerFromPtex(mesh, hit->ptex))) {
              samples::Sample s;
              s.chart = uint32_t(cp.chart);
              s.s = float(cp.st.x());
              s.t = float(cp.st.y());
              s.direction = direction;
              s.rgb[0] = rgb[0];
              s.rgb[1] = rgb[1];
              s.rgb[2] = rgb[2];
              s.source = source;
              out.samples.push_back(s);
              if (options.samplePixels)
                out.pixels.push_back(uint32_t(y) * uint32_t(image.width) + x);
            }
          }
        tiles.push_back(std::move(out));
        if (progress) {
          std::lock_guard lock(progressMutex);
          donePixels += long(tile.rect.width()) * tile.rect.height();
          if (!cancelled && !progress(double(donePixels) / totalPixels)) cancelled = true;
        }
        return !cancelled.load();
      },
      options.region ? &area : nullptr);
  if (cancelled) return Error{imageName + ": capture cancelled"};

  std::vector<TileSamples*> ordered;
  for (TileSamples& t : tiles) ordered.push_back(&t);
  std::sort(ordered.begin(), ordered.end(),
            [](const TileSamples* a, const TileSamples* b) { return a->key < b->key; });
  size_t total = 0;
  long hitPixels = 0;
  for (const TileSamples* t : ordered) {
    total += t->samples.size();
    hitPixels += t->hits;
  }
  if (hitPixels == 0 && !options.region) {
    // A camera matrix P and -P give the same pixels but face opposite ways: say which it is.
    double depth = 0.0;
    camera.project(scene.tessellation().bounds().center(), &depth);
    if (depth <= 0.0)
      return Error{imageName + ": the surface is behind the camera (for a camera matrix P, -P " +
                   "looks the other way)"};
    return Error{imageName + ": the camera does not see the surface (no counted pixel hits it)"};
  }
  std::vector<samples::Sample> result;
  result.reserve(total);
  for (const TileSamples* t : ordered)
    result.insert(result.end(), t->samples.begin(), t->samples.end());
  if (options.samplePixels) {
    options.samplePixels->clear();
    options.samplePixels->reserve(total);
    for (const TileSamples* t : ordered)
      options.samplePixels->insert(options.samplePixels->end(), t->pixels.begin(), t->pixels.end());
  }
  if (stats) {
    stats->pixels = totalPixels;
    stats->countedPixels = countedPixels;
    stats->hitPixels = hitPixels;
    stats->samples = long(result.size());
  }
  return result;
}

}  // namespace aspect::capture
