#include "document/image_import.h"

#include "aspect/io/image_io.h"

namespace aspect::editor {

Expected<ImageImport> importImage(const workspace::Workspace& workspace, const project::View& view,
                                  const std::filesystem::path& image,
                                  const ProgressCallback& keepGoing) {
  auto pixels = io::readImage(image);
  if (!pixels) return pixels.error();
  ImageImport result;
  auto captured =
      capture::captureSnapshot(*workspace.surface.atlas, *workspace.scene, view.camera, *pixels,
                               view.source, image.string(), {}, keepGoing, &result.stats);
  if (!captured) return captured.error();
  result.image.image = std::filesystem::absolute(image);
  result.image.samples = std::move(*captured);
  return result;
}

}  // namespace aspect::editor
