#include "aspect/manifold/frame.h"

#include <gtest/gtest.h>

#include <random>

namespace aspect::manifold {
namespace {

Frame tiltedFrame() {
  Frame f;
  EXPECT_TRUE(Frame::fromNormalAndTangent(Vec3(0.2, 1.0, 0.3), Vec3(1.0, 0.1, -0.4), &f));
  return f;
}

TEST(Frame, IsRightHandedOrthonormalWithBEqualTCrossN) {
  Frame f = tiltedFrame();
  EXPECT_NEAR(f.T.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.N.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.T.dot(f.N), 0.0, 1e-12);
  EXPECT_NEAR((f.B - f.T.cross(f.N)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.N.dot(Vec3(0.2, 1.0, 0.3).normalized()), 1.0, 1e-12);
}

TEST(Frame, DegenerateInputIsRefused) {
  Frame f;
  EXPECT_FALSE(Frame::fromNormalAndTangent(Vec3::Zero(), Vec3::UnitX(), &f));
  EXPECT_FALSE(Frame::fromNormalAndTangent(Vec3::UnitY(), Vec3::UnitY(), &f));
}

TEST(Stereographic, NormalGoesToTheOriginAndTheHemisphereIntoTheDisk) {
  Frame f = tiltedFrame();
  EXPECT_NEAR(stereographic(f, f.N).norm(), 0.0, 1e-12);
  EXPECT_NEAR(stereographic(f, f.T).norm(), 1.0, 1e-12);  // the horizon is the unit circle
  std::mt19937 rng(5);
  std::normal_distribution<double> G;
  for (int i = 0; i < 10000; ++i) {
    Vec3 d(G(rng), G(rng), G(rng));
    d.normalize();
    const Vec2 uv = stereographic(f, d);
    if (d.dot(f.N) > 0) {
      EXPECT_LT(uv.norm(), 1.0);
    }
    if (d.dot(f.N) > -0.999) {
      EXPECT_NEAR((inverseStereographic(f, uv) - d).norm(), 0.0, 1e-9);
    }
  }
}

TEST(Stereographic, MatchesThePapersFormula) {
  Frame f;  // identity frame: T = x, N = y, B = z
  Vec3 d = Vec3(0.3, 0.8, -0.2).normalized();
  Vec2 uv = stereographic(f, d);
  EXPECT_NEAR(uv.x(), d.x() / (1 + d.y()), 1e-15);
  EXPECT_NEAR(uv.y(), d.z() / (1 + d.y()), 1e-15);
}

}  // namespace
}  // namespace aspect::manifold
