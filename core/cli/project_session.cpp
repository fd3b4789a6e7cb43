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
  ProjectSession s{
      manifestPath, std::move(lock), orBadInput(project::Project::load(manifestPath)), {}, {}, {}};
  s.surface = loadSurface(s.project.meshPath());
  s.scene = std::make_unique<raycast::RayScene>(
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.surface.limit))));
  samples::BinningOptions binning;
  binning.directionBinTarget = s.project.settings().directionBinTarget;
  s.store = std::make_unique<samples::SampleStore>(*s.surface.atlas, binning);
  const uint32_t charts = uint32_t(s.surface.atlas->chartCount());
  for (const project::View& v : s.project.views()) {
    for (const samples::Sample& sample : v.samples)
      if (sample.chart >= charts)
        throw BadInput{manifestPath.string() + ": view \"" + v.name +
                       "\": a sample refers to chart " + std::to_string(sample.chart) +
                       " but the mesh has " + std::to_string(charts) + " charts (damaged project)"};
    s.store->setSource(v.source, v.samples);
    s.store->setSourceWeight(v.source, v.weight);
  }
  return s;
}

}  // namespace aspect::cli
