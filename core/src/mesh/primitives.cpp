#include "aspect/mesh/primitives.h"

#include <cmath>

namespace aspect::mesh {

MeshData torusMeshData(int m, int n, double R, double r, TorusFaces faces) {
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
      const int q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      if (faces == TorusFaces::Quads) {
        d.faceVertices.insert(d.faceVertices.end(), q, q + 4);
        d.faceSizes.push_back(4);
      } else {
        d.faceVertices.insert(d.faceVertices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
        d.faceSizes.insert(d.faceSizes.end(), {3, 3});
      }
    }
  return d;
}

MeshData bipyramidMeshData(int valence) {
  MeshData d;
  d.positions.reserve(size_t(valence) + 2);
  for (int i = 0; i < valence; ++i) {
    const double a = 2 * kPi * i / valence;
    d.positions.push_back({std::cos(a), std::sin(a), 0.0});
  }
  const int top = valence, bottom = valence + 1;
  d.positions.push_back({0.0, 0.0, 1.0});
  d.positions.push_back({0.0, 0.0, -1.0});
  for (int i = 0; i < valence; ++i) {
    const int next = (i + 1) % valence;
    d.faceVertices.insert(d.faceVertices.end(), {i, next, top, next, i, bottom});
    d.faceSizes.insert(d.faceSizes.end(), {3, 3});
  }
  return d;
}

}  // namespace aspect::mesh
