#pragma once
// A mesh with its limit surface, atlas and ray scene, for tests that capture or render. Header
// only, so only the tests that need ray casting link it.

#include <gtest/gtest.h>

#include <memory>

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

}  // namespace aspect::test
