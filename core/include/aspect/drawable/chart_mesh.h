#pragma once
// The limit surface as a renderer draws it with the atlas: the tessellation's triangles once as
// plain geometry (for depth), and once per chart that covers them, each corner carrying that
// chart's grid coordinates and blend weight. Drawing the chart triangles with additive blending
// and dividing by the summed weights is the partition of unity of seed section 4, evaluated per
// vertex and interpolated per pixel; a GPU (or the export's viewer) needs nothing else of the
// manifold.
//
// Positions are stored relative to `origin()` (the surface's bounding-box centre) in float, so
// geometry far from the world origin keeps its precision; cameras are turned into matrices
// relative to the same origin (see gpu/surface_renderer.h).

#include <cstdint>
#include <functional>
#include <vector>

#include "aspect/manifold/atlas.h"
#include "aspect/raycast/tessellation.h"

namespace aspect::drawable {

struct ChartVertex {
  float position[3];  // relative to ChartMesh::origin()
  float grid[2];      // the chart's grid coordinates, [0, 1]^2 (compress::gridFromChart)
  float weight;       // the chart's normalised blend weight, plus kDomainWeight inside its domain
  int32_t chart;
};

// Every chart whose domain holds a point gets at least this weight there, so where the charts
// with real weight have no data, a chart that does (with weight 0 there) still answers, as
// compress::ImageRepresentation::radiance falls back to it.
inline constexpr float kDomainWeight = 1e-6f;

class ChartMesh {
 public:
  // `drawsChart` picks the charts worth drawing (for example, those with data); others are left
  // out, which the division by the summed weights absorbs. Runs in parallel.
  static ChartMesh build(const manifold::Atlas& atlas, const raycast::Tessellation& tessellation,
                         const std::function<bool(int chart)>& drawsChart = {});

  const Vec3& origin() const { return origin_; }
  // xyz per vertex of the tessellation, relative to origin(), and 3 indices per triangle.
  const std::vector<float>& positions() const { return positions_; }
  const std::vector<uint32_t>& triangles() const { return triangles_; }
  // Three per chart triangle, not indexed (a vertex's grid coordinates differ per chart).
  const std::vector<ChartVertex>& chartVertices() const { return chartVertices_; }
  int chartTriangleCount() const { return int(chartVertices_.size() / 3); }
  size_t memoryBytes() const;

 private:
  Vec3 origin_ = Vec3::Zero();
  std::vector<float> positions_;
  std::vector<uint32_t> triangles_;
  std::vector<ChartVertex> chartVertices_;
};

}  // namespace aspect::drawable
