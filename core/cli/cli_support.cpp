#include "cli_support.h"

namespace aspect::cli {

LoadedSurface loadSurface(const std::filesystem::path& meshPath) {
  const mesh::ControlMesh mesh = orBadInput(mesh::readObj(meshPath));
  LoadedSurface s;
  s.limit = std::make_unique<subd::LimitSurface>(orBadInput(subd::LimitSurface::create(mesh)));
  s.atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*s.limit));
  return s;
}

}  // namespace aspect::cli
