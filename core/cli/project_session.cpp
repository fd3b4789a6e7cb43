#include "project_session.h"

#include <cmath>
#include <string>

namespace aspect::cli {

void addLockWaitOption(CLI::App& command, double& seconds) {
  command
      .add_option("--wait", seconds,
                  "Seconds to wait for another program using the project to finish, then give up")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
}

project::ProjectLock lockForWriting(const std::filesystem::path& manifestPath,
                                    std::string_view command, double seconds) {
  const auto wait = std::chrono::milliseconds(std::llround(seconds * 1000.0));
  return orBadInput(project::ProjectLock::acquire(
      manifestPath, project::ProjectLock::Mode::Exclusive, wait, "aspect " + std::string(command)));
}

ProjectSession ProjectSession::open(const std::filesystem::path& manifestPath) {
  // Shared while the project and its mesh are read; rendering needs no files after that.
  const project::ProjectLock lock = orBadInput(project::ProjectLock::acquire(
      manifestPath, project::ProjectLock::Mode::Shared,
      std::chrono::milliseconds(std::llround(kDefaultLockWaitSeconds * 1000.0))));
  return load(manifestPath, std::nullopt);
}

ProjectSession ProjectSession::openForWriting(const std::filesystem::path& manifestPath,
                                              std::string_view command, double waitSeconds) {
  return load(manifestPath, lockForWriting(manifestPath, command, waitSeconds));
}

ProjectSession ProjectSession::load(const std::filesystem::path& manifestPath,
                                    std::optional<project::ProjectLock> lock) {
  workspace::Workspace w = orBadInput(workspace::Workspace::open(manifestPath));
  return ProjectSession{manifestPath,         std::move(lock),    std::move(w.project),
                        std::move(w.surface), std::move(w.scene), std::move(w.store)};
}

}  // namespace aspect::cli
