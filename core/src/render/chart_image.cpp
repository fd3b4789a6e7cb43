#include "aspect/render/chart_image.h"

#include "aspect/render/supersampled_cast.h"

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
  const int ss = clampSupersampling(camera, options.supersampling);
  const camera::Camera fine = fineCamera(camera, ss);
  std::vector<Vec3> chartColours(atlas.chartCount());
  for (int c = 0; c < atlas.chartCount(); ++c) chartColours[c] = chartColour(atlas, c);

  const subd::LimitSurface& surface = atlas.surface();
  const mesh::ControlMesh& mesh = atlas.mesh();
  // A key light above and to the left of the camera, so the shape reads, plus a little ambient.
  const Vec3 light = (fine.worldFromCamera().linear() * Vec3(-0.45, -0.75, -1.0)).normalized();
  return castSupersampled(
      scene, camera, ss,
      [&](int x, int y, const raycast::SurfaceHit& hit) {
        const Vec3 n = surface.evaluate(hit.ptex).normal();
        const camera::CameraRay ray = fine.ray(x + 0.5, y + 0.5);
        // Back faces (seen through holes or open boundaries) are drawn dim.
        const double facing = n.dot(-ray.direction);
        const Vec3 halfway = (light - ray.direction).normalized();
        const double diffuse = std::max(0.0, n.dot(light));
        const double shade = facing >= 0 ? 0.22 + 0.78 * diffuse : 0.12;
        const double highlight =
            facing >= 0 ? 0.18 * std::pow(std::max(0.0, n.dot(halfway)), 40.0) : 0.0;
        Vec3 colour = Vec3::Zero();
        const manifold::CornerPoint corner = manifold::cornerFromPtex(mesh, hit.ptex);
        for (const manifold::ChartPoint& cp : atlas.chartsAt(corner))
          colour += cp.weight * chartColours[cp.chart];
        if (options.showControlEdges) {
          // Corner coordinates are 0 on the control mesh's edges; a smooth dark line there.
          const double d = std::min(corner.x, corner.y);
          const double line = std::exp(-std::pow(d / 0.035, 2.0));
          colour *= 1.0 - 0.55 * line;
        }
        return Vec3(colour * shade + Vec3::Constant(highlight));
      },
      progress);
}

}  // namespace aspect::render
