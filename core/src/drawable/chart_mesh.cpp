#include "aspect/drawable/chart_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <optional>

#include "aspect/compress/image_representation.h"
#include "aspect/subd/corner_coordinates.h"

namespace aspect::drawable {
namespace {

// A triangle's corners are read a hair inside it: a corner on a ptex face's quadrant boundary
// would otherwise be given the neighbouring quadrant's corner coordinates, and a chart's
// coordinates of one triangle must come from one quadrant to be interpolable.
constexpr float kInset = 1e-5f;

struct CornerCharts {
  subd::CornerPoint corner;
  manifold::ChartPoints charts;
};

void appendChartTriangles(const manifold::Atlas& atlas, const std::array<CornerCharts, 3>& corners,
                          const float* positions, const uint32_t* indices,
                          const std::function<bool(int)>& drawsChart,
                          std::vector<ChartVertex>& out) {
  std::array<int, 9> seen{};
  int seenCount = 0;
  for (const CornerCharts& cc : corners)
    for (const manifold::ChartPoint& cp : cc.charts) {
      if (std::find(seen.begin(), seen.begin() + seenCount, cp.chart) != seen.begin() + seenCount)
        continue;
      seen[seenCount++] = cp.chart;
    }
  for (int k = 0; k < seenCount; ++k) {
    const int chart = seen[k];
    if (drawsChart && !drawsChart(chart)) continue;
    std::array<ChartVertex, 3> tri;
    bool inside = true;
    for (int i = 0; i < 3 && inside; ++i) {
      const manifold::ChartPoints& cps = corners[i].charts;
      const auto it = std::find_if(cps.begin(), cps.end(),
                                   [&](const manifold::ChartPoint& p) { return p.chart == chart; });
      Vec2 st;
      double weight = 0.0;
      if (it != cps.end()) {
        st = it->st;
        weight = it->weight;
      } else if (auto s = atlas.chartFromCorner(chart, corners[i].corner)) {
        st = *s;  // in the chart's domain but not among the point's charts: weight 0 there
      } else {
        inside = false;  // the triangle leaves the chart's domain: leave it to the others
        break;
      }
      const Vec2 g = compress::gridFromChart(atlas, chart, st);
      ChartVertex& v = tri[i];
      const float* p = positions + size_t(indices[i]) * 3;
      std::copy(p, p + 3, v.position);
      v.grid[0] = float(g.x());
      v.grid[1] = float(g.y());
      v.weight = float(weight) + kDomainWeight;
      v.chart = chart;
    }
    if (inside) out.insert(out.end(), tri.begin(), tri.end());
  }
}

}  // namespace

ChartMesh ChartMesh::build(const manifold::Atlas& atlas, const raycast::Tessellation& tessellation,
                           const std::function<bool(int chart)>& drawsChart) {
  ChartMesh mesh;
  const Bounds3& b = tessellation.bounds();
  mesh.origin_ = b.empty() ? Vec3::Zero() : Vec3(b.center());
  const std::vector<float>& v = tessellation.vertices();
  const int nv = tessellation.vertexCount();
  mesh.positions_.resize(size_t(nv) * 3);
  for (int i = 0; i < nv; ++i)
    for (int c = 0; c < 3; ++c)
      mesh.positions_[size_t(i) * 3 + c] = float(double(v[size_t(i) * 3 + c]) - mesh.origin_[c]);
  mesh.triangles_ = tessellation.triangles();

  const mesh::ControlMesh& control = atlas.mesh();
  const int nt = tessellation.triangleCount();
  tbb::combinable<std::vector<std::pair<int, std::vector<ChartVertex>>>> parts;
  tbb::parallel_for(tbb::blocked_range<int>(0, nt, 2048), [&](const tbb::blocked_range<int>& r) {
    std::vector<ChartVertex> out;
    out.reserve(size_t(r.size()) * 9);
    for (int t = r.begin(); t < r.end(); ++t) {
      std::array<CornerCharts, 3> corners;
      const float third = 1.0f / 3.0f;
      const float bary[3][2] = {{0, 0}, {1, 0}, {0, 1}};
      for (int i = 0; i < 3; ++i) {
        const float b1 = bary[i][0] + kInset * (third - bary[i][0]);
        const float b2 = bary[i][1] + kInset * (third - bary[i][1]);
        corners[i].corner = subd::cornerFromPtex(control, tessellation.ptexAt(t, b1, b2));
        corners[i].charts = atlas.chartsAt(corners[i].corner);
      }
      appendChartTriangles(atlas, corners, mesh.positions_.data(), mesh.triangles_.data() + 3 * t,
                           drawsChart, out);
    }
    parts.local().emplace_back(r.begin(), std::move(out));
  });
  // Deterministic order (by first triangle), whatever the scheduling.
  std::vector<std::pair<int, std::vector<ChartVertex>>> all;
  parts.combine_each([&](auto& list) {
    for (auto& p : list) all.push_back(std::move(p));
  });
  std::sort(all.begin(), all.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  size_t total = 0;
  for (const auto& p : all) total += p.second.size();
  mesh.chartVertices_.reserve(total);
  for (const auto& p : all)
    mesh.chartVertices_.insert(mesh.chartVertices_.end(), p.second.begin(), p.second.end());
  return mesh;
}

size_t ChartMesh::memoryBytes() const {
  return positions_.capacity() * sizeof(float) + triangles_.capacity() * sizeof(uint32_t) +
         chartVertices_.capacity() * sizeof(ChartVertex);
}

}  // namespace aspect::drawable
