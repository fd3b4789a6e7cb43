#pragma once
// The synthetic ground truth (seed section 8.1, our stand-in for Radiance): an object of a given
// material in a room, ray traced. One definition answers both questions the experiments ask:
// the radiance leaving a surface point in a direction (uniform capture), and an image from a
// camera (snapshots and ground truth), which is that radiance at every pixel's hit.
//
// Light transport, all deterministic (no noise, so truth is the same in every run):
//  * direct light from every emitter panel, by a fixed quadrature over it, with shadow rays
//    against the object and the room;
//  * a constant ambient irradiance for the light bouncing between diffuse surfaces;
//  * glossy reflection traced: a fixed pattern of rays over the lobe at the first bounce, one
//    mirror ray deeper, up to maxDepth bounces. Reflections see the room, the mirror and the
//    object's own other parts (self-reflection). The room's diffuse panels answer from
//    lightmaps baked at creation (their irradiance including the object's shadows).

#include <memory>
#include <optional>

#include "aspect/camera/camera.h"
#include "aspect/capture/uniform.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/scene/environment.h"
#include "aspect/scene/material.h"
#include "aspect/subd/limit_surface.h"
#include "aspect/util/progress.h"

namespace aspect::scene {

struct SceneOptions {
  int maxDepth = 3;  // reflection bounces
};

// The direction-independent part of a surface point's radiance, worked out once.
struct LitPoint {
  Vec3 position = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();  // outward, unit
  Vec3 diffuseRadiance = Vec3::Zero();
};

struct SynthRenderOptions {
  int supersampling = 1;  // rays per pixel along each axis; 1 = one ray through the pixel centre
  // Draw the room where the object is not (alpha 1 everywhere); otherwise only the object, with
  // alpha its coverage.
  bool drawRoom = false;
};

struct SynthRenderStats {
  long rays = 0;
  long objectHits = 0;
};

class SyntheticScene {
 public:
  // `surface` and `object` (its ray scene) must outlive the scene. Bakes the room's lightmaps.
  // Refuses a room with a degenerate panel and a negative ambient, naming the problem.
  static Expected<SyntheticScene> create(const subd::LimitSurface& surface,
                                         const raycast::RayScene& object, Material material,
                                         EnvironmentDescription environment = paperRoom(),
                                         const SceneOptions& options = {});
  SyntheticScene(SyntheticScene&&) noexcept;
  SyntheticScene& operator=(SyntheticScene&&) noexcept;
  ~SyntheticScene();

  // Radiance leaving the object at `position` (on its surface, outward unit `normal`) toward
  // `outgoing` (unit, surface to eye). Thread-safe.
  Vec3 radiance(const Vec3& position, const Vec3& normal, const Vec3& outgoing) const;
  LitPoint light(const Vec3& position, const Vec3& normal) const;
  Vec3 radiance(const LitPoint& point, const Vec3& outgoing) const;

  // Radiance arriving at `origin` from `direction` (unit): what the first surface there sends
  // back (object or room; black if the ray leaves the room).
  Vec3 incoming(const Vec3& origin, const Vec3& direction) const;

  // The colour function of uniform capture: lights each domain point once.
  capture::PreparedRadianceFunction uniformRadiance() const;

  // Linear RGBA; nullopt if cancelled.
  std::optional<io::ImageRGBA> render(const camera::Camera& camera,
                                      const SynthRenderOptions& options = {},
                                      const ProgressCallback& progress = {},
                                      SynthRenderStats* stats = nullptr) const;

  const Material& material() const;
  const PanelScene& room() const;
  double ambientIrradiance() const;

 private:
  struct Impl;
  explicit SyntheticScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aspect::scene
