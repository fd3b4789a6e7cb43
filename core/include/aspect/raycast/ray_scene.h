#pragma once
// Embree over a Tessellation: single rays, and coherent 4x4 packets (rtcIntersect16) over image
// tiles in parallel (oneTBB). Hits come back as surface parameters; a miss is not an error.

#include <functional>
#include <memory>
#include <optional>
#include <span>

#include "aspect/camera/camera.h"
#include "aspect/raycast/tessellation.h"
#include "aspect/subd/limit_surface.h"

namespace aspect::raycast {

struct Ray {
  Vec3 origin = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();
  double tNear = 0.0;
  double tFar = std::numeric_limits<double>::infinity();
};

struct SurfaceHit {
  double t = 0.0;
  Vec3 position = Vec3::Zero();
  subd::PtexCoord ptex;
  int triangle = -1;
};

// A rectangle of pixels: [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

// The hits of one tile, row-major over `rect`; nullopt where the ray missed.
struct TileHits {
  PixelRect rect;
  std::span<const std::optional<SurfaceHit>> hits;
};

class RayScene {
 public:
  // Builds the Embree scene (robust, high quality BVH). Fails with a message if Embree does.
  static Expected<RayScene> create(Tessellation tessellation);
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  ~RayScene();

  std::optional<SurfaceHit> intersect(const Ray& ray) const;
  bool occluded(const Ray& ray) const;

  // Casts one ray through every pixel centre of `camera` in coherent 4x4 packets, tiles in
  // parallel; calls `onTile` (concurrently, from worker threads) with each tile's hits.
  // With a `region`, only the tiles that overlap it (their rays exactly as a whole image's).
  // Returns false if `onTile` returned false (cancelled).
  bool castImage(const camera::Camera& camera, const std::function<bool(const TileHits&)>& onTile,
                 const PixelRect* region = nullptr) const;

  // The same rays without mapping hits back to the surface: the raw Embree ceiling, for
  // benchmarks. Returns the number of hits.
  int64_t castImageRaw(const camera::Camera& camera) const;

  const Tessellation& tessellation() const;

 private:
  struct Impl;
  explicit RayScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Newton steps from a tessellation hit onto the exact limit surface along the ray. Stays inside
// the hit's ptex face; returns the hit unchanged if the iteration does not converge.
SurfaceHit refineToLimit(const subd::LimitSurface& surface, const Ray& ray, const SurfaceHit& hit,
                         int maxSteps = 4);

}  // namespace aspect::raycast
