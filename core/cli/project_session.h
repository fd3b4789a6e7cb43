#pragma once
// A project opened for work: its manifest, the surface stack built from its mesh, the ray scene
// and the binned samples of every view. What `add-view`, `render` and the benchmark share.

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>

#include "aspect/project/project.h"
#include "aspect/project/project_lock.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/samples/sample_store.h"
#include "cli_support.h"

namespace aspect::cli {

// How long a command that changes a project waits for another program using it (--wait).
inline constexpr double kDefaultLockWaitSeconds = 60;

// Adds --wait SECONDS to a command that changes a project.
void addLockWaitOption(CLI::App& command, double& seconds);

// The project's lock, exclusive, for a command that changes it: waits up to `seconds`, then
// throws BadInput naming the holder. `command` names this one to others ("add-view").
project::ProjectLock lockForWriting(const std::filesystem::path& manifestPath,
                                    std::string_view command, double seconds);

struct ProjectSession {
  std::filesystem::path manifestPath;
  std::optional<project::ProjectLock> lock;  // a writer's, held while the session lives
  project::Project project;
  LoadedSurface surface;
  std::unique_ptr<raycast::RayScene> scene;
  std::unique_ptr<samples::SampleStore> store;

  // Loads the project and its mesh and bins every view's samples; throws BadInput (naming the
  // file) for a bad project, a mesh that no longer loads, or samples of charts the mesh lacks.
  // A reader holds the lock shared while it loads (a save removes the files a manifest named).
  static ProjectSession open(const std::filesystem::path& manifestPath);
  // For a command that changes the project: lockForWriting, then load, so that the save, while
  // the lock is still held, is of the current project and nobody else's save is lost.
  static ProjectSession openForWriting(const std::filesystem::path& manifestPath,
                                       std::string_view command, double waitSeconds);
  void save() { orBadInput(project.save(manifestPath)); }

 private:
  static ProjectSession load(const std::filesystem::path& manifestPath,
                             std::optional<project::ProjectLock> lock);
};

}  // namespace aspect::cli
