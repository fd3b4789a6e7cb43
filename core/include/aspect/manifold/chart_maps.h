#pragma once
// The closed-form maps between a face's ptex coordinates, its corner coordinates and each chart's
// (s, t). All maps are orientation preserving, so dX/ds x dX/dt points outward like the surface.
//
// Corner coordinates: every face is split into corner quadrants (a quad's four quarters, an
// n-gon's n ptex sub-faces). A point is (face, corner j, x, y), x running along the corner's
// outgoing edge, y along its incoming edge, (1,1) at the face centre.

#include <optional>

#include "aspect/subd/limit_surface.h"
#include "aspect/util/math.h"

namespace aspect::manifold {

struct CornerPoint {
  int face = -1;
  int corner = -1;
  double x = 0.0, y = 0.0;
};

// d(a, b) / d(c, d) as a 2x2 matrix.
using Jacobian2 = Eigen::Matrix2d;

// Corner <-> ptex. A quad's ptex (u,v) is split into quadrants; an n-gon's sub-face j is corner j.
CornerPoint cornerFromPtex(const mesh::ControlMesh& mesh, const subd::PtexCoord& p);
subd::PtexCoord ptexFromCorner(const mesh::ControlMesh& mesh, const CornerPoint& c);
// d(u, v) / d(x, y): constant per corner.
Jacobian2 ptexFromCornerJacobian(const mesh::ControlMesh& mesh, int face, int corner);

// Characteristic-map exponent p = log2(1 / lambda_k) of Catmull-Clark's subdominant eigenvalue
// for an interior vertex of valence k (k = 4 gives 1). With it the limit surface moves linearly in
// the chart coordinate near an extraordinary vertex, so chart tangents stay finite and non-zero.
double characteristicExponent(int valence);

// A polar "characteristic map" around a vertex (or an n-gon's centre): sector m of `sectors`, with
// local z = x + i y = r e^{i theta}, theta in [0, pi/2], maps to
//   w = rho r^p e^{i (q theta + m q pi/2)},
// q = 4 / sectors around an interior point (the sectors fill the disk), 2 / sectors at a boundary
// vertex (they fill the upper half disk), rho = 2^{-p/2} so the quadrant's far corner (1,1) lands
// on the unit circle.
struct PolarMap {
  int sectors = 4;
  double q = 1.0;
  double p = 1.0;
  double rho = 1.0;
  bool halfDisk = false;

  static PolarMap interior(int valence);
  static PolarMap boundary(int valence);

  Vec2 forward(int sector, double x, double y) const;
  // The sector and local (x, y) of w; nullopt outside the (half) disk's angular range.
  struct Local {
    int sector;
    double x, y;
  };
  std::optional<Local> inverse(const Vec2& w) const;
  // d(x, y) / d(w) at w (in the sector `inverse` returns). Singular at w = 0 when p != 1; callers
  // evaluate tangents a hair away from the centre.
  Jacobian2 inverseJacobian(const Vec2& w) const;
};

}  // namespace aspect::manifold
