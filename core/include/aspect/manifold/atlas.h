#pragma once
// The manifold atlas of the limit surface ("corner coordinates", DESIGN.md section 3): one chart
// per mesh vertex, edge and face, about three overlapping at a typical point, with blend functions
// that sum to one. Every chart's embedding evaluates the exact limit surface through its chart
// map, so all charts agree on geometry.
//
// Lifetime: the atlas refers to its LimitSurface by address. The surface must outlive the atlas
// and must not be moved (or move-assigned to) while the atlas exists; create() refuses a
// temporary surface at compile time.
//
// Chart domains:
//  * vertex chart: a polar characteristic map of the vertex's corner quadrants onto the unit disk
//    (the upper half disk, a "sector", at a boundary vertex);
//  * edge chart: the diamond |s| + |t| < 1, affine in the corner coordinates of the faces sharing
//    the edge; s runs along the edge's first half-edge, t > 0 into that half-edge's face (only t >=
//    0, a half diamond, on a boundary edge);
//  * face chart: the square (s, t) = (2u - 1, 2v - 1) of a quad, a polar map around the centre of
//    an n-gon (unit disk).

#include <array>
#include <optional>
#include <vector>

#include "aspect/manifold/blend.h"
#include "aspect/manifold/chart_maps.h"
#include "aspect/manifold/frame.h"
#include "aspect/subd/limit_surface.h"

namespace aspect::manifold {

enum class ChartKind : unsigned char { Vertex, Edge, Face };
const char* toString(ChartKind kind);

// A point in one chart, with that chart's normalised blend weight there.
struct ChartPoint {
  int chart = -1;
  Vec2 st = Vec2::Zero();
  double weight = 0.0;
};

// The one to three charts whose domain contains a surface point.
struct ChartPoints {
  std::array<ChartPoint, 3> items;
  int count = 0;
  // The sum of the charts' raw bumps (after sharpness) before normalisation. The default
  // windows keep it above 0.11; at 0 the last chart (the face's) takes weight 1.
  double rawSum = 0.0;
  const ChartPoint* begin() const { return items.data(); }
  const ChartPoint* end() const { return items.data() + count; }
};

// Position and tangents of a chart's embedding X_c(s, t) = Limit(phi_c(s, t)).
struct ChartEmbedding {
  Vec3 position = Vec3::Zero();
  Vec3 dXds = Vec3::Zero(), dXdt = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  // outward unit normal of the limit surface
  subd::PtexCoord ptex;
};

class Atlas {
 public:
  // Charts exist for every vertex, edge and face that touches a face with a surface (not a hole).
  // The surface must outlive the atlas and stay where it is (see the lifetime note above).
  static Atlas create(const subd::LimitSurface& surface, const BlendOptions& options = {});
  static Atlas create(subd::LimitSurface&& surface, const BlendOptions& options = {}) = delete;

  int chartCount() const { return static_cast<int>(charts_.size()); }
  int chartCount(ChartKind kind) const { return kindCounts_[static_cast<int>(kind)]; }
  ChartKind kind(int chart) const { return charts_[chart].kind; }
  int element(int chart) const { return charts_[chart].element; }  // vertex, edge or face index
  int vertexChart(int v) const { return vertexChart_[v]; }         // -1 when there is none
  int edgeChart(int e) const { return edgeChart_[e]; }
  int faceChart(int f) const { return faceChart_[f]; }
  // The box that contains the chart's domain in (s, t).
  void domainBounds(int chart, Vec2* lo, Vec2* hi) const;
  // The characteristic map of vertex v's chart, or face f's (n-gons), cached at create().
  const PolarMap& vertexMap(int v) const { return vertexMaps_[v]; }
  const PolarMap& faceMap(int f) const { return faceMaps_[f]; }

  const BlendOptions& blendOptions() const { return options_; }
  void setBlendOptions(const BlendOptions& options) { options_ = options; }

