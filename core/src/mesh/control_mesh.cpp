#include "aspect/mesh/control_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace aspect::mesh {
namespace {

// Coordinates beyond this cannot be ray cast in single precision without overflow or total loss of
// precision; a control mesh that large is a unit or export error, not a model.
constexpr double kMaxCoordinate = 1e15;
constexpr double kMaxOffsetInSizes = 1e12;
constexpr double kMinSize = 1e-30;

uint64_t edgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

class ErrorPrefix {
 public:
  ErrorPrefix(const std::string& source, const std::vector<int>& faceLines,
              const std::vector<int>& vertexLines)
      : source_(source), faceLines_(faceLines), vertexLines_(vertexLines) {}

  Error face(int f, const std::string& what) const {
    std::ostringstream os;
    os << source_ << ": face " << f + 1;
    if (size_t(f) < faceLines_.size() && faceLines_[f] > 0) os << " (line " << faceLines_[f] << ")";
    os << ": " << what;
    return Error{os.str()};
  }
  Error vertex(int v, const std::string& what) const {
    std::ostringstream os;
    os << source_ << ": vertex " << v + 1;
    if (size_t(v) < vertexLines_.size() && vertexLines_[v] > 0)
      os << " (line " << vertexLines_[v] << ")";
    os << ' ' << what;
    return Error{os.str()};
  }
  Error general(const std::string& what) const { return Error{source_ + ": " + what}; }

