// The sphere experiment's quality, kept as regression thresholds a few dB under the figures
// measured with `aspect bench synthetic --quick` (the same reduced setup: the 28 snapshots, the
// first two novel views, a sparse uniform capture). The full figures live in the benchmark.

#include "aspect/scene/synthetic_experiment.h"

#include <gtest/gtest.h>

#include "test_scene.h"

namespace aspect::scene {
namespace {

struct Measured {
  double aspect, lumigraph, uniform;
};

reconstruct::ReconstructOptions blend(bool yiq) {
  reconstruct::ReconstructOptions o;
  o.samplesPerDirection = 4;
  o.directionBins = 4;
  o.yiq = yiq;
  return o;
}

Measured runExperiment(const std::string& materialName) {
  const test::SurfaceScene s("bumpy-sphere.obj");
  const auto folder = test::examplePath("sphere-experiment");
  auto snapshots = loadCameraFolder(folder / "snapshots");
  auto novel = loadCameraFolder(folder / "novel");
  EXPECT_TRUE(snapshots.ok() && novel.ok());
  EXPECT_EQ(snapshots->size(), 28u);
  capture::UniformOptions uniform;
  uniform.pointsPerSide = 5;
  uniform.directionFrequency = 3;
  auto experiment = SyntheticExperiment::create(
      *s.limit, *s.atlas, *s.scene, materialByName(materialName).value(), *snapshots, &uniform);
  EXPECT_TRUE(experiment.ok()) << experiment.error().message;

  // One sample per direction at an imported view gives back its snapshot.
  const io::ImageRGBA own = experiment->renderAspect((*snapshots)[0].camera, CaptureStyle::Snapshot,
                                                     reconstruct::ReconstructOptions{});
  const auto fidelity = compareToTruth(experiment->snapshotImage(0), own);
  EXPECT_TRUE(fidelity.ok());
  EXPECT_GE(fidelity->psnr, 60.0) << materialName;

  Measured m{0, 0, 0};
  const bool yiq = materialName != "textured";  // as the report (and the bench's headline)
  for (size_t v = 0; v < 2; ++v) {
    const camera::Camera& c = (*novel)[v].camera;
    const io::ImageRGBA truth = experiment->truth(c);
    m.aspect +=
        compareToTruth(truth, experiment->renderAspect(c, CaptureStyle::Snapshot, blend(yiq)))
            ->psnr /
        2;
    m.lumigraph += compareToTruth(truth, experiment->renderLumigraph(c))->psnr / 2;
    m.uniform +=
        compareToTruth(truth, experiment->renderAspect(c, CaptureStyle::Uniform, blend(false)))
            ->psnr /
        2;
  }
  std::printf("%s: novel views %.2f dB (ULR %.2f), from uniform samples %.2f\n",
              materialName.c_str(), m.aspect, m.lumigraph, m.uniform);
  return m;
}

TEST(SphereExperiment, PlasticNovelViews) {
  const Measured m = runExperiment("plastic");  // measured 21.33, ULR 21.01, uniform 25.2
  EXPECT_GE(m.aspect, 19.0);
  EXPECT_GE(m.lumigraph, 19.0);
  EXPECT_GE(m.uniform, 23.0);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
}

TEST(SphereExperiment, MetalNovelViews) {
  const Measured m = runExperiment("metal");  // measured 14.27, ULR 14.12, uniform 15.55
  EXPECT_GE(m.aspect, 12.5);
  EXPECT_GE(m.lumigraph, 12.5);
  EXPECT_GE(m.uniform, 13.5);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
}

TEST(SphereExperiment, TexturedNovelViews) {
  const Measured m = runExperiment("textured");  // measured 45.33, ULR 45.15, uniform 30.42
  EXPECT_GE(m.aspect, 42.0);
  EXPECT_GE(m.lumigraph, 42.0);
  EXPECT_GE(m.uniform, 28.0);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
}

}  // namespace
}  // namespace aspect::scene
