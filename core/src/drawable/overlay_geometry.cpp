#include "aspect/drawable/overlay_geometry.h"

#include <array>

namespace aspect::drawable {
namespace {

// A point of a triangle by its barycentric coordinates.
using Barycentric = std::array<float, 3>;

float at(const std::array<float, 3>& corners, const Barycentric& b) {
  return corners[0] * b[0] + corners[1] * b[1] + corners[2] * b[2];
}

Barycentric lerp(const Barycentric& p, const Barycentric& q, float t) {
  return {p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t, p[2] + (q[2] - p[2]) * t};
}

}  // namespace

std::vector<Vec3> chartBoundarySegments(const ChartMesh& mesh) {
  std::vector<Vec3> segments;
  const Barycentric cornerAt[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int tri = 0; tri < mesh.triangleCount(); ++tri) {
    const ChartVertex* v[3] = {&mesh.corner(tri, 0), &mesh.corner(tri, 1), &mesh.corner(tri, 2)};
    std::array<std::array<float, 3>, kChartsPerVertex> w{};
    int slots[kChartsPerVertex], count = 0;
    for (int k = 0; k < kChartsPerVertex; ++k) {
      if (v[0]->chart[k] < 0) continue;
      slots[count++] = k;
      for (int i = 0; i < 3; ++i) w[k][i] = v[i]->weight[k];
    }
    for (int ia = 0; ia < count; ++ia)
      for (int ib = ia + 1; ib < count; ++ib) {
        const int a = slots[ia], b = slots[ib];
        // Where w_a - w_b changes sign: two of the triangle's edges (marching triangles; a
        // corner at exactly zero counts as positive on both of its edges, so neighbours agree).
        std::array<float, 3> d;
        for (int i = 0; i < 3; ++i) d[i] = w[a][i] - w[b][i];
        Barycentric ends[2];
        int found = 0;
        for (int i = 0; i < 3 && found < 2; ++i) {
          const int j = (i + 1) % 3;
          if ((d[i] >= 0) == (d[j] >= 0)) continue;
          ends[found++] = lerp(cornerAt[i], cornerAt[j], d[i] / (d[i] - d[j]));
        }
        if (found < 2) continue;
        // Only the part where a and b weigh at least as much as every other chart.
        float t0 = 0.0f, t1 = 1.0f;
        for (int ic = 0; ic < count && t0 < t1; ++ic) {
          const int c = slots[ic];
          if (c == a || c == b) continue;
          const float g0 = at(w[a], ends[0]) - at(w[c], ends[0]);
          const float g1 = at(w[a], ends[1]) - at(w[c], ends[1]);
          if (g0 < 0 && g1 < 0)
            t0 = t1;
          else if (g0 < 0)
            t0 = std::max(t0, g0 / (g0 - g1));
          else if (g1 < 0)
            t1 = std::min(t1, g0 / (g0 - g1));
        }
        if (!(t0 < t1)) continue;
        for (const float t : {t0, t1}) {
          const Barycentric p = lerp(ends[0], ends[1], t);
          Vec3 world = mesh.origin();
          for (int i = 0; i < 3; ++i)
            world += double(p[i]) * Eigen::Map<const Vec3f>(v[i]->position).cast<double>();
          segments.push_back(world);
        }
      }
  }
  return segments;
}

std::vector<Vec3> controlMeshSegments(const mesh::ControlMesh& mesh) {
  std::vector<Vec3> segments;
  segments.reserve(size_t(mesh.edgeCount()) * 2);
  for (int e = 0; e < mesh.edgeCount(); ++e) {
    segments.push_back(mesh.position(mesh.edgeVertex(e, 0)));
    segments.push_back(mesh.position(mesh.edgeVertex(e, 1)));
  }
  return segments;
}

}  // namespace aspect::drawable
