#pragma once
// The Catmull-Clark control mesh: polygon faces of any size over shared vertices, with OpenSubdiv's
// crease, corner and hole tags. Topology is stored apart from geometry as half-edges (one per face
// corner); every query the atlas and the limit surface need is O(1) or O(valence).

#include <array>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::mesh {

struct CreaseTag {
  int v0 = 0, v1 = 0;      // the edge's two vertices
  float sharpness = 0.0f;  // OpenSubdiv semi-sharpness; 10 or more is infinitely sharp
};

struct CornerTag {
  int vertex = 0;
  float sharpness = 0.0f;
};

// What a file (or a generator) says, before validation.
struct MeshData {
  std::vector<Vec3> positions;
  std::vector<int> faceSizes;     // vertices per face
  std::vector<int> faceVertices;  // concatenated, counter-clockwise seen from outside
  std::vector<CreaseTag> creases;
  std::vector<CornerTag> corners;
  std::vector<int> holes;  // faces with no limit surface
  // Optional: the source line of each face and vertex, for error messages (empty when unknown).
  std::vector<int> faceLines;
  std::vector<int> vertexLines;
};

// A corner of a face: the face and the index of the vertex within it.
struct FaceCorner {
  int face = -1;
  int corner = -1;
};

class ControlMesh {
 public:
  // Validates `data` and builds the topology. `sourceName` (usually the file name) starts every
  // error message. Refuses: no faces; non-finite or huge coordinates; out-of-range indices; faces
  // with fewer than three or with repeated vertices; unused vertices are allowed and ignored by
  // topology queries; edges used by more than two faces or twice in the same direction
  // (inconsistent orientation); vertices whose faces do not form one fan (non-manifold).
  static Expected<ControlMesh> create(MeshData data, const std::string& sourceName);

  int vertexCount() const { return static_cast<int>(positions_.size()); }
  int faceCount() const { return static_cast<int>(faceSizes_.size()); }
  int edgeCount() const { return static_cast<int>(edgeVertices_.size()); }
  int halfedgeCount() const { return static_cast<int>(faceVerts_.size()); }

  const std::vector<Vec3>& positions() const { return positions_; }
  const Vec3& position(int v) const { return positions_[v]; }
  Bounds3 bounds() const;

  // Faces. Half-edge h = faceOffset(f) + i runs from vertex i of face f to vertex i+1.
  int faceSize(int f) const { return faceSizes_[f]; }
  int faceOffset(int f) const { return faceOffsets_[f]; }
  std::span<const int> faceVertices(int f) const {
    return {faceVerts_.data() + faceOffsets_[f], static_cast<size_t>(faceSizes_[f])};
  }
  const std::vector<int>& faceSizes() const { return faceSizes_; }
  const std::vector<int>& allFaceVertices() const { return faceVerts_; }

  // Half-edges.
  int halfedgeFace(int h) const { return halfedgeFace_[h]; }
  int halfedgeCorner(int h) const { return h - faceOffsets_[halfedgeFace_[h]]; }
  int halfedgeFrom(int h) const { return faceVerts_[h]; }
  int halfedgeTo(int h) const { return faceVerts_[nextHalfedge(h)]; }
  int nextHalfedge(int h) const;
  int prevHalfedge(int h) const;
  int twin(int h) const { return twin_[h]; }  // -1 on a boundary
  int halfedgeEdge(int h) const { return halfedgeEdge_[h]; }

  // Edges: each undirected edge once, with v0 < v1.
  int edgeVertex(int e, int which) const { return edgeVertices_[e][which]; }
  // The half-edges of an edge: the first always exists; the second is -1 on a boundary.
  int edgeHalfedge(int e, int which) const { return edgeHalfedges_[e][which]; }
  bool isBoundaryEdge(int e) const { return edgeHalfedges_[e][1] < 0; }
  int findEdge(int v0, int v1) const;  // -1 when there is no such edge

