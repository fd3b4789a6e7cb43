#pragma once
// A watertight triangle tessellation of the limit surface for ray casting: every ptex face becomes
// a regular grid as fine as its own curvature needs (graded toward vertices where the surface
// grows much faster than linearly, the cusps of infinitely sharp corner tags). Each mesh edge and
// n-gon spoke has one segment count, the finer of its two faces'; a face whose sides are finer
// than its interior is stitched to them by a ring of triangles. Points on shared boundaries
// (mesh edges, spokes, corners) are evaluated once and shared, so neighbouring faces meet
// without cracks. Each triangle remembers its ptex face and the (u, v) of its corners, so a hit
// maps back to the exact surface parameter.
//
// Written here rather than with OpenSubdiv's Bfr::Tessellation: every triangle must lie in one
// ptex face (Bfr tessellates an n-gon as a whole) and carry the characteristic-map warp and
// corner grading below, which Bfr's patterns know nothing of.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "aspect/subd/limit_surface.h"
#include "aspect/util/expected.h"

namespace aspect::raycast {

struct TessellationOptions {
  // Largest allowed distance between a point of a triangle and the limit surface at that
  // point's ptexAt coordinate, as a fraction of the control mesh's bounding-box diagonal. The
  // grid density is estimated from second derivatives, then raised until the error measured
  // on sample cells (every ptex face's corner cells and a spread of others) is within it; if
  // maxSegmentsPerEdge cannot reach it, a warning is logged. (Next to boundary extraordinary
  // vertices the ptex error can stay somewhat above the tolerance at any density; the distance
  // to the surface does not.)
  double relativeTolerance = 2e-4;
  int minSegmentsPerEdge = 2;  // per full mesh edge; always even
  int maxSegmentsPerEdge = 64;
  size_t memoryLimitBytes = 0;  // 0: what this process can allocate (create)
};

struct TriangleParam {
  int ptexFace = -1;
  float u[3] = {0, 0, 0};
  float v[3] = {0, 0, 0};
  // Next to an extraordinary vertex (or an n-gon's centre) the limit surface is far from linear
  // in (u, v) but close to linear in the vertex's characteristic map w = r^p e^(i q theta)
  // (DESIGN.md section 3), with (r, theta) polar around that ptex corner. Triangles within a
  // quarter of the face (max norm) of such a corner interpolate w instead of (u, v): the ptex
  // coordinate of a hit is then as accurate there as elsewhere (plain interpolation is off by
  // ~h^p next to the vertex, several times the tolerance). warpCorner: -1 for none, else the
  // corner 0: (0,0), 1: (1,0), 2: (1,1), 3: (0,1).
  int8_t warpCorner = -1;
  float warpP = 1.0f, warpQ = 1.0f;
};

class Tessellation {
 public:
  // Refuses, before allocating, a tessellation that would need more memory than
  // options.memoryLimitBytes (0: what this process can allocate), naming both.
  static Expected<Tessellation> create(const subd::LimitSurface& surface,
                                       const TessellationOptions& options = {});
  // create() where running out of memory is a programming error (checked).
  static Tessellation build(const subd::LimitSurface& surface,
                            const TessellationOptions& options = {});

  // Vertices are kept in single precision in a frame of the control mesh's own (its centre, a
  // unit near its size: util/math.h), so a model anywhere and of any size keeps its shape.
  const LocalFrame& frame() const { return frame_; }
  // xyz per vertex in frame(), plus 16 bytes of readable padding at the end (Embree reads past
  // the last).
  const std::vector<float>& vertices() const { return vertices_; }
  // Vertex v in world coordinates.
  Vec3 vertex(int v) const;
  int vertexCount() const { return vertexCount_; }
  const std::vector<uint32_t>& triangles() const { return triangles_; }  // 3 indices each
  int triangleCount() const { return static_cast<int>(params_.size()); }
  const TriangleParam& param(int triangle) const { return params_[triangle]; }
  // Segments along mesh edge e, and the most along any edge. Each ptex face's grid follows its own
  // curvature; an edge takes the finer of its two faces' counts.
  int segmentsOnEdge(int e) const { return edgeSegments_[e]; }
  int segmentsPerEdge() const { return segmentsPerEdge_; }
  double tolerance() const { return tolerance_; }  // absolute, world units
  // The bounding box of the limit surface's grid points (tighter than the control mesh's).
  const Bounds3& bounds() const { return bounds_; }

  // The ptex coordinate of barycentric (b1, b2) in a triangle (Embree's u, v): the corners'
  // (u, v) interpolated, in characteristic-map coordinates next to extraordinary vertices.
  subd::PtexCoord ptexAt(int triangle, float b1, float b2) const;

  // The key a stored tessellation of `surface` with `options` must carry to be used: a hash of
  // the control mesh (positions, faces and tags), the options, the limit surface's settings and
  // this code's version. (tessellation_file.cpp)
  static uint64_t keyOf(const subd::LimitSurface& surface, const TessellationOptions& options = {});
  // Stores the tessellation as a binary file (atomically), under `key`.
  Status write(const std::filesystem::path& path, uint64_t key) const;
  // Reads one back. Refuses, naming the file, one stored under another key (stale) and one that
  // is damaged: a short or long file, a wrong checksum, or contents that do not fit `surface`
  // (an index past the vertices, a ptex face it lacks, a coordinate outside [0, 1]).
  static Expected<Tessellation> read(const std::filesystem::path& path,
                                     const subd::LimitSurface& surface, uint64_t key);

 private:
  LocalFrame frame_;
  std::vector<float> vertices_;
  int vertexCount_ = 0;
  std::vector<uint32_t> triangles_;
  std::vector<TriangleParam> params_;
  std::vector<int> edgeSegments_;
  int segmentsPerEdge_ = 0;
  double tolerance_ = 0.0;
  Bounds3 bounds_;
};

}  // namespace aspect::raycast
