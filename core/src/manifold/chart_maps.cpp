#include "aspect/manifold/chart_maps.h"

#include <algorithm>
#include <cmath>

namespace aspect::manifold {

CornerPoint cornerFromPtex(const mesh::ControlMesh& mesh, const subd::PtexCoord& p) {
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

subd::PtexCoord ptexFromCorner(const mesh::ControlMesh& mesh, const CornerPoint& c) {
  const int first = mesh.firstPtexFace(c.face);
  if (mesh.faceSize(c.face) != 4) return {first + c.corner, c.x, c.y};
  switch (c.corner) {
    case 0:
      return {first, 0.5 * c.x, 0.5 * c.y};
    case 1:
      return {first, 1.0 - 0.5 * c.y, 0.5 * c.x};
    case 2:
      return {first, 1.0 - 0.5 * c.x, 1.0 - 0.5 * c.y};
    default:
      return {first, 0.5 * c.y, 1.0 - 0.5 * c.x};
  }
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

double characteristicExponent(int valence) {
  const double k = valence;
  const double c1 = std::cos(2.0 * kPi / k), c2 = std::cos(kPi / k);
  const double lambda = (5.0 + c1 + c2 * std::sqrt(2.0 * (9.0 + c1))) / 16.0;
  return std::log2(1.0 / lambda);
}

PolarMap PolarMap::interior(int valence) {
  PolarMap m;
  m.sectors = valence;
  m.q = 4.0 / valence;
  m.p = valence == 4 ? 1.0 : characteristicExponent(valence);
  m.rho = std::pow(2.0, -0.5 * m.p);
  return m;
}

PolarMap PolarMap::boundary(int valence) {
  // Catmull-Clark's boundary rules reduce to the cubic B-spline along the boundary, whose
  // subdominant eigenvalue is 1/2 for any valence: p = 1.
  PolarMap m;
  m.sectors = valence;
  m.q = 2.0 / valence;
  m.p = 1.0;
  m.rho = std::pow(2.0, -0.5);
  m.halfDisk = true;
  return m;
}

Vec2 PolarMap::forward(int sector, double x, double y) const {
  const double r = std::hypot(x, y);
  if (r == 0.0) return Vec2::Zero();
  const double R = rho * std::pow(r, p);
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
  const double r = std::pow(R / rho, 1.0 / p);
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

}  // namespace aspect::manifold
