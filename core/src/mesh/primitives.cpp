#include "aspect/mesh/primitives.h"

#include <cmath>

namespace aspect::mesh {

MeshData torusMeshData(int m, int n, double R, double r) {
  MeshData d;
  d.positions.reserve(size_t(m) * n);
  for (int i = 0; i < m; ++i) {
    const double a = 2 * kPi * i / m;
    for (int j = 0; j < n; ++j) {
      const double b = 2 * kPi * j / n;
      d.positions.push_back({(R + r * std::cos(b)) * std::cos(a),
                             (R + r * std::cos(b)) * std::sin(a), r * std::sin(b)});
    }
  }
  auto id = [&](int i, int j) { return ((i + m) % m) * n + (j + n) % n; };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) {
      d.faceVertices.insert(d.faceVertices.end(),
                            {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      d.faceSizes.push_back(4);
    }
  return d;
}

}  // namespace aspect::mesh
