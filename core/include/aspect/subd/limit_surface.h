#pragma once
// The Catmull-Clark limit surface of a control mesh, evaluated exactly with OpenSubdiv Bfr
// (and, at vertices of high valence, Far's patch tables: LimitSurfaceOptions::farAboveValence).
// Boundaries are interpolated (edges and corners), creases and corners honoured, holes have no
// surface. The surface keeps its own copy of the mesh.
// Evaluation is const and thread-safe: every face's surface and patch points are prepared once
// at construction, and evaluation neither locks nor allocates.

#include <memory>
#include <span>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::subd {

// A point of the surface's parameter domain: a ptex face (OpenSubdiv numbering: a quad is one
// ptex face, an n-gon n sub-faces, sub-face j at corner j) and (u, v) in [0, 1]^2.
// For a quad, u runs along the face's edge 0 -> 1 and v along 0 -> 3. For sub-face j of an
// n-gon, (0, 0) is corner j, u runs toward the midpoint of the outgoing edge j -> j+1, v toward
// the midpoint of the incoming edge j-1 -> j, and (1, 1) is the face centre.
struct PtexCoord {
  int face = -1;
  double u = 0.0, v = 0.0;
};

// Position and derivatives with respect to the ptex face's own (u, v) (also on n-gon sub-faces).
// Second derivatives are zero unless asked for (evaluateSecondOrder).
struct LimitPoint {
  Vec3 P = Vec3::Zero();
  Vec3 Du = Vec3::Zero(), Dv = Vec3::Zero();
  Vec3 Duu = Vec3::Zero(), Duv = Vec3::Zero(), Dvv = Vec3::Zero();

  // Outward unit normal (Du x Dv for counter-clockwise faces); zero where degenerate.
  Vec3 normal() const;
};

struct LimitSurfaceOptions {
  // Bfr's refinement levels for irregular patches. Bfr's default smooth level (2) is about 1% off
  // near extraordinary vertices and is clamped by the sharp level, so both are raised together.
  // Accepted range 1..10 (Bfr crashed at 12). At level 6 positions within 2^-6 (in ptex units)
  // of an extraordinary vertex are off by up to ~2e-5 of the mesh size (measured against Far at
  // level 10); elsewhere every level gives the exact limit.
  int approxLevelSmooth = 10;
  int approxLevelSharp = 10;
  // Faces at a vertex of higher valence are evaluated through Far's adaptive refinement, shared
  // by the vertex's faces, instead of Bfr's per-face patches, whose memory and time grow with
  // the square of the valence. Far's end patches are bilinear, Bfr's linear: within 2^-level (in
  // ptex units) of such a vertex both approximate the limit, and not closely, as the control net
  // closes in on it only by about 0.65 a level there (valence 100, level 10: 1.9e-3 of a mesh 3.2
  // across at the vertex, for both). At least 4.
  int farAboveValence = 64;
  // What create() may allocate; 0: what this process can (allocatableBytes). A mesh whose
  // surface would need more is refused, with both figures, before anything large is
  // allocated.
  size_t memoryLimitBytes = 0;
};

class LimitSurface {
 public:
  // Refuses (with the mesh's source name) bad options, meshes for which OpenSubdiv cannot
  // build a limit surface of some face that is not a hole, and meshes whose surface would
  // exceed the memory limit.
  static Expected<LimitSurface> create(const mesh::ControlMesh& mesh,
                                       const LimitSurfaceOptions& options = {});
  LimitSurface(LimitSurface&&) noexcept;
  LimitSurface& operator=(LimitSurface&&) noexcept;
  ~LimitSurface();

  int ptexFaceCount() const;
  // False for ptex faces of holes (no limit surface there). The face must be in range (checked).
  bool hasSurface(int ptexFace) const;

  // Evaluation. `at.face` must be a ptex face in range with a surface: evaluating a hole or an
  // out-of-range face is a programming error and stops with ASPECT_CHECK (test hasSurface
  // first). (u, v) must be finite (checked) and is clamped to [0, 1]^2.
  Vec3 position(const PtexCoord& at) const;
  LimitPoint evaluate(const PtexCoord& at) const;             // with first derivatives
  LimitPoint evaluateSecondOrder(const PtexCoord& at) const;  // and second derivatives
  // First derivatives for many points, in parallel (oneTBB); bit-identical to evaluate(at[i]).
  void evaluate(std::span<const PtexCoord> at, std::span<LimitPoint> out) const;

  const mesh::ControlMesh& mesh() const;
  const LimitSurfaceOptions& options() const;

 private:
  struct Impl;
  explicit LimitSurface(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aspect::subd
