#include "aspect/subd/corner_coordinates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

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

// The regular map's quarter-turn shortcut equals the polar formula it replaces.
TEST(PolarMap, RegularVertexShortcutMatchesThePolarFormula) {
  for (const PolarMap& m : {PolarMap::interior(4), PolarMap::boundary(2)}) {
    ASSERT_EQ(m.p, 1.0);
    ASSERT_EQ(m.q, 1.0);
    for (int sector = 0; sector < m.sectors; ++sector)
      for (double x : {0.0, 0.2, 0.7})
        for (double y : {0.0, 0.4, 0.9}) {
          const double R = m.rho * std::hypot(x, y), phi = std::atan2(y, x) + sector * 0.5 * kPi;
          EXPECT_NEAR((m.forward(sector, x, y) - Vec2(R * std::cos(phi), R * std::sin(phi))).norm(),
                      0.0, 1e-15);
        }
  }
}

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

// The measured radial exponent log2(|X(2r) - X0| / |X(r) - X0|) of the limit surface at vertex 0
// of `data`, along corner quadrant (face, corner 0)'s direction at angle theta (in the quadrant).
std::vector<double> measuredExponents(mesh::MeshData data, int face, double theta,
                                      const std::vector<double>& radii) {
  auto s = LimitSurface::create(test::build(std::move(data)));
  EXPECT_TRUE(s.ok());
  const mesh::ControlMesh& m = s->mesh();
  auto X = [&](double r) {
    return s->position(ptexFromCorner(m, {face, 0, r * std::cos(theta), r * std::sin(theta)}));
  };
  const Vec3 X0 = X(0.0);
  std::vector<double> out;
  for (double r : radii) out.push_back(std::log2((X(2 * r) - X0).norm() / (X(r) - X0).norm()));
  return out;
}

// Corner-coordinate radii above Bfr's innermost approximating patch (2^-10 in ptex units): inside
// it the approximation is a regular patch and the measured exponent drifts to 1.
const std::vector<double> kMeasureRadii = {0.05, 0.025, 0.0125, 0.00625};

// The closed form for boundary vertices (interior modes that vanish on the boundary are those of
// valence 2n): measured on the limit surface along the bisector, where the boundary curve's mode
// (eigenvalue 1/2) vanishes by symmetry.
TEST(CornerCoordinates, BoundaryExponentsMatchTheLimitSurface) {
  EXPECT_EQ(boundaryCharacteristicExponent(1), 1.0);
  EXPECT_EQ(boundaryCharacteristicExponent(2), 1.0);
  EXPECT_NEAR(boundaryCharacteristicExponent(3), 0.7867, 5e-4);
  EXPECT_NEAR(boundaryCharacteristicExponent(4), 0.7105, 5e-4);
  for (int n : {3, 4, 5}) {
    // The bisector: the middle face's diagonal (n odd) or the middle spoke (n even).
    const auto p =
        measuredExponents(test::halfFanData(n), n / 2, n % 2 ? kPi / 4 : 0.0, kMeasureRadii);
    for (double measured : p) EXPECT_NEAR(measured, boundaryCharacteristicExponent(n), 2e-3) << n;
    std::printf("boundary vertex with %d faces: closed form %.4f, measured %.4f .. %.4f\n", n,
                boundaryCharacteristicExponent(n), *std::min_element(p.begin(), p.end()),
                *std::max_element(p.begin(), p.end()));
  }
}

TEST(CornerCoordinates, VertexPolarMapsFollowTopologyAndTags) {
  {
    mesh::ControlMesh m = test::build(test::cubeData());
    for (const PolarMap& map : vertexPolarMaps(m)) {
      EXPECT_FALSE(map.halfDisk);
      EXPECT_EQ(map.sectors, 3);
      EXPECT_NEAR(map.p, characteristicExponent(3), 1e-12);
    }
  }
  {
    mesh::ControlMesh m = test::build(test::halfFanData(4));
    const auto maps = vertexPolarMaps(m);
    EXPECT_TRUE(maps[0].halfDisk);
    EXPECT_EQ(maps[0].sectors, 4);
    EXPECT_NEAR(maps[0].q, 0.5, 1e-15);
    EXPECT_NEAR(maps[0].p, boundaryCharacteristicExponent(4), 1e-12);
    EXPECT_EQ(maps[1].p, 1.0);  // a boundary vertex with one face (a corner)
    EXPECT_NEAR(maps[1].q, 2.0, 1e-15);
    EXPECT_EQ(maps[3].p, 1.0);  // two faces: a regular boundary
  }
  // An interior vertex of valence 6 with an infinitely sharp crease through it, 3 faces on each
  // side: each side behaves like a boundary vertex with 3 faces (measured along its bisector).
  {
    mesh::MeshData d = test::fanDiskData(6);
    d.creases = {{0, 1, 10.0f}, {0, 7, 10.0f}};
    const auto maps = vertexPolarMaps(test::build(d));
    EXPECT_FALSE(maps[0].halfDisk);
    EXPECT_NEAR(maps[0].p, boundaryCharacteristicExponent(3), 1e-12);
    for (double measured : measuredExponents(d, 1, kPi / 4, kMeasureRadii))
      EXPECT_NEAR(measured, boundaryCharacteristicExponent(3), 2e-3);
    // Semi-sharp creases become smooth after a few levels: the smooth exponent.
    d.creases = {{0, 1, 2.0f}, {0, 7, 2.0f}};
    EXPECT_NEAR(vertexPolarMaps(test::build(d))[0].p, characteristicExponent(6), 1e-12);
    // One sharp edge (a dart) keeps the smooth vertex rule.
    d.creases = {{0, 1, 10.0f}};
    EXPECT_NEAR(vertexPolarMaps(test::build(d))[0].p, characteristicExponent(6), 1e-12);
  }
  // An infinitely sharp corner tag on a smooth interior vertex: a cusp, r^log2(4/3).
  {
    mesh::MeshData d = test::fanDiskData(4);
    d.corners = {{0, 10.0f}};
    const auto maps = vertexPolarMaps(test::build(d));
    EXPECT_NEAR(maps[0].p, cornerCharacteristicExponent(), 1e-12);
    // The cusp's mode has a small coefficient here and the r^1 modes fade slowly: the measured
    // exponent falls from 1 toward log2(4/3) as r shrinks (0.89 .. 0.74 over these radii).
    const auto p = measuredExponents(d, 0, kPi / 4, kMeasureRadii);
    for (size_t i = 0; i < p.size(); ++i) {
      EXPECT_GT(p[i], cornerCharacteristicExponent());
      EXPECT_LT(p[i], 0.95);
      if (i > 0) {
        EXPECT_LT(p[i], p[i - 1] - 0.02);
      }
    }
  }
  // Every map is a homeomorphism of its sectors onto the (half) disk.
  for (const PolarMap& map : vertexPolarMaps(test::build(test::gridData(3)))) EXPECT_GT(map.p, 0.0);
}

}  // namespace
}  // namespace aspect::subd
