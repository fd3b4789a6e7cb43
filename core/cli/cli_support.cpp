#include "cli_support.h"

namespace aspect::cli {

LoadedSurface loadSurface(const std::filesystem::path& meshPath) {
  LoadedSurface s{orBadInput(mesh::readObj(meshPath)), nullptr, nullptr};
  s.limit = std::make_unique<subd::LimitSurface>(orBadInput(subd::LimitSurface::create(s.mesh)));
  s.atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*s.limit));
  return s;
}

}  // namespace aspect::cli
