#include "project_session.h"

namespace aspect::cli {

ProjectSession ProjectSession::open(const std::filesystem::path& manifestPath) {
  ProjectSession s{manifestPath, orBadInput(project::Project::load(manifestPath)), {}, {}, {}};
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
