#include "document/image_import.h"

#include "aspect/io/image_io.h"

namespace aspect::editor {

Expected<ImageImport> importImage(const workspace::Workspace& workspace, const project::View& view,
                                  const std::filesystem::path& image,
                                  const io::ImageRGBA* paintLayer,
                                  const ProgressCallback& keepGoing) {
  project::View target = view;
  target.image = std::filesystem::absolute(image);
  target.imageVisible = true;
  auto captured = workspace::captureView(*workspace.surface.atlas, *workspace.scene, target,
                                         target.paint ? paintLayer : nullptr, keepGoing);
  if (!captured) return captured.error();
  ImageImport result;
  result.image.image = target.image;
  result.image.samples = std::move(*captured);
  return result;
}

}  // namespace aspect::editor
