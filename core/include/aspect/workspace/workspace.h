#pragma once
// A project opened for work: its manifest, the surface stack built from its mesh, the ray scene
// and the binned samples of every view. What the command line's project commands, the editor
// and the benchmarks share, so a batch run and an editing session start from the same state.
// Locking is the caller's (aspect/project/project_lock.h).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "aspect/compress/image_representation.h"
#include "aspect/io/image_io.h"
#include "aspect/manifold/atlas.h"
#include "aspect/mesh/control_mesh.h"
#include "aspect/project/project.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/samples/sample_store.h"
#include "aspect/subd/limit_surface.h"
#include "aspect/util/expected.h"

namespace aspect::workspace {

// A mesh with its limit surface and atlas, loaded and validated together. The limit surface owns
// the mesh and lives on the heap, so the atlas's reference to it survives moves of this struct.
struct Surface {
  std::unique_ptr<subd::LimitSurface> limit;
  std::unique_ptr<manifold::Atlas> atlas;
  const mesh::ControlMesh& mesh() const { return limit->mesh(); }

  // Reads the mesh (OBJ) and builds its limit surface and atlas; the error names the file.
  static Expected<Surface> load(const std::filesystem::path& meshPath);
};

struct Workspace {
  std::filesystem::path manifestPath;  // as the caller spelled it; empty for an unsaved project
  project::Project project;
  Surface surface;
  std::unique_ptr<raycast::RayScene> scene;
  std::unique_ptr<samples::SampleStore> store;  // every view's samples, with its weight

  // Loads the manifest and its mesh and bins every view's samples. Refuses (naming the file) a
  // bad project, a mesh that no longer loads, and samples of charts the mesh lacks.
  static Expected<Workspace> open(const std::filesystem::path& manifestPath);
  // The same for a project in memory (a new one, or one just loaded).
  static Expected<Workspace> of(project::Project project,
                                const std::filesystem::path& manifestPath = {});
};

// The tessellation of `surface` with `options`, kept in the project's cache folder
// (NAME.aspect.d/cache/tessellation-<key>.bin, raycast::Tessellation::keyOf): read from there when
// it was stored for this mesh and these options and reads back sound, otherwise built, stored
// (atomically; a folder that cannot be written only costs the next command the build) and the
// cache's other tessellations removed. A stale or damaged file is never used. With no manifest
// (an unsaved project) it is only built.
// Refused (Tessellation::create) when it would not fit in memory.
Expected<raycast::Tessellation> cachedTessellation(
    const subd::LimitSurface& surface, const std::filesystem::path& manifestPath,
    const raycast::TessellationOptions& options = {});

// A view's samples: its visible layers (the image, the paint over it; aspect/paint/brush.h)
// composited and captured from its camera (capture/snapshot.h). No visible layer gives no
// samples. Refuses, naming the file, a layer that does not read or is not the camera's size, and
// a composite in which no pixel sees the surface. `paintLayer`, when given, is used instead of
// reading the view's paint file (an editor's layer being painted). `samplePixels`, when given,
// receives each sample's pixel (capture::SnapshotOptions::samplePixels).
Expected<std::vector<samples::Sample>> captureView(const manifold::Atlas& atlas,
                                                   const raycast::RayScene& scene,
                                                   const project::View& view,
                                                   const io::ImageRGBA* paintLayer = nullptr,
                                                   const ProgressCallback& progress = {},
                                                   std::vector<uint32_t>* samplePixels = nullptr);

// Why `camera` cannot be the view's (its image and paint are at the view's camera's size, and
// stay as they are), or nothing.
std::optional<std::string> cameraProblem(const project::View& view, const camera::Camera& camera);

// The reconstruction a project's settings ask for: k samples per direction from max(3, k)
// direction bins, YIQ as set, the constant fit. What `aspect render` and `aspect bake` use when no
// option overrides it, and what the editor previews.
reconstruct::ReconstructOptions reconstructOptions(const project::Settings& settings);
// The bake of those settings with the layout chosen from the samples: the key under which
// `aspect bake` keeps a project's image representation and the editor looks it up.
compress::BakeOptions bakeOptions(const project::Settings& settings);

}  // namespace aspect::workspace
