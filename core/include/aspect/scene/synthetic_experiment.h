#pragma once
// The report's synthetic experiment (section 8.1) as one reusable harness: an object of one
// material in the room, its snapshots (ground-truth images from a set of cameras) captured into
// one sample store, optionally a uniform capture into another, and renders of any camera by the
// truth, by Aspect's reconstruction from either store and by the Unstructured Lumigraph from the
// same snapshots. The benchmark and the quality tests both drive it.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "aspect/capture/uniform.h"
#include "aspect/io/image_metrics.h"
#include "aspect/manifold/atlas.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "aspect/render/unstructured_lumigraph.h"
#include "aspect/samples/sample_store.h"
#include "aspect/scene/synthetic_scene.h"

namespace aspect::scene {

struct NamedCamera {
  std::string name;
  camera::Camera camera;
};

// Every NAME.camera.json in `folder`, sorted by name; refuses an empty folder and names the file
// of any camera that does not load.
Expected<std::vector<NamedCamera>> loadCameraFolder(const std::filesystem::path& folder);

enum class CaptureStyle { Snapshot, Uniform };

struct ExperimentTimes {
  double snapshotRenderSeconds = 0;   // the truth images of every snapshot
  double snapshotCaptureSeconds = 0;  // their samples, and binning them
  double uniformCaptureSeconds = 0;   // uniform samples (the scene queried directly), binned
};

class SyntheticExperiment {
 public:
  // Renders every snapshot camera's truth (one ray per pixel centre, the pixels snapshot capture
  // reads) and captures each as its own source (1, 2, ...). With `uniform`, also captures the
  // scene uniformly into a second store. The surface, atlas and ray scene must outlive it.
  static Expected<SyntheticExperiment> create(const subd::LimitSurface& surface,
                                              const manifold::Atlas& atlas,
                                              const raycast::RayScene& object, Material material,
                                              std::vector<NamedCamera> snapshots,
                                              const capture::UniformOptions* uniform = nullptr,
                                              const ProgressCallback& progress = {});
  SyntheticExperiment(SyntheticExperiment&&) noexcept;
  SyntheticExperiment& operator=(SyntheticExperiment&&) noexcept;
  ~SyntheticExperiment();

  const SyntheticScene& scene() const;
  const std::vector<NamedCamera>& snapshots() const;
  const io::ImageRGBA& snapshotImage(int index) const;  // the truth each snapshot captured
  bool hasUniform() const;
  const samples::SampleStore& store(CaptureStyle style) const;
  const ExperimentTimes& times() const;

  // The ground truth from `camera` (object only, alpha its coverage).
  io::ImageRGBA truth(const camera::Camera& camera) const;
  // Aspect's reconstruction from one store; with leaveOut >= 0 (snapshot store only), that
  // snapshot's samples are taken out first and put back after (the leave-one-out error).
  io::ImageRGBA renderAspect(const camera::Camera& camera, CaptureStyle style,
                             const reconstruct::ReconstructOptions& options, int leaveOut = -1);
  // Any other answer to the emitted light (the image representation baked from one of the
  // stores), rendered as renderAspect renders LWR.
  io::ImageRGBA renderRadiance(const camera::Camera& camera,
                               const render::RadianceFunction& radiance) const;
  // The Unstructured Lumigraph from the snapshots (all, or all but leaveOut).
  io::ImageRGBA renderLumigraph(const camera::Camera& camera,
                                const render::LumigraphOptions& options = {},
                                int leaveOut = -1) const;

 private:
  struct Impl;
  explicit SyntheticExperiment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A render against its truth over the pixels both cover, two pixels in from the silhouettes
// (where coverage antialiasing, not the method, decides the colour).
Expected<io::ImageComparison> compareToTruth(const io::ImageRGBA& truth,
                                             const io::ImageRGBA& image);

}  // namespace aspect::scene