  // Vertices. The ring lists the face corners around v counter-clockwise; each next corner lies
  // across the previous one's incoming edge. A boundary vertex's ring starts at the face whose
  // outgoing edge is a boundary edge and ends at the one whose incoming edge is.
  int valence(int v) const { return static_cast<int>(ringSize(v)); }  // faces around v
  std::span<const int> vertexRing(int v) const {  // outgoing half-edges, one per face corner
    return {ring_.data() + ringOffsets_[v], ringSize(v)};
  }
  bool isBoundaryVertex(int v) const { return vertexBoundary_[v] != 0; }
  bool isUsedVertex(int v) const { return ringSize(v) > 0; }
  // Interior vertices of valence other than 4 and boundary vertices of valence other than 2
  // (and not 1, a corner), in increasing order.
  std::vector<int> extraordinaryVertices() const;

  // Whole-surface topology.
  int boundaryLoopCount() const { return static_cast<int>(boundaryLoops_.size()); }
  const std::vector<std::vector<int>>& boundaryLoops() const { return boundaryLoops_; }
  int componentCount() const { return components_; }
  int eulerCharacteristic() const;
  int genus() const;  // summed over connected components (all orientable)

  // Ptex faces, as OpenSubdiv numbers them: a quad is one, an n-gon n (one per corner).
  int ptexFaceCount() const { return ptexCount_; }
  int firstPtexFace(int f) const { return ptexOffsets_[f]; }
  int ptexFaceOf(int ptex) const { return ptexFace_[ptex]; }  // the base face of a ptex face

  // Tags.
  const std::vector<CreaseTag>& creases() const { return creases_; }
  const std::vector<CornerTag>& corners() const { return corners_; }
  const std::vector<int>& holes() const { return holes_; }
  bool isHole(int f) const { return faceHole_[f] != 0; }

  const std::string& sourceName() const { return sourceName_; }
  // The source line of vertex v, for error messages; 0 when unknown.
  int vertexLine(int v) const {
    return static_cast<size_t>(v) < vertexLines_.size() ? vertexLines_[v] : 0;
  }

 private:
  size_t ringSize(int v) const {
    return static_cast<size_t>(ringOffsets_[v + 1] - ringOffsets_[v]);
  }

  std::string sourceName_;
  std::vector<Vec3> positions_;
  std::vector<int> faceSizes_, faceOffsets_, faceVerts_;
  std::vector<int> halfedgeFace_, twin_, halfedgeEdge_;
  std::vector<std::array<int, 2>> edgeVertices_, edgeHalfedges_;
  std::vector<int> ringOffsets_, ring_;
  std::vector<unsigned char> vertexBoundary_, faceHole_;
  std::vector<std::vector<int>> boundaryLoops_;
  int components_ = 0;
  std::vector<int> ptexOffsets_, ptexFace_;
  int ptexCount_ = 0;
  std::vector<CreaseTag> creases_;
  std::vector<CornerTag> corners_;
  std::vector<int> holes_;
  std::vector<int> vertexLines_;
};

// An OBJ file read and checked line by line (numbers, indices, tags), not yet validated as a mesh.
struct ObjFile {
  MeshData data;
  bool byteOrderMark = false;  // the file started with a UTF-8 byte-order mark (skipped)
  // Lines read and not kept: texture coordinates and normals (checked, unused) and statements
  // Aspect does not read (each warned about).
  long textureCoordinates = 0, normals = 0, unknownStatements = 0;
};

// Reads a Wavefront OBJ of at most kMeshFileLimit bytes: positions, polygon faces of any size,
// `t crease/corner/hole` tags. Line ends may be LF, CRLF or CR; a UTF-8 byte-order mark is
// skipped. Statements it does not read are logged as warnings with their line (the first few,
// then a count). Errors name the file and the line.
Expected<ObjFile> readObjData(const std::filesystem::path& path);
// The same for an OBJ file's content already in memory; `name` starts every message.
Expected<ObjFile> parseObjData(std::string text, const std::string& name);

// readObjData, then ControlMesh::create. Vertices no face uses are logged as warnings.
Expected<ControlMesh> readObj(const std::filesystem::path& path);
Expected<ControlMesh> parseObj(std::string text, const std::string& name);

// Writes positions, faces and tags as OBJ (atomically).
Status writeObj(const ControlMesh& mesh, const std::filesystem::path& path);

}  // namespace aspect::mesh
