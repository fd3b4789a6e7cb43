#pragma once
// C-infinity blend functions of the manifold atlas (DESIGN.md section 3). Each chart has a
// flat-topped bump built from psi; normalising the bumps by their sum gives a partition of unity.

namespace aspect::manifold {

// psi(t) = g(1-t) / (g(1-t) + g(t)) with g(x) = exp(-1/x) for x > 0: 1 for t <= 0, 0 for t >= 1,
// C-infinity and flat at both ends.
double psi(double t);

// 1 for r <= a, 0 for r >= b, a smooth step in between.
inline double window(double r, double a, double b) {
  return psi((r - a) / (b - a));
}

// Where each chart's bump falls from 1 to 0, in corner coordinates (x, y in [0, 1], (1,1) the face
// centre) or edge-chart coordinates (s along the edge, t across it).
struct BlendWindows {
  double vertexStart = 0.30, vertexEnd = 0.95;          // on x and on y
  double edgeAlongStart = 0.20, edgeAlongEnd = 0.65;    // on |s|
  double edgeAcrossStart = 0.10, edgeAcrossEnd = 0.35;  // on |t|
  double faceStart = 0.30, faceEnd = 0.85;              // on 1 - x and on 1 - y
};

struct BlendOptions {
  BlendWindows windows;
  // Exponent applied to every bump before normalising. 1 is the plain partition of unity; larger
  // values make the chart a point is "most inside" dominate (crisper seams, less blur), smaller
  // values blend more evenly. Supports never change, so there are no holes for any value > 0.
  double sharpness = 1.0;
};

// The raw (unnormalised) bumps, before the sharpness exponent.
double vertexBump(const BlendWindows& w, double x, double y);
double edgeBump(const BlendWindows& w, double s, double t);
double faceBump(const BlendWindows& w, double x, double y);

}  // namespace aspect::manifold
