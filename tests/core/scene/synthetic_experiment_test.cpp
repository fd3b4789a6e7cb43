// The sphere experiment's quality, kept as regression thresholds a few dB under the figures
// measured with `aspect bench synthetic --quick` (the same reduced setup: the 28 snapshots, the
// first two novel views, a sparse uniform capture). The full figures live in the benchmark. The
// image representation (seed section 7.2, baked from the snapshots at the same settings, its
// layout chosen from the samples) must stay within 1 dB of the LWR it was baked from.

#include "aspect/scene/synthetic_experiment.h"

#include <gtest/gtest.h>

#include "aspect/compress/image_representation.h"

#include "test_scene.h"

namespace aspect::scene {
namespace {

struct Measured {
  double aspect, lumigraph, uniform;
  double image;  // the image representation baked from the snapshots, as LWR's `aspect`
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

  Measured m{0, 0, 0, 0};
  const bool yiq = materialName != "textured";  // as the report (and the bench's headline)
  compress::BakeOptions bake;
  bake.reconstruct = blend(yiq);
  const reconstruct::Reconstructor fromSnapshots(experiment->store(CaptureStyle::Snapshot));
  const auto image = compress::ImageRepresentation::bake(fromSnapshots, bake);
  EXPECT_TRUE(image.has_value());
  for (size_t v = 0; v < 2; ++v) {
    const camera::Camera& c = (*novel)[v].camera;
    const io::ImageRGBA truth = experiment->truth(c);
    m.aspect +=
        compareToTruth(truth, experiment->renderAspect(c, CaptureStyle::Snapshot, blend(yiq)))
            ->psnr /
        2;
    m.image += compareToTruth(truth, experiment->renderRadiance(
                                         c, [&](const subd::PtexCoord& p,
                                                const Vec3& d) { return image->radiance(p, d); }))
                   ->psnr /
               2;
    m.lumigraph += compareToTruth(truth, experiment->renderLumigraph(c))->psnr / 2;
    m.uniform +=
        compareToTruth(truth, experiment->renderAspect(c, CaptureStyle::Uniform, blend(false)))
            ->psnr /
        2;
  }
  std::printf(
      "%s: novel views %.2f dB (ULR %.2f), the image representation %.2f, from uniform samples "
      "%.2f\n",
      materialName.c_str(), m.aspect, m.lumigraph, m.image, m.uniform);
  return m;
}

TEST(SphereExperiment, PlasticNovelViews) {
  const Measured m = runExperiment("plastic");  // 21.26, ULR 21.01, image 20.58, uniform 24.93
  EXPECT_GE(m.aspect, 19.0);
  EXPECT_GE(m.lumigraph, 19.0);
  EXPECT_GE(m.uniform, 23.0);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
  EXPECT_GE(m.image, m.aspect - 1.0) << "the image representation should be within 1 dB of LWR";
}

TEST(SphereExperiment, MetalNovelViews) {
  const Measured m = runExperiment("metal");  // 14.47, ULR 14.12, image 13.78, uniform 15.32
  EXPECT_GE(m.aspect, 12.5);
  EXPECT_GE(m.lumigraph, 12.5);
  EXPECT_GE(m.uniform, 13.5);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
  EXPECT_GE(m.image, m.aspect - 1.0) << "the image representation should be within 1 dB of LWR";
}

TEST(SphereExperiment, TexturedNovelViews) {
  const Measured m = runExperiment("textured");  // 47.65, ULR 45.15, image 47.86, uniform 31.47
  EXPECT_GE(m.aspect, 42.0);
  EXPECT_GE(m.lumigraph, 42.0);
  EXPECT_GE(m.uniform, 28.0);
  EXPECT_GE(m.aspect, m.lumigraph - 0.5) << "Aspect should not fall behind the Lumigraph";
  EXPECT_GE(m.image, m.aspect - 1.0) << "the image representation should be within 1 dB of LWR";
}

}  // namespace
}  // namespace aspect::scene
