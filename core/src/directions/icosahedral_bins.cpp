#include "aspect/directions/icosahedral_bins.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "aspect/util/check.h"

namespace aspect::directions {
namespace {

constexpr int kFaces = 20;

struct Icosahedron {
  std::array<Vec3, 12> vertices;             // unit length
  std::array<std::array<int, 3>, 20> faces;  // counter-clockwise seen from outside
};

// Vertices at the cyclic permutations of (0, +-1, +-phi): flipping the sign of any coordinate maps
// the icosahedron onto itself, which the face lookup relies on.
Icosahedron makeIcosahedron() {
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  Icosahedron ico;
  int n = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (double s1 : {-1.0, 1.0})
      for (double s2 : {-1.0, 1.0}) {
        Vec3 v;
        v[axis] = 0.0;
        v[(axis + 1) % 3] = s1;
        v[(axis + 2) % 3] = s2 * phi;
        ico.vertices[n++] = v.normalized();
      }
  // Edges are the closest pairs; faces the triples of mutually closest vertices.
  const auto& V = ico.vertices;
  double edge2 = 4.0;
  for (int a = 0; a < 12; ++a)
    for (int b = a + 1; b < 12; ++b) edge2 = std::min(edge2, (V[a] - V[b]).squaredNorm());
  auto adjacent = [&](int a, int b) { return (V[a] - V[b]).squaredNorm() < edge2 * (1 + 1e-9); };
  n = 0;
  for (int a = 0; a < 12; ++a)
    for (int b = a + 1; b < 12; ++b)
      for (int c = b + 1; c < 12; ++c)
        if (adjacent(a, b) && adjacent(b, c) && adjacent(a, c)) {
          const bool outward = (V[b] - V[a]).cross(V[c] - V[a]).dot(V[a]) > 0.0;
          ico.faces[n++] = outward ? std::array{a, b, c} : std::array{a, c, b};
        }
  ASPECT_CHECK_EQ(n, kFaces);
  return ico;
}

const Icosahedron& icosahedron() {
  static const Icosahedron ico = makeIcosahedron();
  return ico;
}

// Grid points of a face, row by row: row j holds i = 0 .. f - j.
int gridIndex(int f, int i, int j) {
  return j * (f + 1) - j * (j - 1) / 2 + i;
}
int gridSize(int f) {
  return (f + 1) * (f + 2) / 2;
}

// The order both lookups and the brute force agree on: larger dot, then lower index. Written
// without short-circuits so that it compiles to selects, not branches.
bool better(double dotA, int a, double dotB, int b) {
  return (dotA > dotB) | ((dotA == dotB) & (a < b));
}

// The direction to look up: checked, and rescaled only where its length could overflow or
// underflow the face arithmetic (a unit vector is used as given, so dot products stay bitwise
// those of a brute-force search). The sum is NaN or infinite if any component is.
Vec3 lookupDirection(const Vec3& direction) {
  const double size = std::abs(direction.x()) + std::abs(direction.y()) + std::abs(direction.z());
  if (size >= 1e-100 && size <= 1e100) [[likely]]
    return direction;
  ASPECT_CHECK_MSG(direction.allFinite(), "direction is not finite");
  ASPECT_CHECK_MSG(size > 0.0, "direction is zero");
  return direction / size;
}

}  // namespace

IcosahedralBins::IcosahedralBins(int frequency) : frequency_(frequency) {
  ASPECT_CHECK_GE(frequency, 1);
  ASPECT_CHECK_LE(frequency, kMaxFrequency);
  const Icosahedron& ico = icosahedron();
  const int f = frequency;
  centres_.reserve(10 * f * f + 2);
  centres_.assign(ico.vertices.begin(), ico.vertices.end());

  // Points inside an edge are made once, from the edge's lower vertex, so the two faces sharing
  // the edge get the same bin and bitwise the same centre.
  std::array<std::array<int, 12>, 12> edgeFirst;  // first bin inside edge (u, v), u < v
  for (auto& row : edgeFirst) row.fill(-1);
  for (const auto& face : ico.faces)
    for (int e = 0; e < 3; ++e) {
      const int u = std::min(face[e], face[(e + 1) % 3]);
      const int v = std::max(face[e], face[(e + 1) % 3]);
      if (edgeFirst[u][v] >= 0) continue;
      edgeFirst[u][v] = count();
      for (int k = 1; k < f; ++k)
        centres_.push_back(((f - k) * ico.vertices[u] + k * ico.vertices[v]).normalized());
    }

  faceGrid_.assign(kFaces * gridSize(f), -1);
  for (int t = 0; t < kFaces; ++t) {
    const auto& face = ico.faces[t];
    const Vec3 &A = ico.vertices[face[0]], &B = ico.vertices[face[1]], &C = ico.vertices[face[2]];
    for (int j = 0; j <= f; ++j)
      for (int i = 0; i + j <= f; ++i) {
        const std::array<int, 3> weight = {f - i - j, i, j};
        int bin = -1;
        if (weight[0] == f || weight[1] == f || weight[2] == f) {
          bin = face[weight[0] == f ? 0 : weight[1] == f ? 1 : 2];
        } else if (weight[0] == 0 || weight[1] == 0 || weight[2] == 0) {
          const int zero = weight[0] == 0 ? 0 : weight[1] == 0 ? 1 : 2;
          const int p = (zero + 1) % 3, q = (zero + 2) % 3;
          const bool pLow = face[p] < face[q];
          const int u = pLow ? face[p] : face[q], v = pLow ? face[q] : face[p];
          bin = edgeFirst[u][v] + (pLow ? weight[q] : weight[p]) - 1;
        } else {
          bin = count();
          centres_.push_back(((f - i - j) * A + i * B + j * C).normalized());
        }
        faceGrid_[t * gridSize(f) + gridIndex(f, i, j)] = bin;
      }
    Mat3 vertices;
    vertices << A, B, C;
    barycentricFromDirection_[t] = vertices.inverse();
  }
  ASPECT_CHECK_EQ(count(), 10 * f * f + 2);

  // Every grid edge is an edge of some "upward" triangle (i, j), (i + 1, j), (i, j + 1).
  std::vector<std::pair<int, int>> edges;
  edges.reserve(kFaces * 3 * f * (f + 1));
  for (int t = 0; t < kFaces; ++t)
    for (int j = 0; j < f; ++j)
      for (int i = 0; i + j < f; ++i) {
        const int a = gridBin(t, i, j), b = gridBin(t, i + 1, j), c = gridBin(t, i, j + 1);
        for (auto [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
          edges.emplace_back(p, q);
          edges.emplace_back(q, p);
        }
      }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  neighbours_.resize(count());
  for (size_t e = 0; e < edges.size();) {
    const int p = edges[e].first;
    int slot = 0;
    for (; e < edges.size() && edges[e].first == p; ++e) {
      ASPECT_CHECK_LT(slot, 6);
      neighbours_[p][slot++] = edges[e].second;
      neighbourCosine_ = std::min(neighbourCosine_, centres_[p].dot(centres_[edges[e].second]));
    }
    ASPECT_CHECK_EQ(slot, p < 12 ? 5 : 6);
    if (slot == 5) neighbours_[p][5] = neighbours_[p][4];
  }

  // Face normals (the normalised vertex sums) in the non-negative octant, and for each octant the
  // face each of them becomes under that octant's sign flips.
  std::array<Vec3, kFaces> normal;
  int k = 0;
  for (int t = 0; t < kFaces; ++t) {
    const auto& face = ico.faces[t];
    normal[t] =
        (ico.vertices[face[0]] + ico.vertices[face[1]] + ico.vertices[face[2]]).normalized();
    if (normal[t].minCoeff() > -1e-12) {
      ASPECT_CHECK_LT(k, 4);
      octantNormal_[k++] = normal[t];
    }
  }
  ASPECT_CHECK_EQ(k, 4);
  for (int o = 0; o < 8; ++o)
    for (k = 0; k < 4; ++k) {
      const Vec3 flipped(o & 1 ? -octantNormal_[k].x() : octantNormal_[k].x(),
                         o & 2 ? -octantNormal_[k].y() : octantNormal_[k].y(),
                         o & 4 ? -octantNormal_[k].z() : octantNormal_[k].z());
      int best = 0;
      for (int t = 1; t < kFaces; ++t)
        if (normal[t].dot(flipped) > normal[best].dot(flipped)) best = t;
      ASPECT_CHECK(normal[best].dot(flipped) > 1.0 - 1e-12);
      octantFace_[o * 4 + k] = static_cast<int8_t>(best);
    }
}

IcosahedralBins IcosahedralBins::withTargetCount(int targetCount) {
  return IcosahedralBins(frequencyForCount(targetCount));
}

int IcosahedralBins::frequencyForCount(int targetCount) {
  ASPECT_CHECK_GE(targetCount, 1);
  ASPECT_CHECK_LE(targetCount, 10 * kMaxFrequency * kMaxFrequency + 2);
  int f = 1;
  while (10 * f * f + 2 < targetCount) ++f;
  return f;
}

std::span<const int> IcosahedralBins::neighbours(int bin) const {
  return {neighbours_[bin].data(), bin < 12 ? 5u : 6u};
}

int IcosahedralBins::gridBin(int face, int i, int j) const {
  return faceGrid_[face * gridSize(frequency_) + gridIndex(frequency_, i, j)];
}

int IcosahedralBins::nearest(const Vec3& direction) const {
  const Vec3 d = lookupDirection(direction);
  const int f = frequency_;

  // The face the ray meets first is the one whose plane it crosses first: the largest dot with a
  // face normal. By the sign symmetry that is one of four normals applied to |d|.
  const Vec3 a = d.cwiseAbs();
  int k = 0;
  double kDot = a.dot(octantNormal_[0]);
  for (int i = 1; i < 4; ++i) {
    const double t = a.dot(octantNormal_[i]);
    k = t > kDot ? i : k;
    kDot = std::max(kDot, t);
  }
  const int octant = (d.x() < 0.0) | (d.y() < 0.0) << 1 | (d.z() < 0.0) << 2;
  const int face = octantFace_[octant * 4 + k];

  // Gnomonic projection into the face plane, in grid units; rounding near the face's edges can
  // step just outside, so clamp into the grid (the walk below corrects any such choice).
  const Vec3 w = barycentricFromDirection_[face] * d;
  const double scale = f / w.sum();
  const double x = std::max(0.0, w[1] * scale), y = std::max(0.0, w[2] * scale);
  const int i = std::min(static_cast<int>(x), f - 1);
  const int j = std::min(static_cast<int>(y), f - 1 - i);
  const bool upper = (i + j < f - 1) & ((x - i) + (y - j) > 1.0);
  const int* grid = faceGrid_.data() + face * gridSize(f);
  const int c0 = grid[gridIndex(f, i + upper, j + upper)];
  const int c1 = grid[gridIndex(f, i + 1, j)], c2 = grid[gridIndex(f, i, j + 1)];

  // The best corner of that grid triangle, chosen with masks: which corner wins is a coin toss,
  // and a mispredicted branch here would cost as much as the rest of the lookup.
  const double t0 = centres_[c0].dot(d), t1 = centres_[c1].dot(d), t2 = centres_[c2].dot(d);
  const int m1 = -static_cast<int>(better(t1, c1, t0, c0));
  int bin = (c1 & m1) | (c0 & ~m1);
  double best = std::max(t0, t1);
  const int m2 = -static_cast<int>(better(t2, c2, best, bin));
  bin = (c2 & m2) | (bin & ~m2);
  best = std::max(best, t2);

  // On the Delaunay graph a bin that is not nearest has a strictly nearer neighbour (shrink the
  // cap around d through it towards it: the last bin to leave is a neighbour). So a bin all of
  // whose neighbours are farther is the nearest; it is in practice always the best corner.
  const std::array<int, 6>& ring = neighbours_[bin];
  double ringBest = centres_[ring[0]].dot(d);
  for (int r = 1; r < 6; ++r) ringBest = std::max(ringBest, centres_[ring[r]].dot(d));
  if (ringBest < best) [[likely]]
    return bin;
  // Otherwise walk uphill (a tie also comes here: equally near bins share a hull face, so the
  // lowest index among them is a neighbour).
  for (;;) {
    int next = bin;
    for (int q : neighbours_[bin]) {
      const double t = centres_[q].dot(d);
      if (better(t, q, best, next)) best = t, next = q;
    }
    if (next == bin) return bin;
    bin = next;
  }
}

void IcosahedralBins::nearest(const Vec3& direction, int n, std::vector<int>& out) const {
  ASPECT_CHECK_GE(n, 1);
  ASPECT_CHECK_LE(n, count());
  const Vec3 d = lookupDirection(direction);
  out.clear();

  if (n == 1) {
    out.push_back(nearest(d));
    return;
  }
  if (n > kMaxWalk) {
    std::vector<std::pair<double, int>> all(count());
    for (int b = 0; b < count(); ++b) all[b] = {centres_[b].dot(d), b};
    std::partial_sort(all.begin(), all.begin() + n, all.end(), [](const auto& p, const auto& q) {
      return better(p.first, p.second, q.first, q.second);
    });
    for (int r = 0; r < n; ++r) out.push_back(all[r].second);
    return;
  }

  // Best-first from the nearest bin: the (k+1)-th nearest neighbours one of the k nearest (shrink
  // the cap around d through it towards it: the last of the k to leave is a Delaunay neighbour).
  // At most 6 bins join the frontier per bin taken, so fixed arrays hold everything. The bins seen
  // so far live in a small open-addressing set at most half full; a neighbour is appended to the
  // frontier unconditionally and kept only if it was new, so the loop has few branches to miss.
  constexpr int kFrontier = 6 * kMaxWalk + 1;
  std::array<double, kFrontier + 1> frontierDot;
  std::array<int, kFrontier + 1> frontierBin;
  std::array<int, 256> seen;
  static_assert(2 * kFrontier <= 256);
  int bits = 4;
  while ((1 << bits) < 2 * (6 * n + 1)) ++bits;
  const uint32_t mask = (1u << bits) - 1;
  std::fill(seen.begin(), seen.begin() + mask + 1, -1);
  // The slot holding q, or the empty slot where it belongs.
  auto slot = [&](int q) {
    uint32_t h = (static_cast<uint32_t>(q) * 2654435761u) >> (32 - bits);
    while (seen[h] != q && seen[h] >= 0) h = (h + 1) & mask;
    return h;
  };
  const int start = nearest(d);
  frontierDot[0] = centres_[start].dot(d);
  frontierBin[0] = start;
  seen[slot(start)] = start;
  int frontierSize = 1;
  for (;;) {
    // The frontier's best, with masks rather than branches (each step is a coin toss).
    int top = 0, topBin = frontierBin[0];
    double topDot = frontierDot[0];
    for (int e = 1; e < frontierSize; ++e) {
      const int m = -static_cast<int>(better(frontierDot[e], frontierBin[e], topDot, topBin));
      top = (e & m) | (top & ~m);
      topBin = (frontierBin[e] & m) | (topBin & ~m);
      topDot = std::max(topDot, frontierDot[e]);
    }
    out.push_back(topBin);
    if (static_cast<int>(out.size()) == n) return;
    --frontierSize;
    frontierDot[top] = frontierDot[frontierSize];
    frontierBin[top] = frontierBin[frontierSize];
    const std::array<int, 6>& ring = neighbours_[topBin];
    auto push = [&](int q) {
      const uint32_t h = slot(q);
      const bool fresh = seen[h] < 0;
      seen[h] = q;
      frontierDot[frontierSize] = centres_[q].dot(d);
      frontierBin[frontierSize] = q;
      frontierSize += fresh;
    };
    push(ring[0]), push(ring[1]), push(ring[2]), push(ring[3]), push(ring[4]), push(ring[5]);
  }
}

}  // namespace aspect::directions
