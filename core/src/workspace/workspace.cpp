#include "aspect/workspace/workspace.h"

#include <algorithm>
#include <string>

namespace aspect::workspace {

Expected<Surface> Surface::load(const std::filesystem::path& meshPath) {
  auto mesh = mesh::readObj(meshPath);
  if (!mesh) return mesh.error();
  auto limit = subd::LimitSurface::create(*mesh);
  if (!limit) return limit.error();
  Surface s;
  s.limit = std::make_unique<subd::LimitSurface>(std::move(*limit));
  s.atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*s.limit));
  return s;
}

Expected<Workspace> Workspace::open(const std::filesystem::path& manifestPath) {
  auto project = project::Project::load(manifestPath);
  if (!project) return project.error();
  return of(std::move(*project), manifestPath);
}

Expected<Workspace> Workspace::of(project::Project project,
                                  const std::filesystem::path& manifestPath) {
  auto surface = Surface::load(project.meshPath());
  if (!surface) return surface.error();
  auto scene = raycast::RayScene::create(raycast::Tessellation::build(*surface->limit));
  if (!scene) return scene.error();
  Workspace w{manifestPath, std::move(project), std::move(*surface),
              std::make_unique<raycast::RayScene>(std::move(*scene)), nullptr};
  samples::BinningOptions binning;
  binning.directionBinTarget = w.project.settings().directionBinTarget;
  w.store = std::make_unique<samples::SampleStore>(*w.surface.atlas, binning);
  const uint32_t charts = uint32_t(w.surface.atlas->chartCount());
  const std::string name =
      manifestPath.empty() ? w.project.meshPath().string() : manifestPath.string();
  for (const project::View& v : w.project.views()) {
    for (const samples::Sample& sample : v.samples)
      if (sample.chart >= charts)
        return Error{name + ": view \"" + v.name + "\": a sample refers to chart " +
                     std::to_string(sample.chart) + " but the mesh has " + std::to_string(charts) +
                     " charts (damaged project)"};
    w.store->setSource(v.source, v.samples);
    w.store->setSourceWeight(v.source, v.weight);
  }
  return w;
}

reconstruct::ReconstructOptions reconstructOptions(const project::Settings& settings) {
  reconstruct::ReconstructOptions options;
  options.samplesPerDirection = settings.samplesPerDirection;
  options.directionBins = std::max(3, settings.samplesPerDirection);
  options.yiq = settings.yiq;
  options.fit = reconstruct::FitModel::Constant;
  return options;
}

compress::BakeOptions bakeOptions(const project::Settings& settings) {
  compress::BakeOptions options;
  options.reconstruct = reconstructOptions(settings);
  return options;
}

}  // namespace aspect::workspace
