#include "aspect/mesh/repair.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace aspect::mesh {
namespace {

uint64_t edgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Exact position, with -0 and 0 the same.
struct PositionKey {
  std::array<uint64_t, 3> bits;
  bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return size_t(h);
  }
};
PositionKey keyOf(const Vec3& p) {
  PositionKey k;
  for (int c = 0; c < 3; ++c) k.bits[c] = std::bit_cast<uint64_t>(p[c] == 0.0 ? 0.0 : p[c]);
  return k;
}

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Faces as corner lists over welded vertices.
struct Corners {
  std::vector<int> faceOffsets;  // faces + 1
  std::vector<int> vertex;       // welded vertex of each corner (= half-edge start)
  std::vector<int> original;     // the input vertex it came from
  std::vector<int> face;         // the face of each corner
  int next(int h) const {
    const int f = face[h];
    return h + 1 == faceOffsets[f + 1] ? faceOffsets[f] : h + 1;
  }
  int to(int h) const { return vertex[next(h)]; }
};

Vec3 faceNormal(const Corners& c, int f, const std::vector<Vec3>& positions) {
  Vec3 n = Vec3::Zero();  // Newell's method: right-handed with the corner order
  for (int h = c.faceOffsets[f]; h < c.faceOffsets[f + 1]; ++h)
    n += positions[c.vertex[h]].cross(positions[c.to(h)]);
  return n;
}

Vec3 faceCentroid(const Corners& c, int f, const std::vector<Vec3>& positions) {
  Vec3 sum = Vec3::Zero();
  for (int h = c.faceOffsets[f]; h < c.faceOffsets[f + 1]; ++h) sum += positions[c.vertex[h]];
  return sum / double(c.faceOffsets[f + 1] - c.faceOffsets[f]);
}

// Pairs the faces around an edge with more than two: sorted by angle around the edge, each face
// looks toward the side its back faces (the inside of its solid); two faces that look at each
// other and run the edge in opposite directions bound one solid and stay joined.
void pairAroundEdge(const std::vector<int>& halfedges, const Corners& c,
                    const std::vector<Vec3>& positions, std::vector<int>& mate) {
  const int a = std::min(c.vertex[halfedges[0]], c.to(halfedges[0]));
  const int b = std::max(c.vertex[halfedges[0]], c.to(halfedges[0]));
  const Vec3 axis = positions[b] - positions[a];
  if (axis.norm() == 0.0) return;
  const Vec3 d = axis.normalized(), e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  struct Around {
    double angle;
    int halfedge;
    int side;  // +1: its partner lies at increasing angle, -1: at decreasing, 0: none
  };
  std::vector<Around> around;
  for (int h : halfedges) {
    const int f = c.face[h];
    Vec3 w = faceCentroid(c, f, positions) - positions[a];
    w -= d * d.dot(w);
    const double toward = d.cross(w).dot(-faceNormal(c, f, positions));
    const int side = w.norm() == 0.0 || toward == 0.0 ? 0 : toward > 0 ? 1 : -1;
    around.push_back({std::atan2(w.dot(e2), w.dot(e1)), h, side});
  }
  std::sort(around.begin(), around.end(),
            [](const Around& x, const Around& y) { return x.angle < y.angle; });
  const int k = int(around.size());
  auto partner = [&](int i) { return around[i].side == 0 ? -1 : (i + around[i].side + k) % k; };
  for (int i = 0; i < k; ++i) {
    const int j = partner(i);
    if (j < 0 || j <= i || partner(j) != i) continue;
    const int h = around[i].halfedge, g = around[j].halfedge;
    if (c.vertex[h] == c.vertex[g]) continue;  // the same direction: not one consistent solid
    mate[h] = g;
    mate[g] = h;
  }
}

}  // namespace