  // Inverse map: the charts containing a surface point, their (s, t) and normalised weights.
  // The ptex face must be in range and (u, v) finite (checked: a programming error otherwise);
  // (u, v) is clamped to [0, 1]^2.
  ChartPoints chartsAt(const subd::PtexCoord& p) const;
  ChartPoints chartsAt(const CornerPoint& c) const;

  // Forward map: the surface point at (s, t) of a chart; nullopt outside the chart's domain.
  std::optional<CornerPoint> cornerFromChart(int chart, const Vec2& st) const;
  std::optional<subd::PtexCoord> ptexFromChart(int chart, const Vec2& st) const;
  // One chart's coordinates of a surface point; nullopt when the chart does not contain it.
  std::optional<Vec2> chartFromCorner(int chart, const CornerPoint& c) const;

  // The chart's raw bump (before sharpness and normalisation) at (s, t); 0 outside the domain.
  double rawBlend(int chart, const Vec2& st) const;
  // The chart's normalised weight at (s, t); 0 outside the domain.
  double weight(int chart, const Vec2& st) const;

  // The embedding and its tangents by the chain rule; nullopt outside the domain. A polar chart
  // (vertex, n-gon face) is singular at its centre and Bfr's innermost approximating patch makes
  // derivatives unreliable right next to an extraordinary vertex, so within corner-coordinate
  // radius kPolarTangentRadius of the centre the tangents are those at that radius in the same
  // chart direction (direction +s at the centre itself), where the characteristic map's plateau
  // holds. Position, normal and ptex are always those of (s, t) itself.
  static constexpr double kPolarTangentRadius = 1e-2;
  std::optional<ChartEmbedding> embed(int chart, const Vec2& st) const;
  // The local frame of seed section 4.2 at (s, t) of a chart: N the outward normal, T the chart's
  // s direction at its centre, carried into the local tangent plane by the smallest rotation
  // taking the centre's normal to the local normal. T depends on the normal alone, so it is
  // continuous everywhere in the chart and across every seam (it is undefined only where the
  // normal is the exact antipode of the centre's); to first order it is the reference's
  // projection into the tangent plane. B = T x N.
  std::optional<Frame> frame(int chart, const Vec2& st) const;
  // The same frame for a point of the chart whose outward normal is already known (every chart
  // at a surface point shares it), without evaluating the surface; nullopt where the chart's
  // reference tangent cannot be carried to that normal (frame() then falls back to dX/ds).
  std::optional<Frame> frameWithNormal(int chart, const Vec3& normal) const;

  const subd::LimitSurface& surface() const { return *surface_; }
  const mesh::ControlMesh& mesh() const { return surface_->mesh(); }
  size_t memoryBytes() const;

 private:
  struct ChartInfo {
    ChartKind kind;
    int element;
  };
  // d(x, y) / d(s, t) of the chart at st (whose corner point is c).
  Jacobian2 cornerFromChartJacobian(int chart, const Vec2& st, const CornerPoint& c) const;
  double rawBump(int chart, const CornerPoint& c, const Vec2& st) const;

  const subd::LimitSurface* surface_ = nullptr;
  BlendOptions options_;
  std::vector<ChartInfo> charts_;
  std::array<int, 3> kindCounts_{0, 0, 0};
  std::vector<int> vertexChart_, edgeChart_, faceChart_;
  std::vector<int> ringIndex_;        // per half-edge: its position in the ring of its start vertex
  std::vector<PolarMap> vertexMaps_;  // per vertex: its chart's characteristic map
  std::vector<PolarMap> faceMaps_;    // per face: the centre's map (used for n-gons)
  std::vector<Vec3> referenceTangent_;  // per chart: dX/ds at (0, 0), the frames' first axis
  std::vector<Vec3> referenceNormal_;   // per chart: the normal at (0, 0)
};

}  // namespace aspect::manifold
