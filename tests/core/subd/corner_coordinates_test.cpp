#include "aspect/subd/corner_coordinates.h"

#include <gtest/gtest.h>

#include <random>

#include "test_meshes.h"

namespace aspect::subd {
namespace {

TEST(CornerCoordinates, CharacteristicExponentsMatchTheEigenvalues) {
  EXPECT_NEAR(characteristicExponent(3), 1.2860, 5e-4);
  EXPECT_NEAR(characteristicExponent(4), 1.0, 1e-12);
  EXPECT_NEAR(characteristicExponent(5), 0.8625, 5e-4);
  EXPECT_GT(characteristicExponent(5), characteristicExponent(6));
}

TEST(CornerCoordinates, CornerAndPtexRoundTrip) {
  mesh::ControlMesh m = test::build(test::pyramidData());  // a quad and triangles
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    subd::PtexCoord p{int(rng() % m.ptexFaceCount()), U(rng), U(rng)};
    CornerPoint c = cornerFromPtex(m, p);
    EXPECT_GE(c.x, 0.0);
    EXPECT_LE(c.x, 1.0);
    EXPECT_GE(c.y, 0.0);
    EXPECT_LE(c.y, 1.0);
    subd::PtexCoord back = ptexFromCorner(m, c);
    EXPECT_EQ(back.face, p.face);
    EXPECT_NEAR(back.u, p.u, 1e-15);
    EXPECT_NEAR(back.v, p.v, 1e-15);
  }
}

TEST(CornerCoordinates, QuadCornersMeetAtTheCentreAndFollowTheirEdges) {
  mesh::ControlMesh m = test::build(test::cubeData());
  for (int corner = 0; corner < 4; ++corner) {
    subd::PtexCoord centre = ptexFromCorner(m, {0, corner, 1.0, 1.0});
    EXPECT_DOUBLE_EQ(centre.u, 0.5);
    EXPECT_DOUBLE_EQ(centre.v, 0.5);
  }
  // Corner 1's origin is face vertex 1, ptex (1, 0); its x runs toward vertex 2, (1, 1).
  subd::PtexCoord origin = ptexFromCorner(m, {0, 1, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(origin.u, 1.0);
  EXPECT_DOUBLE_EQ(origin.v, 0.0);
  subd::PtexCoord alongX = ptexFromCorner(m, {0, 1, 1.0, 0.0});
  EXPECT_DOUBLE_EQ(alongX.u, 1.0);
  EXPECT_DOUBLE_EQ(alongX.v, 0.5);
}

TEST(CornerCoordinates, PtexFromCornerJacobianMatchesFiniteDifferences) {
  mesh::ControlMesh m = test::build(test::cubeData());
  const double h = 1e-6;
  for (int corner = 0; corner < 4; ++corner) {
    Jacobian2 j = ptexFromCornerJacobian(m, 0, corner);
    for (int axis = 0; axis < 2; ++axis) {
      CornerPoint a{0, corner, 0.4, 0.3}, b = a;
      (axis == 0 ? b.x : b.y) += h;
      subd::PtexCoord pa = ptexFromCorner(m, a), pb = ptexFromCorner(m, b);
      EXPECT_NEAR((pb.u - pa.u) / h, j(0, axis), 1e-8);
      EXPECT_NEAR((pb.v - pa.v) / h, j(1, axis), 1e-8);
    }
    EXPECT_GT(j.determinant(), 0.0);  // orientation preserving
  }
}

class PolarMapTest : public ::testing::TestWithParam<std::pair<int, bool>> {
 protected:
  PolarMap map() const {
    auto [k, boundary] = GetParam();
    return boundary ? PolarMap::boundary(k) : PolarMap::interior(k);
  }
};

TEST_P(PolarMapTest, ForwardAndInverseRoundTrip) {
  const PolarMap m = map();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    int sector = int(rng() % m.sectors);
    double x = U(rng), y = U(rng);
    Vec2 w = m.forward(sector, x, y);
    EXPECT_LE(w.norm(), 1.0 + 1e-12);
    if (m.halfDisk) {
      EXPECT_GE(w.y(), -1e-12);
    }
    auto back = m.inverse(w);
    ASSERT_TRUE(back.has_value());
    // Points on a sector boundary belong to either sector; compare the images instead.
    EXPECT_NEAR((m.forward(back->sector, back->x, back->y) - w).norm(), 0.0, 1e-12);
    if (std::min(x, y) > 1e-6) {
      EXPECT_EQ(back->sector, sector);
      EXPECT_NEAR(back->x, x, 1e-9);
      EXPECT_NEAR(back->y, y, 1e-9);
    }
  }
  EXPECT_NEAR(m.forward(0, 1.0, 1.0).norm(), 1.0, 1e-12);
}

TEST_P(PolarMapTest, SectorsMeetAlongSharedEdges) {
  const PolarMap m = map();
  for (int sector = 0; sector + 1 < m.sectors; ++sector)
    for (double y : {0.1, 0.5, 0.9}) {
      // Sector m's incoming edge is sector m+1's outgoing edge.
      EXPECT_NEAR((m.forward(sector, 0.0, y) - m.forward(sector + 1, y, 0.0)).norm(), 0.0, 1e-12);
    }
  if (!m.halfDisk) {
    EXPECT_NEAR((m.forward(m.sectors - 1, 0.0, 0.4) - m.forward(0, 0.4, 0.0)).norm(), 0.0, 1e-12);
  }
}

TEST_P(PolarMapTest, InverseJacobianMatchesFiniteDifferences) {
  const PolarMap m = map();
  const double h = 1e-7;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.05, 0.95);
  for (int i = 0; i < 200; ++i) {
    Vec2 w = m.forward(int(rng() % m.sectors), U(rng), U(rng));
    auto base = m.inverse(w);
    Jacobian2 j = m.inverseJacobian(w);
    for (int axis = 0; axis < 2; ++axis) {
      Vec2 w2 = w;
      w2[axis] += h;
      auto moved = m.inverse(w2);
      if (moved->sector != base->sector) continue;
      EXPECT_NEAR((moved->x - base->x) / h, j(0, axis), 1e-4 * (1 + std::abs(j(0, axis))));
      EXPECT_NEAR((moved->y - base->y) / h, j(1, axis), 1e-4 * (1 + std::abs(j(1, axis))));
    }
    EXPECT_GT(j.determinant(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Valences, PolarMapTest,
                         ::testing::Values(std::pair{3, false}, std::pair{4, false},
                                           std::pair{5, false}, std::pair{6, false},
                                           std::pair{1, true}, std::pair{2, true},
                                           std::pair{3, true}));

}  // namespace
}  // namespace aspect::subd
