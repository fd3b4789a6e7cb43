#include "aspect/render/unstructured_lumigraph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include "aspect/render/supersampled_cast.h"
#include "aspect/util/check.h"

namespace aspect::render {
namespace {

// Writes the weights of `penalties` into `weights` (same size); `order` is scratch space.
void blendWeights(std::span<const double> penalties, int k, LumigraphBlend blend,
                  std::vector<int>& order, std::span<double> weights) {
  const int n = static_cast<int>(penalties.size());
  std::fill(weights.begin(), weights.end(), 0.0);
  if (n == 0) return;
  order.resize(size_t(n));
  std::iota(order.begin(), order.end(), 0);
  const int m = std::min(k, n);
  // The m best, in order of penalty (ties by index).
  std::partial_sort(order.begin(), order.begin() + m, order.end(), [&](int a, int b) {
    return penalties[a] < penalties[b] || (penalties[a] == penalties[b] && a < b);
  });
  const double best = penalties[order[0]];
  const double threshold = penalties[order[m - 1]];

  double sum = 0.0;
  const bool epipole = blend == LumigraphBlend::EpipoleConsistent && best == 0.0;
  if (threshold > 0.0 && !epipole) {
    for (int r = 0; r < m - 1; ++r) {
      const double p = penalties[order[r]];
      double w = std::max(0.0, 1.0 - p / threshold);
      if (blend == LumigraphBlend::EpipoleConsistent) w /= p;
      weights[order[r]] = w;
      sum += w;
    }
  }
  if (sum > 0.0) {
    for (double& w : weights) w /= sum;
    return;
  }
  // Nothing from the ramp: the m best are tied (one candidate, or the novel ray at several
  // views' epipoles), or a view sits at the epipole under EpipoleConsistent. The tied best share.
  int tied = 0;
  for (int r = 0; r < m && penalties[order[r]] == best; ++r) ++tied;
  for (int r = 0; r < tied; ++r) weights[order[r]] = 1.0 / tied;
}

// The alpha-weighted bilinear colour of `image` at continuous pixel coordinates `pixel` (pixel
// (i, j) has its centre at (i + 0.5, j + 0.5)), or nullopt where the interpolated alpha is 0.
std::optional<Vec3> sampleAlphaWeighted(const io::ImageRGBA& image, const Vec2& pixel) {
  const double fx = pixel.x() - 0.5, fy = pixel.y() - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double tx = fx - x0, ty = fy - y0;
  Vec3 colour = Vec3::Zero();
  double alpha = 0.0;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const double b = (dx ? tx : 1.0 - tx) * (dy ? ty : 1.0 - ty);
      if (b == 0.0) continue;
      const int x = std::clamp(x0 + dx, 0, image.width - 1);
      const int y = std::clamp(y0 + dy, 0, image.height - 1);
      const float* p = image.at(x, y);
      const double a = b * std::max(0.0f, p[3]);
      colour += a * Vec3(p[0], p[1], p[2]);
      alpha += a;
    }
  if (!(alpha > 0.0)) return std::nullopt;
  return Vec3(colour / alpha);
}

// The angle between two non-zero vectors, in radians; exactly 0 for equal vectors.
double angleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

std::vector<double> lumigraphWeights(std::span<const double> penalties, int k,
                                     LumigraphBlend blend) {
  ASPECT_CHECK_GE(k, 1);
  std::vector<double> weights(penalties.size());
  std::vector<int> order;
  blendWeights(penalties, k, blend, order, weights);
  return weights;
}

std::optional<io::ImageRGBA> renderUnstructuredLumigraph(const raycast::RayScene& scene,
                                                         std::span<const LumigraphView> views,
                                                         const camera::Camera& camera,
                                                         const LumigraphOptions& options,
                                                         const ProgressCallback& progress,
                                                         LumigraphStats* stats) {
  ASPECT_CHECK_GE(options.k, 1);
  ASPECT_CHECK_MSG(options.resolutionWeight >= 0.0, "resolutionWeight must be >= 0");
  for (const LumigraphView& view : views) {
    ASPECT_CHECK(view.camera != nullptr && view.image != nullptr);
    ASPECT_CHECK_EQ(view.image->width, view.camera->width());
    ASPECT_CHECK_EQ(view.image->height, view.camera->height());
    ASPECT_CHECK_EQ(view.image->pixels.size(), size_t(view.image->width) * view.image->height * 4);
  }

  const int ss = clampSupersampling(camera, options.supersampling);
  const camera::Camera fine = fineCamera(camera, ss);
  const raycast::Tessellation& tessellation = scene.tessellation();
  const double absoluteTolerance = 4.0 * tessellation.tolerance();
  const double relativeTolerance = 1e-5;
  std::atomic<long> hits{0}, holes{0};

  auto shade = [&](int x, int y, const raycast::SurfaceHit& hit) -> Vec3 {
    hits.fetch_add(1, std::memory_order_relaxed);
    const Vec3& p = hit.position;
    // The novel ray's direction back toward its camera, and the distance to its centre.
    const camera::CameraRay ray = fine.ray(x + 0.5, y + 0.5);
    const Vec3 toNovel = -ray.direction;
    const double novelDistance = (p - ray.origin).norm();

    // The side of the surface the novel ray arrives from (the hit triangle's normal; its
    // orientation does not matter, only the sign relative to each camera).
    const auto& vertices = tessellation.vertices();
    const auto& triangles = tessellation.triangles();
    auto vertex = [&](int corner) {
      const size_t v = triangles[size_t(hit.triangle) * 3 + corner];
      return Vec3(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]);
    };
    const Vec3 v0 = vertex(0);
    const Vec3 normal = (vertex(1) - v0).cross(vertex(2) - v0);
    const double novelSide = normal.dot(toNovel);

    // Candidates: small per-hit arrays (a handful of views), reused by this thread.
    thread_local std::vector<double> penalties, weights;
    thread_local std::vector<Vec3> colours;
    thread_local std::vector<int> order;
    penalties.clear();
    colours.clear();
    for (const LumigraphView& view : views) {
      const camera::Camera& input = *view.camera;
      double depth = 0.0;
      const auto projected = input.project(p, &depth);
      if (!projected) continue;
      const double u = projected->x(), v = projected->y();
      if (!(u >= 0.0 && v >= 0.0 && u < input.width() && v < input.height())) continue;
      const int px = std::min(static_cast<int>(u), input.width() - 1);
      const int py = std::min(static_cast<int>(v), input.height() - 1);
      if (!(view.image->at(px, py)[3] >= options.alphaThreshold)) continue;

      // The input camera's ray to P: from its centre, or from its view plane if orthographic.
      Vec3 origin, toInput;
      double inputDistance;
      if (input.orthographic()) {
        toInput = -input.forward();
        inputDistance = depth;
        origin = p + depth * toInput;
      } else {
        origin = input.position();
        toInput = origin - p;
        inputDistance = toInput.norm();
        if (!(inputDistance > 0.0)) continue;
        toInput /= inputDistance;
      }
      if (!(normal.dot(toInput) * novelSide > 0.0)) continue;
      const double tolerance = absoluteTolerance + relativeTolerance * inputDistance;
      if (inputDistance > tolerance) {
        raycast::Ray visibility;
        visibility.origin = origin;
        visibility.direction = -toInput;
        visibility.tFar = inputDistance - tolerance;
        if (scene.occluded(visibility)) continue;
      }

      const auto colour = sampleAlphaWeighted(*view.image, *projected);
      if (!colour) continue;
      const double angle = angleBetween(toInput, toNovel);
      const double resolution = input.orthographic() || camera.orthographic()
                                    ? 0.0
                                    : std::max(0.0, inputDistance - novelDistance);
      penalties.push_back(angle + options.resolutionWeight * resolution);
      colours.push_back(*colour);
    }
    if (penalties.empty()) {
      holes.fetch_add(1, std::memory_order_relaxed);
      return options.holeColour;
    }
    weights.resize(penalties.size());
    blendWeights(penalties, options.k, options.blend, order, weights);
    Vec3 colour = Vec3::Zero();
    for (size_t i = 0; i < colours.size(); ++i) colour += weights[i] * colours[i];
    return colour;
  };

  auto image = castSupersampled(scene, camera, ss, shade, progress);
  if (image && stats) {
    stats->rays = long(fine.width()) * fine.height();
    stats->hits = hits;
    stats->holes = holes;
  }
  return image;
}

}  // namespace aspect::render
