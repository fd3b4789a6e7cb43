#include "aspect/manifold/blend.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aspect::manifold {
namespace {

TEST(Blend, PsiIsAFlatStepFromOneToZero) {
  EXPECT_EQ(psi(-1.0), 1.0);
  EXPECT_EQ(psi(0.0), 1.0);
  EXPECT_EQ(psi(1.0), 0.0);
  EXPECT_EQ(psi(2.0), 0.0);
  EXPECT_NEAR(psi(0.5), 0.5, 1e-15);
  double previous = 1.0;
  for (int i = 1; i < 1000; ++i) {
    double t = i / 1000.0;
    double value = psi(t);
    EXPECT_LE(value, previous);
    EXPECT_NEAR(value + psi(1.0 - t), 1.0, 1e-12);  // symmetric about (1/2, 1/2)
    previous = value;
  }
}

// Flat at both ends: every derivative vanishes there, so finite differences near 0 and 1 are tiny.
TEST(Blend, PsiIsFlatAtItsEnds) {
  const double h = 1e-3;
  for (double t : {0.0, 1.0}) {
    const double d1 = (psi(t + h) - psi(t - h)) / (2 * h);
    const double d2 = (psi(t + h) - 2 * psi(t) + psi(t - h)) / (h * h);
    EXPECT_LT(std::abs(d1), 1e-100);
    EXPECT_LT(std::abs(d2), 1e-100);
  }
}

TEST(Blend, WindowMapsItsInterval) {
  EXPECT_EQ(window(0.2, 0.3, 0.95), 1.0);
  EXPECT_EQ(window(0.95, 0.3, 0.95), 0.0);
  EXPECT_NEAR(window(0.625, 0.3, 0.95), 0.5, 1e-15);
}

TEST(Blend, BumpsHaveTheirSupports) {
  BlendWindows w;
  EXPECT_EQ(vertexBump(w, 0.1, 0.2), 1.0);
  EXPECT_EQ(vertexBump(w, 0.96, 0.2), 0.0);
  EXPECT_EQ(edgeBump(w, 0.1, 0.05), 1.0);
  EXPECT_EQ(edgeBump(w, -0.1, -0.05), 1.0);
  EXPECT_EQ(edgeBump(w, 0.7, 0.0), 0.0);
  EXPECT_EQ(faceBump(w, 0.9, 0.8), 1.0);
  EXPECT_EQ(faceBump(w, 0.1, 0.8), 0.0);
}

// DESIGN.md: the smallest raw sum over a face is about 0.115, so normalising never divides by 0.
TEST(Blend, RawSumOverACornerQuadrantStaysPositive) {
  BlendWindows w;
  double smallest = 1e9;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j) {
      double x = i / 400.0, y = j / 400.0;
      // The edge chart of whichever half-quadrant the point is in.
      double edge = x > y ? edgeBump(w, x - 1, y) : edgeBump(w, 1 - y, x);
      smallest = std::min(smallest, vertexBump(w, x, y) + edge + faceBump(w, x, y));
    }
  EXPECT_GT(smallest, 0.1);
  EXPECT_LT(smallest, 0.13);
}

}  // namespace
}  // namespace aspect::manifold
