#include "aspect/manifold/blend.h"

#include <cmath>

namespace aspect::manifold {

double psi(double t) {
  if (t <= 0.0) return 1.0;
  if (t >= 1.0) return 0.0;
  // g(t) / g(1 - t) = exp(1/(1-t) - 1/t); the form 1 / (1 + that) needs one exponential.
  return 1.0 / (1.0 + std::exp(1.0 / (1.0 - t) - 1.0 / t));
}

double vertexBump(const BlendWindows& w, double x, double y) {
  return window(x, w.vertexStart, w.vertexEnd) * window(y, w.vertexStart, w.vertexEnd);
}

double edgeBump(const BlendWindows& w, double s, double t) {
  return window(std::abs(s), w.edgeAlongStart, w.edgeAlongEnd) *
         window(std::abs(t), w.edgeAcrossStart, w.edgeAcrossEnd);
}

double faceBump(const BlendWindows& w, double x, double y) {
  return window(1.0 - x, w.faceStart, w.faceEnd) * window(1.0 - y, w.faceStart, w.faceEnd);
}

}  // namespace aspect::manifold
