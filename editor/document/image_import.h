#pragma once
// Importing an image into a view: the file read (anything OpenImageIO reads) and captured as
// samples from the view's camera (the core's snapshot capture, as `aspect add-view --image`
// does). Safe to run off the UI thread: it reads the workspace's surface and ray scene, which no
// edit changes, and returns the result for ProjectDocument::setViewImage.

#include <filesystem>

#include "aspect/io/image_io.h"
#include "aspect/util/progress.h"
#include "document/project_document.h"

namespace aspect::editor {

struct ImageImport {
  ViewImage image;
};

// The view's samples become those of the image with the view's paint over it (`paintLayer`, the
// document's layer, when the view has paint). Refuses, naming the file: an image that does not
// read, one whose size is not the camera's, one in which no pixel sees the surface. `keepGoing`
// is asked now and then; false cancels (the error then says so).
Expected<ImageImport> importImage(const workspace::Workspace& workspace, const project::View& view,
                                  const std::filesystem::path& image,
                                  const io::ImageRGBA* paintLayer = nullptr,
                                  const ProgressCallback& keepGoing = {});

}  // namespace aspect::editor
