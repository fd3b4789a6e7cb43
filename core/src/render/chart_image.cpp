#include "aspect/render/chart_image.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace aspect::render {
namespace {

// HSV with s, v in [0, 1] to linear RGB (the hue wheel is laid out in sRGB, then decoded).
Vec3 hsvToLinear(double h, double s, double v) {
  h = h - std::floor(h);
  const double c = v * s, hp = h * 6.0, x = c * (1.0 - std::abs(std::fmod(hp, 2.0) - 1.0));
  Vec3 rgb;
  if (hp < 1)
    rgb = {c, x, 0};
  else if (hp < 2)
    rgb = {x, c, 0};
  else if (hp < 3)
    rgb = {0, c, x};
  else if (hp < 4)
    rgb = {0, x, c};
  else if (hp < 5)
    rgb = {x, 0, c};
  else
    rgb = {c, 0, x};
  rgb.array() += v - c;
  for (int i = 0; i < 3; ++i) rgb[i] = io::srgbToLinear(float(rgb[i]));
  return rgb;
}

}  // namespace

Vec3 chartColour(const manifold::Atlas& atlas, int chart) {
  // Golden-ratio hue steps keep charts with nearby ids apart; kinds differ in saturation and value
  // so vertex, edge and face charts read differently where they overlap.
  const double hue = 0.61803398875 * chart + 0.13;
  switch (atlas.kind(chart)) {
    case manifold::ChartKind::Vertex:
      return hsvToLinear(hue, 0.75, 0.95);
    case manifold::ChartKind::Edge:
      return hsvToLinear(hue, 0.55, 0.80);
    case manifold::ChartKind::Face:
      return hsvToLinear(hue, 0.35, 0.98);
  }
  return Vec3::Ones();
}

std::optional<io::ImageRGBA> renderChartImage(const manifold::Atlas& atlas,
                                              const raycast::RayScene& scene,
                                              const camera::Camera& camera,
                                              const ChartImageOptions& options,
                                              const ProgressCallback& progress) {
  // Supersampling never takes the ray grid past the largest image a camera can have.
  const int ss =
      std::clamp(options.supersampling, 1,
                 std::max(1, camera::kMaxImageSize / std::max(camera.width(), camera.height())));
  const camera::Camera fine = camera.resized(camera.width() * ss, camera.height() * ss);
  io::ImageRGBA image(camera.width(), camera.height());
  std::vector<Vec3> chartColours(atlas.chartCount());
  for (int c = 0; c < atlas.chartCount(); ++c) chartColours[c] = chartColour(atlas, c);

  const subd::LimitSurface& surface = atlas.surface();
  const mesh::ControlMesh& mesh = atlas.mesh();
  // A key light above and to the left of the camera, so the shape reads, plus a little ambient.
  const Vec3 light = (fine.worldFromCamera().linear() * Vec3(-0.45, -0.75, -1.0)).normalized();
  const double sampleWeight = 1.0 / (ss * ss);
  std::mutex progressMutex;  // the callback sees one call at a time, with rising fractions
  long donePixels = 0;
  const long totalPixels = long(fine.width()) * fine.height();
  std::atomic<bool> cancelled{false};

  // Tiles touch disjoint output pixels only when tile edges align with ss; accumulate per fine
  // pixel into its coarse pixel atomically instead of assuming that.
  std::vector<std::atomic<float>> accum(size_t(image.width) * image.height * 4);
  for (auto& a : accum) a.store(0.0f, std::memory_order_relaxed);

  bool finished = scene.castImage(fine, [&](const raycast::TileHits& tile) {
    for (int y = tile.rect.y0; y < tile.rect.y1; ++y)
      for (int x = tile.rect.x0; x < tile.rect.x1; ++x) {
        const auto& hit =
            tile.hits[size_t(y - tile.rect.y0) * tile.rect.width() + (x - tile.rect.x0)];
        if (!hit) continue;
        const subd::LimitPoint lp = surface.evaluate(hit->ptex);
        const Vec3 n = lp.normal();
        const camera::CameraRay ray = fine.ray(x + 0.5, y + 0.5);
        // Back faces (seen through holes or open boundaries) are drawn dim.
        const double facing = n.dot(-ray.direction);
        const Vec3 halfway = (light - ray.direction).normalized();
        const double diffuse = std::max(0.0, n.dot(light));
        const double shade = facing >= 0 ? 0.22 + 0.78 * diffuse : 0.12;
        const double highlight =
            facing >= 0 ? 0.18 * std::pow(std::max(0.0, n.dot(halfway)), 40.0) : 0.0;
        Vec3 colour = Vec3::Zero();
        const manifold::CornerPoint corner = manifold::cornerFromPtex(mesh, hit->ptex);
        for (const manifold::ChartPoint& cp : atlas.chartsAt(corner))
          colour += cp.weight * chartColours[cp.chart];
        if (options.showControlEdges) {
          // Corner coordinates are 0 on the control mesh's edges; a smooth dark line there.
          const double d = std::min(corner.x, corner.y);
          const double line = std::exp(-std::pow(d / 0.035, 2.0));
          colour *= 1.0 - 0.55 * line;
        }
        colour = colour * shade + Vec3::Constant(highlight);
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
