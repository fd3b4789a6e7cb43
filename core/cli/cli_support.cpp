#include "cli_support.h"

#include <cmath>
#include <string>

#include "aspect/project/project.h"

namespace aspect::cli {

LoadedSurface loadSurface(const std::filesystem::path& meshPath) {
  const mesh::ControlMesh mesh = orBadInput(mesh::readObj(meshPath));
  LoadedSurface s;
  s.limit = std::make_unique<subd::LimitSurface>(orBadInput(subd::LimitSurface::create(mesh)));
  s.atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*s.limit));
  return s;
}

// The camera at another size, keeping its aspect ratio when only one side is given.
camera::Camera resizedCamera(const camera::Camera& cam, int width, int height) {
  if (width <= 0 && height <= 0) return cam;
  const long w = width > 0 ? width : std::lround(double(cam.width()) * height / cam.height());
  const long h = height > 0 ? height : std::lround(double(cam.height()) * width / cam.width());
  if (w < 1 || h < 1 || w > camera::kMaxImageSize || h > camera::kMaxImageSize)
    throw BadInput{"--width/--height: the picture would be " + std::to_string(w) + "x" +
                   std::to_string(h) + " pixels; each side must be 1 to " +
                   std::to_string(camera::kMaxImageSize)};
  return cam.resized(int(w), int(h));
}

void refuseProjectOutput(const std::filesystem::path& output, bool manifestAllowed) {
  if (auto folder = project::sidecarFolderContaining(output))
    throw BadInput{output.string() + ": is inside the sidecar folder " + folder->string() +
                   " of a project, whose files only Aspect may write; write it elsewhere"};
  if (!manifestAllowed && project::isProjectManifest(output))
    throw BadInput{output.string() + ": is the manifest of a project; write it elsewhere"};
}

}  // namespace aspect::cli