Expected<RepairedMesh> repairMesh(const MeshData& in, const std::string& sourceName) {
  const int nv = int(in.positions.size());
  const int nf = int(in.faceSizes.size());
  size_t total = 0;
  for (int s : in.faceSizes) total += size_t(std::max(s, 0));
  if (total != in.faceVertices.size() || total > size_t(std::numeric_limits<int>::max() / 2))
    return Error{sourceName + ": face sizes do not match the face vertices"};
  RepairedMesh result;
  RepairReport& report = result.report;

  // Weld: every vertex maps to the first one at exactly its position.
  std::vector<int> welded(nv);
  {
    std::unordered_map<PositionKey, int, PositionHash> first;
    first.reserve(size_t(nv));
    for (int v = 0; v < nv; ++v)
      welded[v] = first.try_emplace(keyOf(in.positions[v]), v).first->second;
  }

  // Faces over welded vertices, without a vertex next to itself.
  Corners c;
  std::vector<int> keptFace(nf, -1), faceSource;
  c.faceOffsets.push_back(0);
  for (int f = 0, offset = 0; f < nf; offset += in.faceSizes[f], ++f) {
    const int size = in.faceSizes[f];
    if (size < 3)
      return Error{sourceName + ": face " + std::to_string(f + 1) + " has fewer than 3 vertices"};
    const size_t start = c.vertex.size();
    for (int i = 0; i < size; ++i) {
      const int v = in.faceVertices[size_t(offset + i)];
      if (v < 0 || v >= nv)
        return Error{sourceName + ": face " + std::to_string(f + 1) + " refers to vertex " +
                     std::to_string(v + 1) + " but the mesh has " + std::to_string(nv)};
      if (c.vertex.size() > start && c.vertex.back() == welded[v]) continue;
      c.vertex.push_back(welded[v]);
      c.original.push_back(v);
    }
    while (c.vertex.size() > start + 1 && c.vertex.back() == c.vertex[start]) {
      c.vertex.pop_back();
      c.original.pop_back();
    }
    const int kept = int(c.vertex.size() - start);
    report.repeatedCorners += size - kept;
    if (kept < 3) {
      ++report.degenerateFaces;
      c.vertex.resize(start);
      c.original.resize(start);
      continue;
    }
    keptFace[f] = int(faceSource.size());
    faceSource.push_back(f);
    c.face.insert(c.face.end(), size_t(kept), keptFace[f]);
    c.faceOffsets.push_back(int(c.vertex.size()));
  }
  const int nh = int(c.vertex.size());

  // Join the faces on each edge: two always (a wrong orientation is left for validation to
  // name), more only in the pairs the geometry gives.
  std::vector<int> mate(nh, -1);
  {
    std::unordered_map<uint64_t, std::vector<int>> onEdge;
    onEdge.reserve(size_t(nh));
    for (int h = 0; h < nh; ++h) onEdge[edgeKey(c.vertex[h], c.to(h))].push_back(h);
    std::vector<std::pair<uint64_t, const std::vector<int>*>> edges;
    for (const auto& [key, hs] : onEdge) edges.emplace_back(key, &hs);
    std::sort(edges.begin(), edges.end());  // a deterministic order of work
    for (const auto& [key, hs] : edges) {
      if (hs->size() == 2) {
        mate[(*hs)[0]] = (*hs)[1];
        mate[(*hs)[1]] = (*hs)[0];
      } else if (hs->size() > 2) {
        pairAroundEdge(*hs, c, in.positions, mate);
      }
    }
    // Reported are the input's own non-manifold edges, not those welding made and the pairing
    // took apart again.
    std::unordered_map<uint64_t, int> uses;
    uses.reserve(size_t(nh));
    for (int h = 0; h < nh; ++h)
      if (++uses[edgeKey(c.original[h], c.original[c.next(h)])] == 3) ++report.nonManifoldEdges;
  }

  // Fans: corners at one vertex joined across the edges joined above. Corner h sits at the
  // start of half-edge h.
  std::vector<int> fan(nh);
  std::iota(fan.begin(), fan.end(), 0);
  auto unite = [&](int x, int y) { fan[findRoot(fan, x)] = findRoot(fan, y); };
  for (int h = 0; h < nh; ++h) {
    const int g = mate[h];
    if (g < h) continue;
    if (c.vertex[h] != c.vertex[g]) {
      unite(h, c.next(g));
      unite(c.next(h), g);
    } else {
      unite(h, g);
      unite(c.next(h), c.next(g));
    }
  }

  // One output vertex per fan, numbered by the first input vertex in it: a mesh with nothing to
  // repair keeps its numbering (less its unused vertices).
  std::vector<std::pair<int, int>> fanOriginal(static_cast<size_t>(nh));  // (root, input vertex)
  for (int h = 0; h < nh; ++h) fanOriginal[h] = {findRoot(fan, h), c.original[h]};
  std::sort(fanOriginal.begin(), fanOriginal.end());
  fanOriginal.erase(std::unique(fanOriginal.begin(), fanOriginal.end()), fanOriginal.end());
  std::vector<std::pair<int, int>> fans;  // (smallest input vertex, root)
  std::vector<int> fansOf(nv, 0);
  for (size_t i = 0; i < fanOriginal.size(); ++i) {
    const auto [root, v] = fanOriginal[i];
    ++fansOf[v];
    if (i == 0 || fanOriginal[i - 1].first != root)
      fans.emplace_back(v, root);  // sorted: v is the smallest input vertex of this fan
    else
      ++report.weldedVertices;
  }
  // The first fan of each input vertex keeps its place; the further pieces of split vertices
  // follow all of them, so the numbering of the rest does not shift.
  std::sort(fans.begin(), fans.end());
  {
    std::vector<std::pair<int, int>> firsts, pieces;
    for (size_t i = 0; i < fans.size(); ++i)
      (i == 0 || fans[i - 1].first != fans[i].first ? firsts : pieces).push_back(fans[i]);
    firsts.insert(firsts.end(), pieces.begin(), pieces.end());
    fans = std::move(firsts);
  }
  for (int v = 0; v < nv; ++v) {
    if (fansOf[v] == 0) ++report.unusedVertices;
    if (fansOf[v] > 1) {
      ++report.splitVertices;
      report.splitPieces += fansOf[v];
    }
  }
  std::unordered_map<int, int> outOfRoot;
  outOfRoot.reserve(fans.size());
  MeshData& out = result.data;
  for (const auto& [v, root] : fans) {
    outOfRoot[root] = int(out.positions.size());
    out.positions.push_back(in.positions[v]);
    if (size_t(v) < in.vertexLines.size()) out.vertexLines.push_back(in.vertexLines[v]);
  }
  out.faceVertices.resize(size_t(nh));
  for (int h = 0; h < nh; ++h) out.faceVertices[h] = outOfRoot.at(findRoot(fan, h));
  for (size_t f = 0; f + 1 < c.faceOffsets.size(); ++f) {
    out.faceSizes.push_back(c.faceOffsets[f + 1] - c.faceOffsets[f]);
    if (size_t(faceSource[f]) < in.faceLines.size())
      out.faceLines.push_back(in.faceLines[faceSource[f]]);
  }

  // Tags follow their elements onto every piece.
  std::unordered_map<uint64_t, std::vector<std::array<int, 2>>> piecesOfEdge;
  for (int h = 0; h < nh; ++h) {
    const int x = out.faceVertices[h], y = out.faceVertices[c.next(h)];
    auto& pieces = piecesOfEdge[edgeKey(c.vertex[h], c.to(h))];
    const std::array<int, 2> piece{std::min(x, y), std::max(x, y)};
    if (std::find(pieces.begin(), pieces.end(), piece) == pieces.end()) pieces.push_back(piece);
  }
  for (const CreaseTag& t : in.creases) {
    const bool valid = t.v0 >= 0 && t.v1 >= 0 && t.v0 < nv && t.v1 < nv;
    auto it = valid ? piecesOfEdge.find(edgeKey(welded[t.v0], welded[t.v1])) : piecesOfEdge.end();
    if (it == piecesOfEdge.end()) {
      ++report.droppedTags;
      continue;
    }
    for (const auto& [x, y] : it->second) out.creases.push_back({x, y, t.sharpness});
  }
  std::unordered_map<int, std::vector<int>> piecesOfVertex;
  for (int h = 0; h < nh; ++h) {
    auto& pieces = piecesOfVertex[c.vertex[h]];
    if (std::find(pieces.begin(), pieces.end(), out.faceVertices[h]) == pieces.end())
      pieces.push_back(out.faceVertices[h]);
  }
  for (const CornerTag& t : in.corners) {
    auto it = t.vertex >= 0 && t.vertex < nv ? piecesOfVertex.find(welded[t.vertex])
                                             : piecesOfVertex.end();
    if (it == piecesOfVertex.end()) {
      ++report.droppedTags;
      continue;
    }
    for (int x : it->second) out.corners.push_back({x, t.sharpness});
  }
  for (int f : in.holes) {
    if (f < 0 || f >= nf || keptFace[f] < 0)
      ++report.droppedTags;
    else
      out.holes.push_back(keptFace[f]);
  }
  return result;
}

