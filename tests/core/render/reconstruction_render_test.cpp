#include "aspect/render/reconstruction_render.h"

#include <gtest/gtest.h>

#include "aspect/capture/snapshot.h"
#include "test_scene.h"

namespace aspect::render {
namespace {

camera::Camera viewOf(const test::SurfaceScene& s, const Vec3& direction, int w, int h) {
  const Bounds3 b = s.scene->tessellation().bounds();
  return camera::Camera::lookAt(b.center() + 1.5 * b.diagonal() * direction.normalized(),
                                b.center(), Vec3::UnitY(), 30.0, w, h)
      .value();
}

io::ImageRGBA flat(int w, int h, float r, float g, float b) {
  io::ImageRGBA image(w, h);
  for (int i = 0; i < w * h; ++i) {
    image.pixels[4 * i + 0] = r;
    image.pixels[4 * i + 1] = g;
    image.pixels[4 * i + 2] = b;
    image.pixels[4 * i + 3] = 1.0f;
  }
  return image;
}

struct Rendered {
  io::ImageRGBA image;
  ReconstructionRenderStats stats;
};

TEST(ReconstructionRender, AlphaIsCoverageAndUnseenSurfaceIsAHole) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  // Only the +z side was seen (in green).
  const camera::Camera front = viewOf(s, Vec3::UnitZ(), 64, 48);
  auto captured =
      capture::captureSnapshot(*s.atlas, *s.scene, front, flat(64, 48, 0, 1, 0), 1, "front");
  ASSERT_TRUE(captured.ok());
  ASSERT_TRUE(store.setSource(1, *captured));
  const reconstruct::Reconstructor r(store);

  ReconstructionRenderOptions options;
  options.supersampling = 2;
  ReconstructionRenderStats stats;
  auto image = renderReconstruction(r, *s.scene, front, options, {}, &stats);
  ASSERT_TRUE(image.has_value());
  EXPECT_EQ(stats.rays, 64L * 48 * 4);
  EXPECT_EQ(stats.holes, 0);
  int partial = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const float* p = image->at(x, y);
      if (p[3] == 0.0f) continue;
      partial += p[3] < 1.0f;
      EXPECT_NEAR(p[1], 1.0f, 1e-5f) << x << " " << y;  // straight (not premultiplied) colour
    }
  EXPECT_GT(partial, 10) << "antialiased silhouette";
  EXPECT_EQ(image->at(0, 0)[3], 0.0f);

  // From behind, nothing was seen: every hit is a hole, drawn in the hole colour and counted.
  options.supersampling = 1;
  auto back =
      renderReconstruction(r, *s.scene, viewOf(s, -Vec3::UnitZ(), 64, 48), options, {}, &stats);
  ASSERT_TRUE(back.has_value());
  EXPECT_GT(stats.hits, 200);
  EXPECT_GT(stats.holes, stats.hits / 2);
  int holeColoured = 0;
  for (int i = 0; i < 64 * 48; ++i)
    holeColoured += back->pixels[4 * i + 3] == 1.0f &&
                    std::abs(back->pixels[4 * i + 0] - float(options.holeColour.x())) < 1e-6f &&
                    std::abs(back->pixels[4 * i + 1] - float(options.holeColour.y())) < 1e-6f;
  EXPECT_GT(holeColoured, 100);
}

TEST(ReconstructionRender, CanBeCancelled) {
  test::SurfaceScene s("cube.obj");
  samples::SampleStore store(*s.atlas);
  const reconstruct::Reconstructor r(store);
  int calls = 0;
  auto image = renderReconstruction(r, *s.scene, viewOf(s, Vec3::UnitZ(), 64, 48), {},
                                    [&](double) { return ++calls < 2; });
  EXPECT_FALSE(image.has_value());
  EXPECT_GE(calls, 2);
}

}  // namespace
}  // namespace aspect::render
