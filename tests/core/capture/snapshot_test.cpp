#include "aspect/capture/snapshot.h"

#include <gtest/gtest.h>

#include <cstring>

#include "test_scene.h"

namespace aspect::capture {
namespace {

camera::Camera frontCamera(const test::SurfaceScene& s, int w = 80, int h = 60) {
  const Bounds3 b = s.scene->tessellation().bounds();
  return camera::Camera::lookAt(b.center() + Vec3(0.2, 0.5, 1.2) * b.diagonal(), b.center(),
                                Vec3::UnitY(), 30.0, w, h)
      .value();
}

// A test image: colour from the pixel position, so every sample's colour tells its pixel.
io::ImageRGBA gradientImage(int w, int h) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = float(x) / w;
      p[1] = float(y) / h;
      p[2] = 0.25f;
      p[3] = 1.0f;
    }
  return image;
}

TEST(Snapshot, OneSamplePerChartAtEveryCoveredPixel) {
  test::SurfaceScene s("torus.obj");
  const camera::Camera cam = frontCamera(s);
  const io::ImageRGBA image = gradientImage(cam.width(), cam.height());
  SnapshotStats stats;
  auto samples = captureSnapshot(*s.atlas, *s.scene, cam, image, 3, "view.png", {}, {}, &stats);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  EXPECT_EQ(stats.pixels, long(cam.width()) * cam.height());
  EXPECT_EQ(stats.countedPixels, stats.pixels);
  EXPECT_GT(stats.hitPixels, stats.pixels / 10);
  EXPECT_EQ(stats.samples, long(samples->size()));
  // About three charts overlap at a point.
  EXPECT_GT(double(stats.samples) / stats.hitPixels, 1.5);
  EXPECT_LE(double(stats.samples) / stats.hitPixels, 3.0);

  for (const samples::Sample& sample : *samples) {
    ASSERT_EQ(sample.source, 3);
    const Vec2 st(sample.s, sample.t);
    const auto e = s.atlas->embed(int(sample.chart), st);
    ASSERT_TRUE(e.has_value());
    // The direction points from the surface point back to the eye ...
    const Vec3 toEye = (cam.position() - e->position).normalized();
    EXPECT_GT(sample.outgoing().dot(toEye), std::cos(1e-3));
    // ... the point is visible (nothing between it and the eye; the tessellation's offset from
    // the limit surface grows along the ray as the view grazes the surface) ...
    const auto first = s.scene->intersect({cam.position(), -toEye});
    ASSERT_TRUE(first.has_value());
    const double grazing = std::max(0.05, std::abs(e->normal.dot(toEye)));
    EXPECT_NEAR((first->position - e->position).norm(), 0.0,
                2 * s.scene->tessellation().tolerance() / grazing + 1e-4);
    // ... and the colour is the pixel it projects into.
    const auto pixel = cam.project(e->position);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(sample.rgb[0], std::floor(pixel->x()) / cam.width(), 1.01 / cam.width());
    EXPECT_NEAR(sample.rgb[1], std::floor(pixel->y()) / cam.height(), 1.01 / cam.height());
  }
}

// A region's capture is exactly the whole image's samples of the pixels in it, pixel by pixel
// (what a stroke's samples as it goes are spliced from); a region that sees nothing is no error.
TEST(Snapshot, ARegionGivesTheWholeImagesSamplesOfItsPixels) {
  test::SurfaceScene s("torus.obj");
  const camera::Camera cam = frontCamera(s);
  const io::ImageRGBA image = gradientImage(cam.width(), cam.height());
  std::vector<uint32_t> allPixels, regionPixels;
  SnapshotOptions whole;
  whole.samplePixels = &allPixels;
  auto all = captureSnapshot(*s.atlas, *s.scene, cam, image, 3, "view.png", whole);
  ASSERT_TRUE(all.ok()) << all.error().message;
  ASSERT_EQ(allPixels.size(), all->size());
  const raycast::PixelRect rect{23, 17, 51, 38};  // not on the ray caster's 16-pixel tiles
  SnapshotOptions part;
  part.region = rect;
  part.samplePixels = &regionPixels;
  auto region = captureSnapshot(*s.atlas, *s.scene, cam, image, 3, "view.png", part);
  ASSERT_TRUE(region.ok()) << region.error().message;
  ASSERT_EQ(regionPixels.size(), region->size());
  std::vector<samples::Sample> expected;
  std::vector<uint32_t> expectedPixels;
  for (size_t i = 0; i < all->size(); ++i) {
    const int x = int(allPixels[i] % uint32_t(cam.width())), y = int(allPixels[i] / cam.width());
    // Each sample's colour tells its pixel (gradientImage).
    EXPECT_FLOAT_EQ((*all)[i].rgb[0], float(x) / cam.width());
    if (x < rect.x0 || x >= rect.x1 || y < rect.y0 || y >= rect.y1) continue;
    expected.push_back((*all)[i]);
    expectedPixels.push_back(allPixels[i]);
  }
  ASSERT_GT(expected.size(), 100u);
  ASSERT_EQ(region->size(), expected.size());
  EXPECT_EQ(regionPixels, expectedPixels);
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(std::memcmp(&(*region)[i], &expected[i], sizeof(samples::Sample)), 0) << i;
  // Off the surface (a corner of the view) and off the image: nothing, and no error.
  part.region = raycast::PixelRect{0, 0, 2, 2};
  auto corner = captureSnapshot(*s.atlas, *s.scene, cam, image, 3, "view.png", part);
  ASSERT_TRUE(corner.ok()) << corner.error().message;
  EXPECT_TRUE(corner->empty());
  part.region = raycast::PixelRect{-50, -50, -10, -10};
  auto outside = captureSnapshot(*s.atlas, *s.scene, cam, image, 3, "view.png", part);
  ASSERT_TRUE(outside.ok() && outside->empty());
  EXPECT_TRUE(regionPixels.empty());
}