 private:
  const std::string& source_;
  const std::vector<int>& faceLines_;
  const std::vector<int>& vertexLines_;
};

// Union-find over faces, for connected components.
int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

int ControlMesh::nextHalfedge(int h) const {
  int f = halfedgeFace_[h];
  int i = h - faceOffsets_[f] + 1;
  return faceOffsets_[f] + (i == faceSizes_[f] ? 0 : i);
}

int ControlMesh::prevHalfedge(int h) const {
  int f = halfedgeFace_[h];
  int i = h - faceOffsets_[f];
  return faceOffsets_[f] + (i == 0 ? faceSizes_[f] - 1 : i - 1);
}

Bounds3 ControlMesh::bounds() const {
  Bounds3 b;
  for (int v = 0; v < vertexCount(); ++v)
    if (isUsedVertex(v)) b.add(positions_[v]);
  return b;
}

int ControlMesh::findEdge(int v0, int v1) const {
  if (v0 < 0 || v1 < 0 || v0 >= vertexCount() || v1 >= vertexCount()) return -1;
  for (int h : vertexRing(v0)) {
    if (halfedgeTo(h) == v1) return halfedgeEdge_[h];
    int p = prevHalfedge(h);  // incoming at v0: covers the last edge of a boundary fan
    if (halfedgeFrom(p) == v1) return halfedgeEdge_[p];
  }
  return -1;
}

std::vector<int> ControlMesh::extraordinaryVertices() const {
  std::vector<int> out;
  for (int v = 0; v < vertexCount(); ++v) {
    if (!isUsedVertex(v)) continue;
    int k = valence(v);
    bool regular = isBoundaryVertex(v) ? (k == 1 || k == 2) : k == 4;
    if (!regular) out.push_back(v);
  }
  return out;
}

int ControlMesh::eulerCharacteristic() const {
  int used = 0;
  for (int v = 0; v < vertexCount(); ++v) used += isUsedVertex(v) ? 1 : 0;
  return used - edgeCount() + faceCount();
}

int ControlMesh::genus() const {
  // chi = sum over components of (2 - 2 g_i - b_i).
  return (2 * components_ - boundaryLoopCount() - eulerCharacteristic()) / 2;
}

Expected<ControlMesh> ControlMesh::create(MeshData data, const std::string& sourceName) {
  const ErrorPrefix err(sourceName, data.faceLines, data.vertexLines);
  const int nv = static_cast<int>(data.positions.size());
  const int nf = static_cast<int>(data.faceSizes.size());

  if (nf == 0) return err.general("the mesh has no faces");
  size_t total = 0;
  for (int s : data.faceSizes) total += size_t(std::max(s, 0));
  if (total != data.faceVertices.size())
    return err.general("face sizes add up to " + std::to_string(total) + " but " +
                       std::to_string(data.faceVertices.size()) + " face vertices were given");
  if (total > size_t(std::numeric_limits<int>::max() / 2))
    return err.general("too many face vertices");

  for (int v = 0; v < nv; ++v) {
    const Vec3& p = data.positions[v];
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(p[c])) return err.vertex(v, "has a non-finite coordinate");
      if (std::abs(p[c]) > kMaxCoordinate) return err.vertex(v, "has a coordinate beyond 1e15");
    }
  }

  ControlMesh m;
  m.sourceName_ = sourceName;
  m.faceSizes_ = data.faceSizes;
  m.faceVerts_ = data.faceVertices;
  m.faceOffsets_.resize(nf + 1);
  m.halfedgeFace_.resize(total);
  {
    int offset = 0;
    for (int f = 0; f < nf; ++f) {
      const int size = data.faceSizes[f];
      m.faceOffsets_[f] = offset;
      if (size < 3)
        return err.face(f, "has " + std::to_string(size) + " vertices; a face needs at least 3");
      for (int i = 0; i < size; ++i) {
        const int v = data.faceVertices[offset + i];
        if (v < 0 || v >= nv)
          return err.face(f, "refers to vertex " + std::to_string(v + 1) + " but the mesh has " +
                                 std::to_string(nv) + " vertices");
        for (int j = 0; j < i; ++j)
          if (data.faceVertices[offset + j] == v)
            return err.face(f, "uses vertex " + std::to_string(v + 1) + " twice");
        m.halfedgeFace_[offset + i] = f;
      }
      offset += size;
    }
    m.faceOffsets_[nf] = offset;
  }

  // Edges: pair up the half-edges of each undirected edge.
  const int nh = static_cast<int>(total);
  m.twin_.assign(nh, -1);
  m.halfedgeEdge_.assign(nh, -1);
  std::unordered_map<uint64_t, int> edgeOf;
  edgeOf.reserve(size_t(nh));
  // Count the faces on every edge first: an edge with three faces always has two of them running
  // the same way, and "non-manifold" is the true reason, not "inconsistent orientation".
  {
    std::unordered_map<uint64_t, int> uses;
    uses.reserve(size_t(nh));
    for (int h = 0; h < nh; ++h) {
      const int a = m.halfedgeFrom(h), b = m.halfedgeTo(h);
      if (++uses[edgeKey(a, b)] == 3)
        return err.face(
            m.halfedgeFace_[h],
            "edge " + std::to_string(a + 1) + "-" + std::to_string(b + 1) +
                " is shared by more than two faces (non-manifold edge; aspect repair splits it)");
    }
  }
  for (int h = 0; h < nh; ++h) {
    const int a = m.halfedgeFrom(h), b = m.halfedgeTo(h);
    auto [it, inserted] = edgeOf.try_emplace(edgeKey(a, b), m.edgeCount());
    const int e = it->second;
    if (inserted) {
      m.edgeVertices_.push_back({std::min(a, b), std::max(a, b)});
      m.edgeHalfedges_.push_back({h, -1});
    } else {
      auto& pair = m.edgeHalfedges_[e];
      const int first = pair[0];
      const std::string edgeName = "edge " + std::to_string(a + 1) + "-" + std::to_string(b + 1);
      if (m.halfedgeFrom(first) == a)
        return err.face(m.halfedgeFace_[h],
                        edgeName + " runs the same way as in face " +
                            std::to_string(m.halfedgeFace_[first] + 1) +
                            " (inconsistent orientation: one of them is flipped)");
      pair[1] = h;
      m.twin_[h] = first;
      m.twin_[first] = h;
    }
    m.halfedgeEdge_[h] = e;
  }
  // Convention: half-edge 0 of an edge runs from v0 to v1 whenever that half-edge exists.
  for (int e = 0; e < m.edgeCount(); ++e) {
    auto& pair = m.edgeHalfedges_[e];
    if (pair[1] >= 0 && m.halfedgeFrom(pair[0]) != m.edgeVertices_[e][0])
      std::swap(pair[0], pair[1]);
  }

  // Vertex rings: walk each fan across incoming edges and insist it covers every corner.
  std::vector<int> outgoingCount(nv, 0);
  for (int h = 0; h < nh; ++h) ++outgoingCount[m.faceVerts_[h]];
  m.ringOffsets_.assign(nv + 1, 0);
  for (int v = 0; v < nv; ++v) m.ringOffsets_[v + 1] = m.ringOffsets_[v] + outgoingCount[v];
  std::vector<int> anyOutgoing(nv, -1), boundaryStart(nv, -1), boundaryStarts(nv, 0);
  for (int h = 0; h < nh; ++h) {
    const int v = m.faceVerts_[h];
    if (anyOutgoing[v] < 0) anyOutgoing[v] = h;
    if (m.twin_[h] < 0) {
      boundaryStart[v] = h;
      ++boundaryStarts[v];
    }
  }
  m.ring_.assign(nh, -1);
  m.vertexBoundary_.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (outgoingCount[v] == 0) continue;
    if (boundaryStarts[v] > 1)
      return err.vertex(
          v, "joins " + std::to_string(boundaryStarts[v]) +
                 " separate fans of faces (non-manifold vertex; aspect repair splits it)");
    const bool boundary = boundaryStarts[v] == 1;
    m.vertexBoundary_[v] = boundary ? 1 : 0;
    int h = boundary ? boundaryStart[v] : anyOutgoing[v];
    int count = 0;
    int* out = m.ring_.data() + m.ringOffsets_[v];
    do {
      if (count == outgoingCount[v]) break;  // cannot happen for a consistent fan; guards the loop
      out[count++] = h;
      h = m.twin_[m.prevHalfedge(h)];
    } while (h >= 0 && h != out[0]);
    if (count != outgoingCount[v])
      return err.vertex(
          v, "joins separate fans of faces (non-manifold vertex; aspect repair splits it)");
  }

  // Boundary loops: from each unvisited boundary half-edge follow the boundary.
  std::vector<char> visited(nh, 0);
  for (int h = 0; h < nh; ++h) {
    if (m.twin_[h] >= 0 || visited[h]) continue;
    std::vector<int> loop;
    int g = h;
    while (!visited[g]) {
      visited[g] = 1;
      loop.push_back(m.halfedgeFrom(g));
      g = boundaryStart[m.halfedgeTo(g)];
    }
    m.boundaryLoops_.push_back(std::move(loop));
  }

  // Connected components of faces.
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int h = 0; h < nh; ++h)
    if (m.twin_[h] >= 0) {
      int a = findRoot(parent, m.halfedgeFace_[h]),
          b = findRoot(parent, m.halfedgeFace_[m.twin_[h]]);
      if (a != b) parent[a] = b;
    }
  // Faces that touch only at a vertex are joined by the manifold-vertex rule above, so edge
  // adjacency is the whole story.
  for (int f = 0; f < nf; ++f) m.components_ += findRoot(parent, f) == f ? 1 : 0;

  // Ptex numbering (Far::PtexIndices): a quad is one ptex face, an n-gon n.
  m.ptexOffsets_.resize(nf + 1);
  for (int f = 0; f < nf; ++f) {
    m.ptexOffsets_[f] = m.ptexCount_;
    const int n = m.faceSizes_[f] == 4 ? 1 : m.faceSizes_[f];
    for (int i = 0; i < n; ++i) m.ptexFace_.push_back(f);
    m.ptexCount_ += n;
  }
  m.ptexOffsets_[nf] = m.ptexCount_;

  // Tags.
  m.faceHole_.assign(nf, 0);
  for (const CreaseTag& c : data.creases) {
    const std::string name = "crease " + std::to_string(c.v0 + 1) + "-" + std::to_string(c.v1 + 1);
    if (c.v0 < 0 || c.v1 < 0 || c.v0 >= nv || c.v1 >= nv)
      return err.general(name + " refers to a vertex that does not exist");
    if (!std::isfinite(c.sharpness) || c.sharpness < 0)
      return err.general(name + " has an invalid sharpness");
    auto it = edgeOf.find(edgeKey(c.v0, c.v1));
    if (it == edgeOf.end()) return err.general(name + " is not an edge of the mesh");
  }
  for (const CornerTag& c : data.corners) {
    if (c.vertex < 0 || c.vertex >= nv)
      return err.general("corner tag refers to vertex " + std::to_string(c.vertex + 1) +
                         " which does not exist");
    if (!std::isfinite(c.sharpness) || c.sharpness < 0)
      return err.general("corner tag on vertex " + std::to_string(c.vertex + 1) +
                         " has an invalid sharpness");
  }
  for (int f : data.holes) {
    if (f < 0 || f >= nf)
      return err.general("hole tag refers to face " + std::to_string(f + 1) +
                         " which does not exist");
    m.faceHole_[f] = 1;
  }
  if (std::all_of(m.faceHole_.begin(), m.faceHole_.end(), [](unsigned char h) { return h != 0; }))
    return err.general("every face is tagged as a hole: there is no surface");
  m.creases_ = std::move(data.creases);
  m.corners_ = std::move(data.corners);
  m.holes_ = std::move(data.holes);
  m.positions_ = std::move(data.positions);
  m.vertexLines_ = std::move(data.vertexLines);
  // Every module works in the mesh's own frame (util/math.h), so place and size do not matter,
  // except that the limit surface is evaluated in double precision at the world's coordinates:
  // 10^12 sizes from the origin its points are still within 2e-4 of the size (the tessellation's
  // tolerance), farther they are not.
  // Below 1e-30 across, squared distances and products of derivatives leave double's range.
  const Bounds3 bounds = m.bounds();
  const double offset = bounds.center().norm(), size = bounds.diagonal();
  auto shown = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };
  if (!(size >= kMinSize))
    return err.general("the mesh is " + shown(size) +
                       " across; at least 1e-30 keeps its arithmetic in double precision's range "
                       "(scale it up)");
  if (offset > kMaxOffsetInSizes * size)
    return err.general("the mesh lies " + shown(offset / size) +
                       " times its own size from the origin; at most 1e12 keeps its surface "
                       "precise (move it nearer to the origin)");
  return m;
}

}  // namespace aspect::mesh