std::vector<std::string> describeRepair(const RepairReport& r) {
  auto count = [](int n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
  };
  std::vector<std::string> out;
  if (r.weldedVertices)
    out.push_back("welded " + count(r.weldedVertices, "duplicate vertex", "duplicate vertices") +
                  " (exactly the same position)");
  if (r.repeatedCorners)
    out.push_back("removed " + count(r.repeatedCorners, "repeated corner", "repeated corners") +
                  " (a vertex next to itself in a face)");
  if (r.degenerateFaces)
    out.push_back("dropped " + count(r.degenerateFaces, "face", "faces") +
                  " left with fewer than 3 vertices");
  if (r.nonManifoldEdges)
    out.push_back("split " + count(r.nonManifoldEdges, "non-manifold edge", "non-manifold edges") +
                  " (shared by more than two faces)");
  if (r.splitVertices)
    out.push_back("split " +
                  count(r.splitVertices, "non-manifold vertex", "non-manifold vertices") +
                  " into " + std::to_string(r.splitPieces) + ", one per fan of faces");
  if (r.unusedVertices)
    out.push_back("dropped " + count(r.unusedVertices, "unused vertex", "unused vertices"));
  if (r.droppedTags)
    out.push_back("dropped " + count(r.droppedTags, "tag", "tags") +
                  " on elements that no longer exist");
  return out;
}

}  // namespace aspect::mesh
