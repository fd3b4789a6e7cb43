#include "aspect/camera/resection.h"

#include <gtest/gtest.h>

#include <random>

namespace aspect::camera {
namespace {

// Surface-like points spread through a box around the origin, seen by `truth`.
std::vector<Correspondence> picked(const Camera& truth, int count, double noisePixels = 0.0) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noisePixels > 0.0 ? noisePixels : 1.0);
  std::vector<Correspondence> points;
  while (int(points.size()) < count) {
    const Vec3 world(2.0 * u(rng), u(rng), 0.5 * u(rng));
    Vec2 pixel = truth.project(world).value();
    if (noisePixels > 0.0) pixel += Vec2(noise(rng), noise(rng));
    points.push_back({pixel, world});
  }
  return points;
}

const Camera& truth() {
  static const Camera c =
      Camera::lookAt(Vec3(1.0, 1.5, 6.0), Vec3(0.1, 0.0, 0.0), Vec3::UnitY(), 35.0, 800, 600)
          .value();
  return c;
}

// The view's camera is roughly right (eye a little off, a wider lens, a slight roll).
Camera roughGuess() {
  return Camera::lookAt(Vec3(1.4, 1.2, 6.6), Vec3(0.0, 0.1, 0.1), Vec3(0.05, 1, 0), 42.0, 800, 600)
      .value();
}

TEST(Resection, FourExactPointsGiveTheCamera) {
  const auto points = picked(truth(), 4);
  const Resection r = solveCamera(roughGuess(), points).value();
  EXPECT_LT(r.rmsErrorPixels, 1e-3);
  EXPECT_LT((r.camera.position() - truth().position()).norm(), 1e-3);
  EXPECT_NEAR(r.camera.K()(0, 0), truth().K()(0, 0), 0.1);
  EXPECT_GT(r.camera.forward().dot(truth().forward()), 1.0 - 1e-8);
  EXPECT_EQ(r.camera.width(), 800);
}

TEST(Resection, NoisyPointsFitToTheirNoise) {
  const auto points = picked(truth(), 12, 0.5);
  const Resection r = solveCamera(roughGuess(), points).value();
  EXPECT_LT(r.rmsErrorPixels, 1.0);
  EXPECT_GT(r.rmsErrorPixels, 0.1);
  EXPECT_GE(r.worstErrorPixels, r.rmsErrorPixels);
  EXPECT_LT((r.camera.position() - truth().position()).norm(), 0.1);
}

TEST(Resection, TooFewOrCollinearPointsAreRefused) {
  auto three = picked(truth(), 3);
  auto few = solveCamera(roughGuess(), three);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.error().message.find("at least 4"), std::string::npos);
  std::vector<Correspondence> line;
  for (int i = 0; i < 5; ++i) {
    const Vec3 world(0.3 * i, 0.1 * i, 0.0);
    line.push_back({truth().project(world).value(), world});
  }
  auto collinear = solveCamera(roughGuess(), line);
  ASSERT_FALSE(collinear.ok());
  EXPECT_NE(collinear.error().message.find("one line"), std::string::npos);
}

}  // namespace
}  // namespace aspect::camera
