#pragma once
// A project opened for work: its manifest, the surface stack built from its mesh, the ray scene
// and the binned samples of every view. What `add-view`, `render` and the benchmark share.

#include <filesystem>
#include <memory>

#include "aspect/project/project.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/samples/sample_store.h"
#include "cli_support.h"

namespace aspect::cli {

struct ProjectSession {
  std::filesystem::path manifestPath;
  project::Project project;
  LoadedSurface surface;
  std::unique_ptr<raycast::RayScene> scene;
  std::unique_ptr<samples::SampleStore> store;

  // Loads the project and its mesh and bins every view's samples; throws BadInput (naming the
  // file) for a bad project, a mesh that no longer loads, or samples of charts the mesh lacks.
  static ProjectSession open(const std::filesystem::path& manifestPath);
};

}  // namespace aspect::cli
