#pragma once
// A mesh with its limit surface, atlas and ray scene, for tests that capture or render. Header
// only, so only the tests that need ray casting link it.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"

#include "aspect/manifold/atlas.h"
#include "aspect/raycast/ray_scene.h"
#include "test_meshes.h"

namespace aspect::test {

struct SurfaceScene {
  explicit SurfaceScene(mesh::ControlMesh mesh)
      : limit(std::make_unique<subd::LimitSurface>(
            std::move(subd::LimitSurface::create(std::move(mesh))).value())),
        atlas(std::make_unique<manifold::Atlas>(manifold::Atlas::create(*limit))),
        scene(std::make_unique<raycast::RayScene>(
            std::move(raycast::RayScene::create(raycast::Tessellation::build(*limit))).value())) {}
  explicit SurfaceScene(const std::string& example) : SurfaceScene(loadExample(example)) {}

  std::unique_ptr<subd::LimitSurface> limit;
  std::unique_ptr<manifold::Atlas> atlas;
  std::unique_ptr<raycast::RayScene> scene;
};

// A camera on a circle around the scene's bounds, looking at their centre (degrees).
inline camera::Camera orbitCamera(const SurfaceScene& s, double azimuth, double elevation,
                                  int width, int height) {
  const Bounds3 b = s.scene->tessellation().bounds();
  const double a = azimuth * kPi / 180, e = elevation * kPi / 180;
  const Vec3 dir(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  return camera::Camera::lookAt(b.center() + 1.2 * b.diagonal() * dir, b.center(), Vec3::UnitY(),
                                35.0, width, height)
      .value();
}

}  // namespace aspect::test
