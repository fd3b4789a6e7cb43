#include "aspect/drawable/chart_mesh.h"

#include <gtest/gtest.h>

#include <random>

#include "aspect/compress/image_representation.h"
#include "aspect/mesh/primitives.h"
#include "aspect/subd/corner_coordinates.h"
#include "test_scene.h"

namespace aspect::drawable {
namespace {

TEST(ChartMesh, TrianglesAreTheTessellationsRelativeToItsCentre) {
  test::SurfaceScene s("fish.obj");
  const raycast::Tessellation& tess = s.scene->tessellation();
  const ChartMesh mesh = ChartMesh::build(*s.atlas, tess);
  EXPECT_LT((mesh.origin() - tess.bounds().center()).norm(), 1e-12);
  ASSERT_EQ(mesh.triangleCount(), tess.triangleCount());
  for (int t = 0; t < tess.triangleCount(); t += 7)
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(mesh.corner(t, i).position[c] + mesh.origin()[c],
                    tess.vertex(int(tess.triangles()[size_t(t) * 3 + i]))[c], 1e-5);
}

// The charts of a triangle carry the partition of unity: at each corner their weights sum to 1
// (where every chart with weight there covers the whole triangle), and a triangle's three
// corners name the same charts.
TEST(ChartMesh, ChartWeightsAtEveryCornerSumToOne) {
  test::SurfaceScene s("fish.obj");
  const ChartMesh mesh = ChartMesh::build(*s.atlas, s.scene->tessellation());
  long whole = 0, corners = 0, slots = 0;
  for (int t = 0; t < mesh.triangleCount(); ++t) {
    const ChartVertex v[3] = {mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)};
    for (int i = 0; i < 3; ++i) {
      double sum = 0.0;
      for (int k = 0; k < kChartsPerVertex; ++k) {
        EXPECT_EQ(v[i].chart[k], v[0].chart[k]);
        if (v[i].chart[k] < 0) {
          EXPECT_EQ(v[i].weight[k], 0.0f);
          continue;
        }
        sum += v[i].weight[k] - kDomainWeight;
        slots += i == 0;
      }
      EXPECT_LT(sum, 1.0 + 1e-5);
      whole += std::abs(sum - 1.0) < 1e-5;
      ++corners;
    }
  }
  EXPECT_GT(whole, 0.99 * corners);
  EXPECT_GT(slots, 2 * mesh.triangleCount());  // charts overlap: most triangles have several
  // Corners are shared within quadrants: far fewer than three a triangle.
  EXPECT_LT(mesh.vertices().size(), size_t(mesh.triangleCount()));
}

// A triangle's grid coordinates, interpolated, follow each chart's own map inside it.
TEST(ChartMesh, InterpolatedGridCoordinatesFollowTheChartMap) {
  test::SurfaceScene s("fish.obj");
  const raycast::Tessellation& tess = s.scene->tessellation();
  const ChartMesh mesh = ChartMesh::build(*s.atlas, tess);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, mesh.triangleCount() - 1);
  double worst = 0.0;
  int checked = 0;
  for (int n = 0; n < 3000; ++n) {
    const int t = pick(rng);
    const ChartVertex v[3] = {mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)};
    const subd::PtexCoord p = tess.ptexAt(t, 1.0f / 3, 1.0f / 3);
    const subd::CornerPoint centre = subd::cornerFromPtex(s.atlas->mesh(), p);
    for (int k = 0; k < kChartsPerVertex; ++k) {
      if (v[0].chart[k] < 0) continue;
      const Vec2 interpolated =
          (Vec2(v[0].grid[k][0], v[0].grid[k][1]) + Vec2(v[1].grid[k][0], v[1].grid[k][1]) +
           Vec2(v[2].grid[k][0], v[2].grid[k][1])) /
          3.0;
      const auto st = s.atlas->chartFromCorner(v[0].chart[k], centre);
      ASSERT_TRUE(st);
      const Vec2 exact = compress::gridFromChart(*s.atlas, v[0].chart[k], *st);
      worst = std::max(worst, (interpolated - exact).norm());
      ++checked;
    }
  }
  EXPECT_GT(checked, 6000);
  // A chart spans its grid's unit square; a slice of 8 cells x 3 texels has texels 1/24 apart.
  EXPECT_LT(worst, 0.01);
}

TEST(ChartMesh, LeavesOutTheChartsItIsToldTo) {
  test::SurfaceScene s("cube.obj");
  const ChartMesh mesh =
      ChartMesh::build(*s.atlas, s.scene->tessellation(), [](int chart) { return chart % 2 == 0; });
  int drawn = 0;
  for (const ChartVertex& v : mesh.vertices())
    for (int k = 0; k < kChartsPerVertex; ++k) {
      if (v.chart[k] < 0) continue;
      EXPECT_EQ(v.chart[k] % 2, 0);
      ++drawn;
    }
  EXPECT_GT(drawn, 0);
}

// The floor of segments per full edge gives a quad at least floor^2 grid cells of two triangles
// and each of an n-gon's sub-faces (floor / 2)^2; the navigation mesh is far coarser.
TEST(ChartMesh, DisplayMeshesKeepTheirFloorOfSegments) {
  test::SurfaceScene s("fish.obj");
  const ChartMesh display = ChartMesh::buildForDisplay(*s.atlas);
  const mesh::ControlMesh& m = s.limit->mesh();
  const int floor = kDisplayMinSegmentsPerEdge, half = floor / 2;
  int atTheFloor = 0;
  for (int f = 0; f < m.faceCount(); ++f)
    atTheFloor += m.faceSize(f) == 4 ? 2 * floor * floor : m.faceSize(f) * 2 * half * half;
  EXPECT_GE(display.triangleCount(), atTheFloor);
  const ChartMesh navigation = ChartMesh::buildForDisplay(
      *s.atlas, {}, kNavigationRelativeTolerance, kNavigationMinSegmentsPerEdge);
  EXPECT_LT(navigation.triangleCount(), display.triangleCount() / 4);
  EXPECT_GT(navigation.triangleCount(), 0);
}

// On a large mesh the floor alone would make millions of triangles: it is lowered to stay under
// kDisplayFloorTriangles (10,000 quads: at most 6 segments instead of 10, 2 million triangles).
TEST(ChartMesh, ALargeMeshLowersTheFloor) {
  test::SurfaceScene s(
      std::move(mesh::ControlMesh::create(mesh::torusMeshData(100, 100, 3.0, 1.0), "t")).value());
  const ChartMesh display = ChartMesh::buildForDisplay(*s.atlas);
  EXPECT_LE(display.triangleCount(), kDisplayFloorTriangles);
  EXPECT_GE(display.triangleCount(), 2 * 4 * 4 * s.limit->ptexFaceCount());
}

}  // namespace
}  // namespace aspect::drawable
