#include "aspect/subd/corner_coordinates.h"

#include <algorithm>
#include <cmath>

namespace aspect::subd {
namespace {

// OpenSubdiv treats sharpness 10 and above as infinitely sharp.
constexpr float kInfinitelySharp = 10.0f;

}  // namespace

CornerPoint cornerFromPtex(const mesh::ControlMesh& mesh, const PtexCoord& p) {
  const int f = mesh.ptexFaceOf(p.face);
  if (mesh.faceSize(f) != 4) return {f, p.face - mesh.firstPtexFace(f), p.u, p.v};
  const double u = p.u, v = p.v;
  if (u < 0.5) {
    if (v < 0.5) return {f, 0, 2.0 * u, 2.0 * v};
    return {f, 3, 2.0 * (1.0 - v), 2.0 * u};
  }
  if (v < 0.5) return {f, 1, 2.0 * v, 2.0 * (1.0 - u)};
  return {f, 2, 2.0 * (1.0 - u), 2.0 * (1.0 - v)};
}

PtexCoord ptexFromCorner(const mesh::ControlMesh& mesh, const CornerPoint& c) {
  const int first = mesh.firstPtexFace(c.face);
  if (mesh.faceSize(c.face) != 4) return {first + c.corner, c.x, c.y};
  const Vec2 uv = ptexFromCornerLocal(c.corner, 0.5 * c.x, 0.5 * c.y);
  return {first, uv.x(), uv.y()};
}

Jacobian2 ptexFromCornerJacobian(const mesh::ControlMesh& mesh, int face, int corner) {
  Jacobian2 j;
  if (mesh.faceSize(face) != 4) return Jacobian2::Identity();
  switch (corner) {
    case 0:
      j << 0.5, 0.0, 0.0, 0.5;
      break;
    case 1:
      j << 0.0, -0.5, 0.5, 0.0;
      break;
    case 2:
      j << -0.5, 0.0, 0.0, -0.5;
      break;
    default:
      j << 0.0, 0.5, -0.5, 0.0;
      break;
  }
  return j;
}

Vec2 ptexCornerLocal(int corner, double u, double v) {
  switch (corner) {
    case 0:
      return {u, v};
    case 1:
      return {v, 1.0 - u};
    case 2:
      return {1.0 - u, 1.0 - v};
    default:
      return {1.0 - v, u};
  }
}

Vec2 ptexFromCornerLocal(int corner, double x, double y) {
  switch (corner) {
    case 0:
      return {x, y};
    case 1:
      return {1.0 - y, x};
    case 2:
      return {1.0 - x, 1.0 - y};
    default:
      return {y, 1.0 - x};
  }
}

double characteristicExponent(int valence) {
  if (valence == 4) return 1.0;
  const double k = valence;
  const double c1 = std::cos(2.0 * kPi / k), c2 = std::cos(kPi / k);
  const double lambda = (5.0 + c1 + c2 * std::sqrt(2.0 * (9.0 + c1))) / 16.0;
  return std::log2(1.0 / lambda);
}

double boundaryCharacteristicExponent(int faces) {
  return faces <= 2 ? 1.0 : std::min(1.0, characteristicExponent(2 * faces));
}

double cornerCharacteristicExponent() {
  return std::log2(4.0 / 3.0);
}

PolarMap PolarMap::interior(int valence) {
  return interiorWithExponent(valence, characteristicExponent(valence));
}

PolarMap PolarMap::interiorWithExponent(int valence, double p) {
  PolarMap m;
  m.sectors = valence;
  m.q = 4.0 / valence;
  m.p = p;
  m.rho = std::pow(2.0, -0.5 * m.p);
  return m;
}

PolarMap PolarMap::boundary(int valence) {
  return boundary(valence, boundaryCharacteristicExponent(valence));
}

PolarMap PolarMap::boundary(int valence, double p) {
  PolarMap m;
  m.sectors = valence;
  m.q = 2.0 / valence;
  m.p = p;
  m.rho = std::pow(2.0, -0.5 * m.p);
  m.halfDisk = true;
  return m;
}

double PolarMap::radiusOf(double r) const {
  return rho * std::pow(r, p);
}

Vec2 PolarMap::forward(int sector, double x, double y) const {
  if (p == 1.0 && q == 1.0) {
    // A regular vertex (four faces, or two at a boundary): the map is a rotation by a multiple of
    // a quarter turn, exact and free of transcendentals. Most points of most meshes land here.
    switch (sector & 3) {
      case 0:
        return {rho * x, rho * y};
      case 1:
        return {-rho * y, rho * x};
      case 2:
        return {-rho * x, -rho * y};
      default:
        return {rho * y, -rho * x};
    }
  }
  const double r = std::hypot(x, y);
  if (r == 0.0) return Vec2::Zero();
  const double R = p == 1.0 ? rho * r : rho * std::pow(r, p);
  const double phi = q * (std::atan2(y, x) + sector * 0.5 * kPi);
  return {R * std::cos(phi), R * std::sin(phi)};
}

std::optional<PolarMap::Local> PolarMap::inverse(const Vec2& w) const {
  const double R = w.norm();
  if (R == 0.0) return Local{0, 0.0, 0.0};
  double phi = std::atan2(w.y(), w.x());
  if (phi < 0.0) {
    if (halfDisk) return std::nullopt;
    phi += 2.0 * kPi;
  }
  const double sectorAngle = q * 0.5 * kPi;
  const int sector = std::clamp(static_cast<int>(phi / sectorAngle), 0, sectors - 1);
  const double theta = std::clamp((phi - sector * sectorAngle) / q, 0.0, 0.5 * kPi);
  const double r = p == 1.0 ? R / rho : std::pow(R / rho, 1.0 / p);
  return Local{sector, r * std::cos(theta), r * std::sin(theta)};
}

Jacobian2 PolarMap::inverseJacobian(const Vec2& w) const {
  const double R = std::max(w.norm(), 1e-300);
  const double phi = std::atan2(w.y(), w.x());
  auto local = inverse(w.norm() > 0 ? w : Vec2(1e-300, 0));
  const double sectorAngle = q * 0.5 * kPi;
  const double phiWrapped = (phi < 0.0 && !halfDisk) ? phi + 2.0 * kPi : phi;
  const double theta = (phiWrapped - (local ? local->sector : 0) * sectorAngle) / q;
  const double r = std::pow(R / rho, 1.0 / p);
  // (x, y) as a function of (R, Phi), then (R, Phi) as a function of w.
  Jacobian2 dxy_dRPhi;
  dxy_dRPhi << std::cos(theta) * r / (p * R), -r * std::sin(theta) / q,  //
      std::sin(theta) * r / (p * R), r * std::cos(theta) / q;
  Jacobian2 dRPhi_dw;
  dRPhi_dw << std::cos(phi), std::sin(phi), -std::sin(phi) / R, std::cos(phi) / R;
  return dxy_dRPhi * dRPhi_dw;
}

std::vector<PolarMap> vertexPolarMaps(const mesh::ControlMesh& mesh) {
  std::vector<unsigned char> sharpEdge(mesh.edgeCount(), 0), cornerTag(mesh.vertexCount(), 0);
  for (int e = 0; e < mesh.edgeCount(); ++e) sharpEdge[e] = mesh.isBoundaryEdge(e);
  for (const mesh::CreaseTag& c : mesh.creases()) {
    if (c.sharpness < kInfinitelySharp) continue;
    const int e = mesh.findEdge(c.v0, c.v1);
    if (e >= 0) sharpEdge[e] = 1;
  }
  for (const mesh::CornerTag& c : mesh.corners())
    if (c.sharpness >= kInfinitelySharp && c.vertex >= 0 && c.vertex < mesh.vertexCount())
      cornerTag[c.vertex] = 1;

  std::vector<PolarMap> maps(mesh.vertexCount());
  std::vector<int> sharpAt;  // ring positions i whose edge (sector i's outgoing edge) is sharp
  for (int v = 0; v < mesh.vertexCount(); ++v) {
    const auto ring = mesh.vertexRing(v);
    const int k = static_cast<int>(ring.size());
    if (k == 0) continue;
    const bool boundary = mesh.isBoundaryVertex(v);
    sharpAt.clear();
    for (int i = 0; i < k; ++i)
      if (sharpEdge[mesh.halfedgeEdge(ring[i])]) sharpAt.push_back(i);
    // A boundary ring also ends at a sharp edge: the last sector's incoming edge.
    if (boundary) sharpAt.push_back(k);
    // Sectors between consecutive sharp edges (cyclic around an interior vertex) behave like
    // boundary vertices with that many faces; a boundary vertex is one such sector or more.
    const int n = static_cast<int>(sharpAt.size());
    const int interiorSharp = boundary ? n - 2 : n;
    const bool sectored = boundary || interiorSharp >= 2 || (interiorSharp == 1 && cornerTag[v]);
    double p;
    if (sectored) {
      p = 1.0;
      for (int i = 0; i + 1 < n; ++i)
        p = std::min(p, boundaryCharacteristicExponent(sharpAt[i + 1] - sharpAt[i]));
      if (!boundary)
        p = std::min(p, boundaryCharacteristicExponent(sharpAt[0] + k - sharpAt[n - 1]));
    } else if (cornerTag[v]) {
      p = cornerCharacteristicExponent();
    } else {
      p = characteristicExponent(k);  // smooth, or a dart (one sharp edge: smooth vertex rule)
    }
    maps[v] = boundary ? PolarMap::boundary(k, p) : PolarMap::interiorWithExponent(k, p);
  }
  return maps;
}

}  // namespace aspect::subd
