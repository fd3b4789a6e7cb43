#include "cli_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "aspect/project/project.h"

namespace aspect::cli {

LoadedSurface loadSurface(const std::filesystem::path& meshPath) {
  return orBadInput(workspace::Surface::load(meshPath));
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

CLI::Validator unitInterval() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        if (CLI::detail::lexical_cast(text, value) && value >= 0.0 && value <= 1.0) return {};
        return "Value " + text + " not in range [0 - 1]";
      },
      "FLOAT in [0 - 1]");
}

}  // namespace aspect::cli
