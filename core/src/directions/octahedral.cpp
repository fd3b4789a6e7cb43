#include "aspect/directions/octahedral.h"

#include <algorithm>
#include <cmath>

#include "aspect/util/check.h"

namespace aspect::directions {
namespace {

// snorm16: codes -32767 .. 32767 for [-1, 1], so -1, 0 and 1 are exact and the six axes round
// trip exactly; -32768 decodes as -1.
constexpr double kScale = 32767.0;

double signNotZero(double v) {
  return v >= 0.0 ? 1.0 : -1.0;
}

// The point of the octahedron |x| + |y| + |z| = 1 over square point (u, v): the upper half as is,
// the lower half folded out over the square's corners.
Vec3 octahedronFromSquare(double u, double v) {
  const double z = 1.0 - std::abs(u) - std::abs(v);
  if (z >= 0.0) return {u, v, z};
  return {(1.0 - std::abs(v)) * signNotZero(u), (1.0 - std::abs(u)) * signNotZero(v), z};
}

Vec3 decodeQuantised(int qu, int qv) {
  const Vec3 p = octahedronFromSquare(std::max(qu / kScale, -1.0), std::max(qv / kScale, -1.0));
  return p.normalized();  // |p|_1 = 1, so |p| >= 1 / sqrt(3): never zero
}

uint32_t pack(int qu, int qv) {
  return uint32_t(uint16_t(int16_t(qu))) | uint32_t(uint16_t(int16_t(qv))) << 16;
}

}  // namespace

uint32_t encodeOctahedral(const Vec3& direction) {
  ASPECT_CHECK_MSG(direction.allFinite(), "direction is not finite");
  const double m = direction.cwiseAbs().maxCoeff();
  ASPECT_CHECK_MSG(m > 0.0, "direction is zero");
  const Vec3 v = direction / m;  // no overflow or underflow below
  const Vec3 n = v.normalized();
  const Vec3 p = v / v.cwiseAbs().sum();
  double u = p.x(), w = p.y();
  if (p.z() < 0.0) {
    u = (1.0 - std::abs(p.y())) * signNotZero(p.x());
    w = (1.0 - std::abs(p.x())) * signNotZero(p.y());
  }
  // Meyer et al.'s precise variant: of the four codes around (u, w), the one that decodes nearest
  // to the direction (plain rounding has a larger worst case, the map not being conformal).
  const int u0 = static_cast<int>(std::floor(u * kScale));
  const int w0 = static_cast<int>(std::floor(w * kScale));
  int bestU = u0, bestW = w0;
  double best = -2.0;
  for (int du = 0; du < 2; ++du)
    for (int dw = 0; dw < 2; ++dw) {
      const int qu = std::min(u0 + du, 32767), qw = std::min(w0 + dw, 32767);
      const double t = decodeQuantised(qu, qw).dot(n);
      if (t > best) {
        best = t;
        bestU = qu;
        bestW = qw;
      }
    }
  // The square's edges fold onto themselves: (+-1, w) and (+-1, -w) decode alike (as do their
  // transposes). Keep the half that encoding the decoded direction lands in, so that
  // encode(decode(code)) == code.
  if (std::abs(bestU) == 32767 && bestW < 0) bestW = -bestW;
  if (std::abs(bestW) == 32767 && bestU < 0) bestU = -bestU;
  return pack(bestU, bestW);
}

Vec3 decodeOctahedral(uint32_t code) {
  return decodeQuantised(int16_t(code & 0xffffu), int16_t(code >> 16));
}

}  // namespace aspect::directions
