#include "aspect/workspace/workspace.h"

#include <algorithm>
#include <string>

#include "aspect/capture/snapshot.h"
#include "aspect/paint/brush.h"
#include "aspect/util/log.h"

namespace aspect::workspace {

Expected<Surface> Surface::load(const std::filesystem::path& meshPath) {
  auto mesh = mesh::readObj(meshPath);
  if (!mesh) return mesh.error();
  auto limit = subd::LimitSurface::create(*mesh);
  if (!limit) return limit.error();
  Surface s;
  s.limit = std::make_unique<subd::LimitSurface>(std::move(*limit));
  s.atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*s.limit));
  return s;
}

Expected<Workspace> Workspace::open(const std::filesystem::path& manifestPath) {
  auto project = project::Project::load(manifestPath);
  if (!project) return project.error();
  return of(std::move(*project), manifestPath);
}

Expected<Workspace> Workspace::of(project::Project project,
                                  const std::filesystem::path& manifestPath) {
  auto surface = Surface::load(project.meshPath());
  if (!surface) return surface.error();
  auto tessellation = cachedTessellation(*surface->limit, manifestPath);
  if (!tessellation) return tessellation.error();
  auto scene = raycast::RayScene::create(std::move(*tessellation));
  if (!scene) return scene.error();
  Workspace w{manifestPath, std::move(project), std::move(*surface),
              std::make_unique<raycast::RayScene>(std::move(*scene)), nullptr};
  samples::BinningOptions binning;
  binning.directionBinTarget = w.project.settings().directionBinTarget;
  w.store = std::make_unique<samples::SampleStore>(*w.surface.atlas, binning);
  const uint32_t charts = uint32_t(w.surface.atlas->chartCount());
  const std::string name =
      manifestPath.empty() ? w.project.meshPath().string() : manifestPath.string();
  for (const project::View& v : w.project.views()) {
    for (const samples::Sample& sample : v.samples)
      if (sample.chart >= charts)
        return Error{name + ": view \"" + v.name + "\": a sample refers to chart " +
                     std::to_string(sample.chart) + " but the mesh has " + std::to_string(charts) +
                     " charts (damaged project)"};
    w.store->setSource(v.source, v.samples);
    w.store->setSourceWeight(v.source, v.weight);
  }
  return w;
}

Expected<raycast::Tessellation> cachedTessellation(const subd::LimitSurface& surface,
                                                   const std::filesystem::path& manifestPath,
                                                   const raycast::TessellationOptions& options) {
  namespace fs = std::filesystem;
  if (manifestPath.empty()) return raycast::Tessellation::create(surface, options);
  const uint64_t key = raycast::Tessellation::keyOf(surface, options);
  const std::string name = "tessellation-" + project::hashHex(key) + ".bin";
  const fs::path folder =
      project::sidecarFolder(project::resolveManifestPath(manifestPath)) / "cache";
  const fs::path path = folder / name;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    auto stored = raycast::Tessellation::read(path, surface, key);
    if (stored) return std::move(*stored);
    log(LogLevel::Warning, stored.error().message + "; building it again");
  }
  auto made = raycast::Tessellation::create(surface, options);
  if (!made) return made.error();
  raycast::Tessellation built = std::move(*made);
  fs::create_directories(folder, ec);
  if (Status written = built.write(path, key); !written) {
    log(LogLevel::Info, "tessellation not cached: " + written.error().message);
    return built;
  }
  // The cache's other tessellations are of other meshes or settings: never used again.
  std::vector<fs::path> doomed;  // collected first: removing while iterating is unspecified
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string other = it->path().filename().string();
    if (other.starts_with("tessellation-") && other.ends_with(".bin") && other != name)
      doomed.push_back(it->path());
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);  // a failure costs only disk space
  return built;
}

std::optional<std::string> cameraProblem(const project::View& view, const camera::Camera& camera) {
  if ((!view.image && !view.paint) ||
      (camera.width() == view.camera.width() && camera.height() == view.camera.height()))
    return std::nullopt;
  return "view \"" + view.name + "\" has " + (view.image ? "an image" : "paint") + " of " +
         std::to_string(view.camera.width()) + "x" + std::to_string(view.camera.height()) +
         " pixels: its camera must be that size too (got " + std::to_string(camera.width()) + "x" +
         std::to_string(camera.height()) + ")";
}

Expected<std::vector<samples::Sample>> captureView(const manifold::Atlas& atlas,
                                                   const raycast::RayScene& scene,
                                                   const project::View& view,
                                                   const io::ImageRGBA* paintLayer,
                                                   const ProgressCallback& progress,
                                                   std::vector<uint32_t>* samplePixels) {
  std::optional<io::ImageRGBA> image, paint;
  if (view.image && view.imageVisible) {
    auto read = io::readImage(*view.image);
    if (!read) return read.error();
    image = std::move(*read);
  }
  if (view.paintVisible) {
    if (paintLayer) {
      paint = *paintLayer;
    } else if (view.paint) {
      auto read = io::readImage(*view.paint);
      if (!read) return read.error();
      paint = std::move(*read);
    }
  }
  if (samplePixels) samplePixels->clear();
  if (!image && !paint) return std::vector<samples::Sample>();
  std::string name = image ? view.image->string() : std::string();
  if (paint) {
    const std::string paintName = view.paint ? view.paint->string() : "the paint layer";
    if (paint->width != view.camera.width() || paint->height != view.camera.height())
      return Error{paintName + ": the paint layer is " + std::to_string(paint->width) + "x" +
                   std::to_string(paint->height) + " but the camera of view \"" + view.name +
                   "\" is " + std::to_string(view.camera.width()) + "x" +
                   std::to_string(view.camera.height())};
    if (image && (image->width != paint->width || image->height != paint->height))
      return Error{name + ": the image is " + std::to_string(image->width) + "x" +
                   std::to_string(image->height) + " but the camera is " +
                   std::to_string(view.camera.width()) + "x" +
                   std::to_string(view.camera.height())};
    name = image ? name + " with its paint" : paintName;
  }
  const io::ImageRGBA composite =
      paint::composite(image ? &*image : nullptr, paint ? &*paint : nullptr);
  capture::SnapshotOptions options;
  options.samplePixels = samplePixels;
  return capture::captureSnapshot(atlas, scene, view.camera, composite, view.source, name, options,
                                  progress);
}

reconstruct::ReconstructOptions reconstructOptions(const project::Settings& settings) {
  reconstruct::ReconstructOptions options;
  options.samplesPerDirection = settings.samplesPerDirection;
  options.directionBins = std::max(3, settings.samplesPerDirection);
  options.yiq = settings.yiq;
  options.fit = reconstruct::FitModel::Constant;
  return options;
}

compress::BakeOptions bakeOptions(const project::Settings& settings) {
  compress::BakeOptions options;
  options.reconstruct = reconstructOptions(settings);
  return options;
}

}  // namespace aspect::workspace
