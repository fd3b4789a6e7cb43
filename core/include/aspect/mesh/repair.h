#pragma once
// Repairs what ControlMesh::create refuses but a tool can fix without guessing. OpenSubdiv itself
// accepts non-manifold meshes; the atlas needs one fan of faces around every vertex and at most
// two faces on every edge, so such meshes are split into manifold pieces here instead.

#include <string>
#include <vector>

#include "aspect/mesh/control_mesh.h"
#include "aspect/util/expected.h"

namespace aspect::mesh {

struct RepairReport {
  int weldedVertices = 0;    // merged into another vertex at exactly the same position
  int nonManifoldEdges = 0;  // edges with more than two faces, cut between unpaired faces
  int splitVertices = 0;     // vertices whose faces formed several fans ...
  int splitPieces = 0;       // ... and the vertices they became, one per fan
  int unusedVertices = 0;    // used by no face, dropped
  int repeatedCorners = 0;   // a vertex next to itself in a face, removed
  int degenerateFaces = 0;   // faces left with fewer than three vertices, dropped
  int droppedTags = 0;       // tags on vertices, edges or faces that are gone
};

struct RepairedMesh {
  MeshData data;
  RepairReport report;
};

// Welds exact duplicate vertices, removes repeated corners and the faces they leave degenerate,
// then splits every vertex into one vertex per fan of faces. Faces on an edge with more than two
// stay joined in pairs where the geometry pairs them (adjacent around the edge, facing each other,
// oriented consistently) and are cut apart elsewhere. Unused vertices are dropped; tags follow
// their elements. The result keeps the source lines of faces and vertices for error messages.
// A mesh with nothing to repair comes back unchanged. Refuses (with `sourceName`) only faces with
// out-of-range indices or fewer than three vertices; orientation is not repaired.
Expected<RepairedMesh> repairMesh(const MeshData& data, const std::string& sourceName);

// One phrase per change, in a fixed order ("split 1 non-manifold edge"); empty if nothing changed.
std::vector<std::string> describeRepair(const RepairReport& report);

}  // namespace aspect::mesh
