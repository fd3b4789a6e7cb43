#pragma once
// The Catmull-Clark limit surface of a control mesh, evaluated exactly with OpenSubdiv Bfr.
// Boundaries are interpolated (edges and corners), creases and corners honoured, holes have no
// surface. The surface keeps its own copy of the mesh.
// Evaluation is const and thread-safe: every face's Bfr surface and patch points are
// prepared once at construction.

#include <memory>
#include <span>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::subd {

// A point of the surface's parameter domain: a ptex face (OpenSubdiv numbering: a quad is one
// ptex face, an n-gon n sub-faces, sub-face j at corner j) and (u, v) in [0, 1]^2.
struct PtexCoord {
  int face = -1;
  double u = 0.0, v = 0.0;
};

// Position and derivatives with respect to the ptex face's own (u, v).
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
  int approxLevelSmooth = 6;
  int approxLevelSharp = 6;
};

class LimitSurface {
 public:
  static Expected<LimitSurface> create(const mesh::ControlMesh& mesh,
                                       const LimitSurfaceOptions& options = {});
  LimitSurface(LimitSurface&&) noexcept;
  LimitSurface& operator=(LimitSurface&&) noexcept;
  ~LimitSurface();

  int ptexFaceCount() const;
  // False for ptex faces of holes (no limit surface there).
  bool hasSurface(int ptexFace) const;

  Vec3 position(const PtexCoord& at) const;
  LimitPoint evaluate(const PtexCoord& at) const;                    // with first derivatives
  LimitPoint evaluateSecondOrder(const PtexCoord& at) const;         // and second derivatives
  void evaluate(std::span<const PtexCoord> at, std::span<LimitPoint> out) const;  // parallel

  const mesh::ControlMesh& mesh() const;

 private:
  struct Impl;
  explicit LimitSurface(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace aspect::subd
