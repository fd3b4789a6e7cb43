#pragma once
// Importing an image into a view: the file read (anything OpenImageIO reads) and captured as
// samples from the view's camera (the core's snapshot capture, as `aspect add-view --image`
// does). Safe to run off the UI thread: it reads the workspace's surface and ray scene, which no
// edit changes, and returns the result for ProjectDocument::setViewImage.

#include <filesystem>
#include "aspect/util/progress.h"

#include "aspect/capture/snapshot.h"
#include "document/project_document.h"

namespace aspect::editor {

struct ImageImport {
  ViewImage image;
  capture::SnapshotStats stats;
};

// Refuses, naming the file: an image that does not read, one whose size is not the camera's,
// one in which no pixel sees the surface. `keepGoing` is asked now and then; false cancels (the
// error then says so).
Expected<ImageImport> importImage(const workspace::Workspace& workspace, const project::View& view,
                                  const std::filesystem::path& image,
                                  const ProgressCallback& keepGoing = {});

}  // namespace aspect::editor
