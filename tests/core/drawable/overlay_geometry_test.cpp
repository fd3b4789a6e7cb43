#include "aspect/drawable/overlay_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <set>

#include "test_scene.h"

namespace aspect::drawable {
namespace {

// The chart (mesh slot) weighing most at barycentric point b of a triangle, and the margin to
// the next.
std::pair<int, float> strongest(const ChartMesh& mesh, int tri, const std::array<float, 3>& b) {
  int best = -1;
  float first = -1.0f, second = -1.0f;
  for (int k = 0; k < kChartsPerVertex; ++k) {
    if (mesh.corner(tri, 0).chart[k] < 0) continue;
    float w = 0.0f;
    for (int i = 0; i < 3; ++i) w += b[i] * mesh.corner(tri, i).weight[k];
    if (w > first) {
      second = first;
      first = w;
      best = mesh.corner(tri, 0).chart[k];
    } else {
      second = std::max(second, w);
    }
  }
  return {best, first - second};
}

// The barycentric coordinates of p in the triangle if p lies in it (within `tolerance`).
std::optional<std::array<float, 3>> inside(const ChartMesh& mesh, int tri, const Vec3& world,
                                           double tolerance) {
  auto corner = [&](int i) -> Vec3 {
    return mesh.origin() + Eigen::Map<const Vec3f>(mesh.corner(tri, i).position).cast<double>();
  };
  const Vec3 a = corner(0), e1 = corner(1) - a, e2 = corner(2) - a, d = world - a;
  const Vec3 n = e1.cross(e2);
  if (n.norm() == 0.0 || std::abs(d.dot(n.normalized())) > tolerance) return std::nullopt;
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
  const double det = d11 * d22 - d12 * d12;
  const double v = (d22 * d.dot(e1) - d12 * d.dot(e2)) / det;
  const double w = (d11 * d.dot(e2) - d12 * d.dot(e1)) / det;
  const double eps = 1e-4;
  if (v < -eps || w < -eps || v + w > 1 + eps) return std::nullopt;
  return std::array<float, 3>{float(1 - v - w), float(v), float(w)};
}

// The segments are exactly where the strongest chart changes: at each segment's middle two
// charts weigh the same and no other more, and every triangle in which the strongest chart
// changes holds a segment.
TEST(OverlayGeometry, ChartBoundariesAreWhereTheStrongestChartChanges) {
  test::SurfaceScene s("cube.obj");
  raycast::TessellationOptions coarse;
  coarse.relativeTolerance = 2e-2;
  const ChartMesh mesh = ChartMesh::build(*s.atlas, raycast::Tessellation::build(*s.limit, coarse));
  const std::vector<Vec3> segments = chartBoundarySegments(mesh);
  ASSERT_FALSE(segments.empty());
  ASSERT_EQ(segments.size() % 2, 0u);
  const double diagonal = (mesh.localBounds().max - mesh.localBounds().min).norm();

  std::set<int> holding;  // triangles holding a segment's middle
  for (size_t i = 0; i < segments.size(); i += 2) {
    const Vec3 middle = 0.5 * (segments[i] + segments[i + 1]);
    bool found = false;
    for (int tri = 0; tri < mesh.triangleCount(); ++tri) {
      const auto b = inside(mesh, tri, middle, 1e-6 * diagonal);
      if (!b) continue;
      found = true;
      holding.insert(tri);
      // Tied: the two largest weights differ by no more than float rounding.
      EXPECT_LT(strongest(mesh, tri, *b).second, 1e-4f) << "segment " << i / 2;
    }
    EXPECT_TRUE(found) << "segment " << i / 2 << " lies on no triangle";
  }
  int changing = 0;
  for (int tri = 0; tri < mesh.triangleCount(); ++tri) {
    // The strongest chart at the corners and the middle; a clear change (not a near tie).
    std::set<int> strongestCharts;
    for (const std::array<float, 3>& b :
         {std::array<float, 3>{0.98f, 0.01f, 0.01f}, std::array<float, 3>{0.01f, 0.98f, 0.01f},
          std::array<float, 3>{0.01f, 0.01f, 0.98f}}) {
      const auto [chart, margin] = strongest(mesh, tri, b);
      if (margin > 1e-3f) strongestCharts.insert(chart);
    }
    if (strongestCharts.size() < 2) continue;
    ++changing;
    EXPECT_TRUE(holding.count(tri)) << "triangle " << tri << " changes chart without a boundary";
  }
  EXPECT_GT(changing, 20);
}

TEST(OverlayGeometry, ControlMeshSegmentsAreItsEdges) {
  const mesh::ControlMesh cube = test::loadExample("cube.obj");
  const std::vector<Vec3> segments = controlMeshSegments(cube);
  ASSERT_EQ(segments.size(), 24u);  // twelve edges
  for (size_t i = 0; i < segments.size(); i += 2) {
    // A cube's edges join corners that differ in exactly one coordinate.
    const Vec3 d = (segments[i] - segments[i + 1]).cwiseAbs();
    EXPECT_EQ((d.array() > 1e-12).count(), 1) << "edge " << i / 2;
  }
}

}  // namespace
}  // namespace aspect::drawable
