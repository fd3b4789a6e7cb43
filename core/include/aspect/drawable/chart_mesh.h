#pragma once
// The limit surface as a renderer draws it with the atlas: triangles whose corners carry, for
// each of the (at most four) charts covering the triangle, the chart's grid coordinates and
// blend weight. A fragment looks each chart up and divides the weighted sum by the summed
// weights of the charts that have data there: the partition of unity of seed section 4,
// evaluated per vertex and interpolated per pixel. A GPU (or an exported asset's viewer) needs
// nothing else of the manifold.
//
// Why four: the triangles of the tessellation each lie in one corner quadrant of one ptex face
// (the grid's lines include the quadrant boundaries), and a quadrant is covered by exactly one
// vertex chart, two edge charts and one face chart.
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

inline constexpr int kChartsPerVertex = 4;

struct ChartVertex {
  float position[3];                // relative to ChartMesh::origin()
  float grid[kChartsPerVertex][2];  // each chart's grid coordinates, [0, 1]^2
  // Each chart's normalised blend weight, plus kDomainWeight inside its domain; 0 for a slot
  // without a chart.
  float weight[kChartsPerVertex];
  int32_t chart[kChartsPerVertex];  // the same for the triangle's three corners; -1: none
};

// Every chart whose domain holds a point gets at least this weight there, so where the charts
// with real weight have no data, a chart that does (with weight 0 there) still answers, as
// compress::ImageRepresentation::radiance falls back to it.
inline constexpr float kDomainWeight = 1e-6f;

// Drawing tolerates more error than ray casting (whose hits must land on the exact surface
// parameter): 1e-3 of the bounding-box diagonal is under two pixels for a model filling a
// 1280 x 800 view.
inline constexpr double kDisplayRelativeTolerance = 1e-3;
// A display triangle interpolates its corners' chart coordinates linearly, and the chart maps
// bend across a face however flat the surface is there, so every full mesh edge gets at least
// this many segments. Measured on the fish between its views, OpenGL against the CPU's exact
// lookup: 2 (the tolerance alone) 36.2-39.0 dB, 8 40.3-45.0 dB, 10 43.8-48.6 dB, 12 44.8-48.8 dB.
// On the fish the floor sets every face: 84,600 triangles.
inline constexpr int kDisplayMinSegmentsPerEdge = 10;
// The floor is lowered on meshes where it alone would make more triangles than this (from about
// 5,000 ptex faces on).
inline constexpr int kDisplayFloorTriangles = 1'000'000;
// While the camera moves, when the editor draws at half the size or less: on the fish 13,536
// triangles (a floor of 4 at a tolerance of 6e-3), whose half-size picture is not told apart from
// that of 30,456 (a floor of 6), and a frame in half the time of the display mesh's on a CPU
// rasteriser (triangles cost as much there as pixels).
inline constexpr double kNavigationRelativeTolerance = 6e-3;
inline constexpr int kNavigationMinSegmentsPerEdge = 4;

class ChartMesh {
 public:
  // `drawsChart` picks the charts worth drawing (for example, those with data); others are left
  // out, which the division by the summed weights absorbs. Runs in parallel.
  static ChartMesh build(const manifold::Atlas& atlas, const raycast::Tessellation& tessellation,
                         const std::function<bool(int chart)>& drawsChart = {});
  // build() on the atlas's surface tessellated at `relativeTolerance`, with at least
  // `minSegmentsPerEdge` (even) segments on every full mesh edge.
  static ChartMesh buildForDisplay(const manifold::Atlas& atlas,
                                   const std::function<bool(int chart)>& drawsChart = {},
                                   double relativeTolerance = kDisplayRelativeTolerance,
                                   int minSegmentsPerEdge = kDisplayMinSegmentsPerEdge);

  const Vec3& origin() const { return origin_; }
  // The corners, shared by the triangles of one quadrant (which have the same charts), and
  // three indices per triangle; a GPU shades each shared corner once.
  const std::vector<ChartVertex>& vertices() const { return vertices_; }
  const std::vector<uint32_t>& indices() const { return indices_; }
  int triangleCount() const { return int(indices_.size() / 3); }
  const ChartVertex& corner(int triangle, int i) const {
    return vertices_[indices_[size_t(triangle) * 3 + i]];
  }
  // The bounding box of the positions (relative to origin()).
  const Bounds3& localBounds() const { return localBounds_; }
  size_t memoryBytes() const {
    return vertices_.capacity() * sizeof(ChartVertex) + indices_.capacity() * sizeof(uint32_t);
  }

 private:
  Vec3 origin_ = Vec3::Zero();
  Bounds3 localBounds_;
  std::vector<ChartVertex> vertices_;
  std::vector<uint32_t> indices_;
};

}  // namespace aspect::drawable
