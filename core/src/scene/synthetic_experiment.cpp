#include "aspect/scene/synthetic_experiment.h"

#include <algorithm>
#include <chrono>

#include "aspect/capture/snapshot.h"
#include "aspect/render/reconstruction_render.h"

namespace aspect::scene {
namespace fs = std::filesystem;

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Expected<std::vector<NamedCamera>> loadCameraFolder(const fs::path& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) return Error{folder.string() + ": not a folder"};
  std::vector<fs::path> files;
  const std::string suffix = ".camera.json";
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > suffix.size() && name.ends_with(suffix)) files.push_back(entry.path());
  }
  if (error) return Error{folder.string() + ": " + error.message()};
  std::sort(files.begin(), files.end());
  if (files.empty()) return Error{folder.string() + ": no NAME.camera.json files"};
  std::vector<NamedCamera> cameras;
  for (const fs::path& file : files) {
    auto camera = camera::Camera::load(file);
    if (!camera) return camera.error();
    const std::string name = file.filename().string();
    cameras.push_back({name.substr(0, name.size() - suffix.size()), *camera});
  }
  return cameras;
}

struct SyntheticExperiment::Impl {
  const manifold::Atlas* atlas = nullptr;
  const raycast::RayScene* object = nullptr;
  SyntheticScene scene;
  std::vector<NamedCamera> snapshots;
  std::vector<io::ImageRGBA> images;
  std::vector<std::vector<samples::Sample>>
      captured;  // per snapshot, to put back after leaving out
  samples::SampleStore snapshotStore;
  std::unique_ptr<samples::SampleStore> uniformStore;
  ExperimentTimes times;

  Impl(const manifold::Atlas& a, SyntheticScene s)
      : atlas(&a), scene(std::move(s)), snapshotStore(a) {}
};

Expected<SyntheticExperiment> SyntheticExperiment::create(
    const subd::LimitSurface& surface, const manifold::Atlas& atlas,
    const raycast::RayScene& object, Material material, std::vector<NamedCamera> snapshots,
    const capture::UniformOptions* uniform, const ProgressCallback& progress) {
  if (snapshots.empty()) return Error{"the experiment needs at least one snapshot camera"};
  auto scene = SyntheticScene::create(surface, object, std::move(material));
  if (!scene) return scene.error();
  auto impl = std::make_unique<Impl>(atlas, std::move(*scene));
  impl->object = &object;
  impl->snapshots = std::move(snapshots);
  const size_t n = impl->snapshots.size();
  const double steps = double(n) + (uniform ? double(n) : 0.0);
  auto report = [&](double done) { return !progress || progress(std::min(1.0, done / steps)); };

  auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < n; ++i) {
    auto image = impl->scene.render(impl->snapshots[i].camera);
    if (!image || !report(0.5 * double(i + 1))) return Error{"the experiment was cancelled"};
    impl->images.push_back(std::move(*image));
  }
  impl->times.snapshotRenderSeconds = secondsSince(start);

  start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < n; ++i) {
    const auto source = samples::SourceId(i + 1);
    auto captured = capture::captureSnapshot(atlas, object, impl->snapshots[i].camera,
                                             impl->images[i], source, impl->snapshots[i].name);
    if (!captured) return Error{impl->snapshots[i].name + ": " + captured.error().message};
    impl->snapshotStore.setSource(source, *captured);
    impl->captured.push_back(std::move(*captured));
    if (!report(0.5 * double(n) + 0.5 * double(i + 1)))
      return Error{"the experiment was cancelled"};
  }
  impl->times.snapshotCaptureSeconds = secondsSince(start);

  if (uniform) {
    start = std::chrono::steady_clock::now();
    auto samples = capture::captureUniform(atlas, impl->scene.uniformRadiance(), 1, *uniform,
                                           [&](double f) { return report(double(n) + f * n); });
    if (!samples) return samples.error();
    impl->uniformStore = std::make_unique<samples::SampleStore>(atlas);
    impl->uniformStore->setSource(1, *samples);
    impl->times.uniformCaptureSeconds = secondsSince(start);
  }
  return SyntheticExperiment(std::move(impl));
}

SyntheticExperiment::SyntheticExperiment(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SyntheticExperiment::SyntheticExperiment(SyntheticExperiment&&) noexcept = default;
SyntheticExperiment& SyntheticExperiment::operator=(SyntheticExperiment&&) noexcept = default;
SyntheticExperiment::~SyntheticExperiment() = default;

const SyntheticScene& SyntheticExperiment::scene() const {
  return impl_->scene;
}
const std::vector<NamedCamera>& SyntheticExperiment::snapshots() const {
  return impl_->snapshots;
}
const io::ImageRGBA& SyntheticExperiment::snapshotImage(int index) const {
  return impl_->images.at(size_t(index));
}
bool SyntheticExperiment::hasUniform() const {
  return impl_->uniformStore != nullptr;
}
const samples::SampleStore& SyntheticExperiment::store(CaptureStyle style) const {
  return style == CaptureStyle::Uniform && impl_->uniformStore ? *impl_->uniformStore
                                                               : impl_->snapshotStore;
}
const ExperimentTimes& SyntheticExperiment::times() const {
  return impl_->times;
}

io::ImageRGBA SyntheticExperiment::truth(const camera::Camera& camera) const {
  return *impl_->scene.render(camera);
}

io::ImageRGBA SyntheticExperiment::renderAspect(const camera::Camera& camera, CaptureStyle style,
                                                const reconstruct::ReconstructOptions& options,
                                                int leaveOut) {
  const bool leaving =
      style == CaptureStyle::Snapshot && leaveOut >= 0 && leaveOut < int(impl_->snapshots.size());
  const auto source = samples::SourceId(leaveOut + 1);
  if (leaving) impl_->snapshotStore.removeSource(source);
  const reconstruct::Reconstructor reconstructor(store(style));
  render::ReconstructionRenderOptions renderOptions;
  renderOptions.reconstruct = options;
  io::ImageRGBA image =
      *render::renderReconstruction(reconstructor, *impl_->object, camera, renderOptions);
  if (leaving) impl_->snapshotStore.setSource(source, impl_->captured[size_t(leaveOut)]);
  return image;
}

io::ImageRGBA SyntheticExperiment::renderRadiance(const camera::Camera& camera,
                                                  const render::RadianceFunction& radiance) const {
  return *render::renderRadiance(radiance, *impl_->object, camera);
}

io::ImageRGBA SyntheticExperiment::renderLumigraph(const camera::Camera& camera,
                                                   const render::LumigraphOptions& options,
                                                   int leaveOut) const {
  std::vector<render::LumigraphView> views;
  for (size_t i = 0; i < impl_->snapshots.size(); ++i)
    if (int(i) != leaveOut) views.push_back({&impl_->snapshots[i].camera, &impl_->images[i]});
  return *render::renderUnstructuredLumigraph(*impl_->object, views, camera, options);
}

Expected<io::ImageComparison> compareToTruth(const io::ImageRGBA& truth,
                                             const io::ImageRGBA& image) {
  io::CompareOptions options;
  options.silhouetteMargin = 2;
  return io::compareImages(truth, image, options);
}

}  // namespace aspect::scene
