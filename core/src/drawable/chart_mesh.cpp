#include "aspect/drawable/chart_mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "aspect/compress/image_representation.h"
#include "aspect/subd/corner_coordinates.h"

namespace aspect::drawable {
namespace {

// A triangle's corners are read a hair inside it: a corner on a ptex face's quadrant boundary
// would otherwise be given the neighbouring quadrant's corner coordinates, and a chart's
// coordinates of one triangle must come from one quadrant to be interpolable.
constexpr float kInset = 1e-5f;

struct Corner {
  subd::CornerPoint point;
  manifold::ChartPoints charts;
};

// The triangle's corners with the charts that cover all three (at most kChartsPerVertex).
void fillTriangle(const manifold::Atlas& atlas, const std::array<Corner, 3>& corners,
                  const std::function<bool(int)>& drawsChart, ChartVertex* out) {
  std::array<int, 12> candidates{};
  int count = 0;
  for (const Corner& c : corners)
    for (const manifold::ChartPoint& cp : c.charts)
      if (std::find(candidates.begin(), candidates.begin() + count, cp.chart) ==
          candidates.begin() + count)
        candidates[count++] = cp.chart;
  int slot = 0;
  for (int k = 0; k < count && slot < kChartsPerVertex; ++k) {
    const int chart = candidates[k];
    if (drawsChart && !drawsChart(chart)) continue;
    Vec2 st[3];
    double weight[3];
    bool inside = true;
    for (int i = 0; i < 3 && inside; ++i) {
      const manifold::ChartPoints& cps = corners[i].charts;
      const auto it = std::find_if(cps.begin(), cps.end(),
                                   [&](const manifold::ChartPoint& p) { return p.chart == chart; });
      if (it != cps.end()) {
        st[i] = it->st;
        weight[i] = it->weight;
      } else if (auto s = atlas.chartFromCorner(chart, corners[i].point)) {
        st[i] = *s;  // in the chart's domain but not among the point's charts: weight 0 there
        weight[i] = 0.0;
      } else {
        inside = false;  // the triangle leaves the chart's domain: the others cover it
      }
    }
    if (!inside) continue;
    for (int i = 0; i < 3; ++i) {
      const Vec2 g = compress::gridFromChart(atlas, chart, st[i]);
      out[i].grid[slot][0] = float(g.x());
      out[i].grid[slot][1] = float(g.y());
      out[i].weight[slot] = float(weight[i]) + kDomainWeight;
      out[i].chart[slot] = chart;
    }
    ++slot;
  }
}

struct Key {
  uint32_t vertex;
  std::array<int32_t, kChartsPerVertex> charts;
  bool operator==(const Key&) const = default;
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    size_t h = k.vertex;
    for (int32_t c : k.charts) h = h * 1000003u + size_t(uint32_t(c));
    return h;
  }
};

}  // namespace

ChartMesh ChartMesh::build(const manifold::Atlas& atlas, const raycast::Tessellation& tessellation,
                           const std::function<bool(int chart)>& drawsChart) {
  ChartMesh mesh;
  const Bounds3& b = tessellation.bounds();
  mesh.origin_ = b.empty() ? Vec3::Zero() : Vec3(b.center());
  const std::vector<uint32_t>& triangles = tessellation.triangles();
  const mesh::ControlMesh& control = atlas.mesh();
  const int nt = tessellation.triangleCount();
  std::vector<ChartVertex> corners3(size_t(nt) * 3);
  tbb::parallel_for(tbb::blocked_range<int>(0, nt, 1024), [&](const tbb::blocked_range<int>& r) {
    for (int t = r.begin(); t < r.end(); ++t) {
      ChartVertex* out = &corners3[size_t(t) * 3];
      std::array<Corner, 3> corners;
      const float third = 1.0f / 3.0f;
      const float bary[3][2] = {{0, 0}, {1, 0}, {0, 1}};
      for (int i = 0; i < 3; ++i) {
        const float b1 = bary[i][0] + kInset * (third - bary[i][0]);
        const float b2 = bary[i][1] + kInset * (third - bary[i][1]);
        corners[i].point = subd::cornerFromPtex(control, tessellation.ptexAt(t, b1, b2));
        corners[i].charts = atlas.chartsAt(corners[i].point);
        const Vec3 p = tessellation.vertex(int(triangles[size_t(t) * 3 + i])) - mesh.origin_;
        for (int c = 0; c < 3; ++c) out[i].position[c] = float(p[c]);
        for (int k = 0; k < kChartsPerVertex; ++k) {
          out[i].grid[k][0] = out[i].grid[k][1] = 0.0f;
          out[i].weight[k] = 0.0f;
          out[i].chart[k] = -1;
        }
      }
      fillTriangle(atlas, corners, drawsChart, out);
    }
  });
  // Share corners that are the same tessellation vertex with the same charts (the triangles of
  // one quadrant): about six triangles a vertex instead of three vertices a triangle.
  std::unordered_map<Key, uint32_t, KeyHash> shared;
  shared.reserve(size_t(tessellation.vertexCount()) * 2);
  mesh.indices_.resize(corners3.size());
  for (size_t i = 0; i < corners3.size(); ++i) {
    const ChartVertex& cv = corners3[i];
    const Key key{triangles[i], {cv.chart[0], cv.chart[1], cv.chart[2], cv.chart[3]}};
    auto [it, added] = shared.try_emplace(key, uint32_t(mesh.vertices_.size()));
    if (added) {
      mesh.vertices_.push_back(cv);
      mesh.localBounds_.add(Vec3(cv.position[0], cv.position[1], cv.position[2]));
    }
    mesh.indices_[i] = it->second;
  }
  return mesh;
}

ChartMesh ChartMesh::buildForDisplay(const manifold::Atlas& atlas,
                                     const std::function<bool(int chart)>& drawsChart,
                                     double relativeTolerance, int minSegmentsPerEdge) {
  raycast::TessellationOptions options;
  options.relativeTolerance = relativeTolerance;
  // The floor costs up to 2 floor^2 triangles a ptex face: on a large mesh it is lowered to keep
  // under kDisplayFloorTriangles, and the tolerance alone decides (its triangles are far smaller
  // than a CPU rasteriser's pixels there anyway).
  const int ptexFaces = std::max(1, atlas.surface().ptexFaceCount());
  const int affordable = int(std::sqrt(double(kDisplayFloorTriangles) / (2.0 * ptexFaces)));
  options.minSegmentsPerEdge = std::max(2, std::min(minSegmentsPerEdge, affordable & ~1));
  return build(atlas, raycast::Tessellation::build(atlas.surface(), options), drawsChart);
}

}  // namespace aspect::drawable
