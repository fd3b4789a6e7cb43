#pragma once
// Corner coordinates and characteristic maps (DESIGN.md section 3), shared by the manifold atlas
// and the ray-cast tessellation.
//
// Corner coordinates: every face is split into corner quadrants (a quad's four quarters, an
// n-gon's n ptex sub-faces). A point is (face, corner j, x, y), x running along the corner's
// outgoing edge, y along its incoming edge, (1,1) at the face centre.
//
// Characteristic maps: near an extraordinary vertex the limit surface is far from linear in
// corner coordinates but close to linear in the vertex's characteristic map
// w = rho r^p e^{i (q theta + ...)} (PolarMap). The exponent p comes from the subdivision
// matrix's subdominant eigenvalue (characteristicExponent, vertexPolarMaps).

#include <optional>
#include <vector>

#include "aspect/mesh/control_mesh.h"
#include "aspect/subd/limit_surface.h"
#include "aspect/util/math.h"

namespace aspect::subd {

struct CornerPoint {
  int face = -1;
  int corner = -1;
  double x = 0.0, y = 0.0;
};

// d(a, b) / d(c, d) as a 2x2 matrix.
using Jacobian2 = Eigen::Matrix2d;

// Corner <-> ptex. A quad's ptex (u,v) is split into quadrants; an n-gon's sub-face j is corner j.
// The ptex face must be in range (not checked here).
CornerPoint cornerFromPtex(const mesh::ControlMesh& mesh, const PtexCoord& p);
PtexCoord ptexFromCorner(const mesh::ControlMesh& mesh, const CornerPoint& c);
// d(u, v) / d(x, y): constant per corner.
Jacobian2 ptexFromCornerJacobian(const mesh::ControlMesh& mesh, int face, int corner);

// The same transform on one ptex face's own (u, v): the polar frame of ptex corner `corner`
// (0: (0,0), 1: (1,0), 2: (1,1), 3: (0,1)), x along the face's edge out of that corner, and back.
// For a quad's corner c this is the corner quadrant scaled by 1/2.
Vec2 ptexCornerLocal(int corner, double u, double v);
Vec2 ptexFromCornerLocal(int corner, double x, double y);

// Characteristic-map exponent p = log2(1 / lambda_k) of Catmull-Clark's subdominant eigenvalue
// lambda_k = (5 + cos(2 pi/k) + cos(pi/k) sqrt(2 (9 + cos(2 pi/k)))) / 16 for an interior vertex
// of valence k (k = 4 gives 1). With it the limit surface moves linearly in the chart coordinate
// near an extraordinary vertex, so chart tangents stay finite and non-zero.
double characteristicExponent(int valence);

// The exponent of a smooth boundary vertex with n faces (OpenSubdiv's VTX_BOUNDARY_EDGE_AND_CORNER:
// boundary edges are infinitely sharp). The boundary curve is a cubic B-spline (eigenvalue 1/2,
// p = 1). The interior modes that vanish on the boundary are exactly the modes of an interior
// vertex of valence 2n that are odd under the reflection across the boundary (the boundary rules
// keep zero boundary points at zero and the interior stencils are the same), so the largest of
// them is lambda_{2n}. For n >= 3 it exceeds 1/2: the surface grows like r^p, p =
// characteristicExponent(2 n) (n = 3: 0.787, n = 4: 0.710) in every direction but along the
// boundary itself, which moves like r. p = min(1, characteristicExponent(2 n)). The same holds
// for each sector between two infinitely sharp crease edges.
double boundaryCharacteristicExponent(int faces);

// Exponent of an interior vertex tagged as an infinitely sharp corner with no sharp edges: the
// vertex is fixed and the rotationally symmetric mode of its ring (eigenvalue 3/4 on quads)
// dominates: a cusp growing like r^log2(4/3).
double cornerCharacteristicExponent();

// A polar "characteristic map" around a vertex (or an n-gon's centre): sector m of `sectors`, with
// local z = x + i y = r e^{i theta}, theta in [0, pi/2], maps to
//   w = rho r^p e^{i (q theta + m q pi/2)},
// q = 4 / sectors around an interior point (the sectors fill the disk), 2 / sectors at a boundary
// vertex (they fill the upper half disk), rho = 2^{-p/2} so the quadrant's far corner (1,1) lands
// on the unit circle. A homeomorphism of the sectors onto the (half) disk for every p > 0.
struct PolarMap {
  int sectors = 4;
  double q = 1.0;
  double p = 1.0;
  double rho = 1.0;
  bool halfDisk = false;

  static PolarMap interior(int valence);
  // Exponent p = boundaryCharacteristicExponent(valence) unless given.
  static PolarMap boundary(int valence);
  static PolarMap boundary(int valence, double p);
  static PolarMap interiorWithExponent(int valence, double p);

  Vec2 forward(int sector, double x, double y) const;
  // The sector and local (x, y) of w; nullopt outside the (half) disk's angular range.
  struct Local {
    int sector;
    double x, y;
  };
  std::optional<Local> inverse(const Vec2& w) const;
  // d(x, y) / d(w) at w (in the sector `inverse` returns). Singular at w = 0 when p != 1; callers
  // evaluate tangents away from the centre.
  Jacobian2 inverseJacobian(const Vec2& w) const;
  // The chart radius |w| of local radius r.
  double radiusOf(double r) const;
};

// The characteristic map of every vertex's chart (index = vertex; unused vertices get the
// regular map), from its topology and tags:
//  * interior, untagged (or only semi-sharp tags, which become smooth after a few levels):
//    PolarMap::interior(valence);
//  * boundary: a half disk with p = boundaryCharacteristicExponent(faces);
//  * two or more infinitely sharp edges (boundary edges count), or an infinitely sharp corner
//    tag next to a sharp edge: every sector between sharp edges behaves like a boundary vertex
//    with that many faces; p is the smallest (fastest growing) of theirs;
//  * an infinitely sharp corner tag with at most one sharp edge, interior:
//    cornerCharacteristicExponent().
// Every map is a valid homeomorphism (p > 0).
std::vector<PolarMap> vertexPolarMaps(const mesh::ControlMesh& mesh);

// The characteristic map of an n-gon face's centre (interior, valence n).
inline PolarMap facePolarMap(const mesh::ControlMesh& mesh, int face) {
  return PolarMap::interior(mesh.faceSize(face));
}

}  // namespace aspect::subd