TEST(Snapshot, IsDeterministic) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera cam = frontCamera(s);
  const io::ImageRGBA image = gradientImage(cam.width(), cam.height());
  auto a = captureSnapshot(*s.atlas, *s.scene, cam, image, 1, "a");
  auto b = captureSnapshot(*s.atlas, *s.scene, cam, image, 1, "a");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  EXPECT_EQ(0, std::memcmp(a->data(), b->data(), a->size() * sizeof(samples::Sample)));
}

TEST(Snapshot, AlphaAndMaskLimitThePixelsThatCount) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera cam = frontCamera(s);
  io::ImageRGBA image = gradientImage(cam.width(), cam.height());
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width / 2; ++x) image.at(x, y)[3] = 0.0f;  // left half transparent
  auto samples = captureSnapshot(*s.atlas, *s.scene, cam, image, 1, "half.png");
  ASSERT_TRUE(samples.ok());
  for (const samples::Sample& sample : *samples) EXPECT_GE(sample.rgb[0], 0.5f - 1e-6f);

  io::ImageRGBA mask(cam.width(), cam.height());
  for (int y = 0; y < mask.height / 2; ++y)
    for (int x = 0; x < mask.width; ++x) mask.at(x, y)[0] = 1.0f;  // top half
  SnapshotOptions options;
  options.mask = &mask;
  auto masked = captureSnapshot(*s.atlas, *s.scene, cam, image, 1, "half.png", options);
  ASSERT_TRUE(masked.ok());
  EXPECT_LT(masked->size(), samples->size());
  for (const samples::Sample& sample : *masked) {
    EXPECT_GE(sample.rgb[0], 0.5f - 1e-6f);
    EXPECT_LT(sample.rgb[1], 0.5f);
  }
}

TEST(Snapshot, RefusesBadInputWithTheImageName) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera cam = frontCamera(s);
  auto expectError = [&](const io::ImageRGBA& image, const camera::Camera& c,
                         const std::string& fragment, const SnapshotOptions& o = {}) {
    auto r = captureSnapshot(*s.atlas, *s.scene, c, image, 1, "scan.png", o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("scan.png"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(fragment), std::string::npos) << r.error().message;
  };
  expectError(gradientImage(40, 30), cam, "the image is 40x30 but its camera is 80x60");
  io::ImageRGBA clear = gradientImage(cam.width(), cam.height());
  for (size_t i = 3; i < clear.pixels.size(); i += 4) clear.pixels[i] = 0.0f;
  expectError(clear, cam, "every pixel is transparent");
  io::ImageRGBA nan = gradientImage(cam.width(), cam.height());
  nan.at(5, 7)[1] = std::numeric_limits<float>::quiet_NaN();
  expectError(nan, cam, "pixel (5, 7) has a non-finite colour");
  const camera::Camera away =
      camera::Camera::lookAt(Vec3(0, 0, 10), Vec3(0, 0, 20), Vec3::UnitY(), 30, 80, 60).value();
  expectError(gradientImage(80, 60), away, "the surface is behind the camera");
  const camera::Camera aside =
      camera::Camera::lookAt(Vec3(0, 0, 10), Vec3(10, 0, 5), Vec3::UnitY(), 30, 80, 60).value();
  expectError(gradientImage(80, 60), aside, "does not see the surface");
  io::ImageRGBA smallMask(10, 10);
  SnapshotOptions o;
  o.mask = &smallMask;
  expectError(gradientImage(80, 60), cam, "the mask is 10x10", o);
}

// The mask's own file is named when the mask is at fault, and a NaN threshold is refused rather
// than letting every pixel through the alpha test and none through the mask's.
TEST(Snapshot, NamesTheMaskAndRefusesThresholdsOutsideTheUnitInterval) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera cam = frontCamera(s);
  io::ImageRGBA smallMask(10, 10);
  SnapshotOptions o;
  o.mask = &smallMask;
  o.maskName = "matte.png";
  auto r = captureSnapshot(*s.atlas, *s.scene, cam, gradientImage(80, 60), 1, "scan.png", o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "matte.png: the mask is 10x10 but the image scan.png is 80x60");
  for (float threshold : {std::numeric_limits<float>::quiet_NaN(), -0.1f, 1.5f}) {
    SnapshotOptions t;
    t.alphaThreshold = threshold;
    auto bad = captureSnapshot(*s.atlas, *s.scene, cam, gradientImage(80, 60), 1, "scan.png", t);
    ASSERT_FALSE(bad.ok()) << threshold;
    EXPECT_EQ(
        bad.error().message.rfind("scan.png: the alpha threshold must be a number in [0, 1]", 0),
        0u)
        << bad.error().message;
  }
}

TEST(Snapshot, CanBeCancelled) {
  test::SurfaceScene s("cube.obj");
  const camera::Camera cam = frontCamera(s);
  auto r = captureSnapshot(*s.atlas, *s.scene, cam, gradientImage(80, 60), 1, "scan.png", {},
                           [](double) { return false; });
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("cancelled"), std::string::npos);
}

}  // namespace
}  // namespace aspect::capture
