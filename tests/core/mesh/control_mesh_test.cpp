#include "aspect/mesh/control_mesh.h"

#include <gtest/gtest.h>

#include <set>

#include "test_meshes.h"

namespace aspect::mesh {
namespace {

using test::build;

std::string refusal(MeshData data) {
  auto mesh = ControlMesh::create(std::move(data), "bad.obj");
  return mesh.ok() ? std::string("accepted") : mesh.error().message;
}

TEST(ControlMesh, CubeCounts) {
  ControlMesh m = build(test::cubeData());
  EXPECT_EQ(m.vertexCount(), 8);
  EXPECT_EQ(m.edgeCount(), 12);
  EXPECT_EQ(m.faceCount(), 6);
  EXPECT_EQ(m.eulerCharacteristic(), 2);
  EXPECT_EQ(m.genus(), 0);
  EXPECT_EQ(m.boundaryLoopCount(), 0);
  EXPECT_EQ(m.componentCount(), 1);
  EXPECT_EQ(m.ptexFaceCount(), 6);
  EXPECT_EQ(m.extraordinaryVertices().size(), 8u);
  for (int v = 0; v < 8; ++v) {
    EXPECT_EQ(m.valence(v), 3);
    EXPECT_FALSE(m.isBoundaryVertex(v));
  }
}

TEST(ControlMesh, TorusIsGenusOneAndRegular) {
  ControlMesh m = build(test::torusData(8, 6));
  EXPECT_EQ(m.eulerCharacteristic(), 0);
  EXPECT_EQ(m.genus(), 1);
  EXPECT_TRUE(m.extraordinaryVertices().empty());
  EXPECT_EQ(m.edgeCount(), 2 * 8 * 6);
}

TEST(ControlMesh, OpenGridHasOneBoundaryLoop) {
  const int k = 3;
  ControlMesh m = build(test::gridData(k));
  EXPECT_EQ(m.boundaryLoopCount(), 1);
  EXPECT_EQ(m.boundaryLoops()[0].size(), size_t(4 * k));
  EXPECT_EQ(m.genus(), 0);
  EXPECT_TRUE(m.extraordinaryVertices().empty());  // corners (valence 1) and sides (2) are regular
  int boundaryEdges = 0;
  for (int e = 0; e < m.edgeCount(); ++e) boundaryEdges += m.isBoundaryEdge(e) ? 1 : 0;
  EXPECT_EQ(boundaryEdges, 4 * k);
  EXPECT_EQ(m.valence(0), 1);
  EXPECT_TRUE(m.isBoundaryVertex(0));
  EXPECT_EQ(m.valence(1), 2);
  EXPECT_EQ(m.valence(k + 2), 4);
  EXPECT_FALSE(m.isBoundaryVertex(k + 2));
}

TEST(ControlMesh, BoundaryLoopFollowsBoundaryEdges) {
  ControlMesh m = build(test::gridData(2));
  const auto& loop = m.boundaryLoops()[0];
  for (size_t i = 0; i < loop.size(); ++i) {
    int e = m.findEdge(loop[i], loop[(i + 1) % loop.size()]);
    ASSERT_GE(e, 0);
    EXPECT_TRUE(m.isBoundaryEdge(e));
  }
}

TEST(ControlMesh, PtexNumberingCountsNgonCorners) {
  ControlMesh pyramid = build(test::pyramidData());  // one quad, four triangles
  EXPECT_EQ(pyramid.ptexFaceCount(), 1 + 4 * 3);
  EXPECT_EQ(pyramid.firstPtexFace(1), 1);
  EXPECT_EQ(pyramid.ptexFaceOf(3), 1);
  EXPECT_EQ(pyramid.ptexFaceOf(4), 2);
  EXPECT_EQ(pyramid.valence(4), 4);
  EXPECT_EQ(pyramid.genus(), 0);

  ControlMesh prism = build(test::pentagonalPrismData());
  EXPECT_EQ(prism.ptexFaceCount(), 5 + 5 + 5);
  EXPECT_EQ(prism.genus(), 0);
}

// Every ring is ordered: each next corner lies across the previous one's incoming edge, and a
// boundary ring starts at the face whose outgoing edge is on the boundary.
TEST(ControlMesh, VertexRingsAreOrderedFans) {
  for (MeshData data : {test::cubeData(), test::gridData(3), test::pyramidData(),
                        test::pentagonalPrismData(), test::torusData(5, 4)}) {
    ControlMesh m = build(std::move(data));
    for (int v = 0; v < m.vertexCount(); ++v) {
      auto ring = m.vertexRing(v);
      ASSERT_FALSE(ring.empty());
      for (int h : ring) EXPECT_EQ(m.halfedgeFrom(h), v);
      for (size_t i = 0; i + 1 < ring.size(); ++i)
        EXPECT_EQ(m.twin(m.prevHalfedge(ring[i])), ring[i + 1]);
      if (m.isBoundaryVertex(v)) {
        EXPECT_EQ(m.twin(ring.front()), -1);
        EXPECT_EQ(m.twin(m.prevHalfedge(ring.back())), -1);
      } else {
        EXPECT_EQ(m.twin(m.prevHalfedge(ring.back())), ring.front());
      }
    }
  }
}

TEST(ControlMesh, EdgesAreUniqueAndTwinned) {
  ControlMesh m = build(test::pentagonalPrismData());
  std::set<std::pair<int, int>> seen;
  for (int e = 0; e < m.edgeCount(); ++e) {
    int a = m.edgeVertex(e, 0), b = m.edgeVertex(e, 1);
    EXPECT_LT(a, b);
    EXPECT_TRUE(seen.insert({a, b}).second);
    int h0 = m.edgeHalfedge(e, 0), h1 = m.edgeHalfedge(e, 1);
    EXPECT_EQ(m.halfedgeFrom(h0), a);
    EXPECT_EQ(m.halfedgeTo(h0), b);
    EXPECT_EQ(m.twin(h0), h1);
    EXPECT_EQ(m.halfedgeEdge(h1), e);
    EXPECT_EQ(m.findEdge(b, a), e);
  }
  EXPECT_EQ(m.findEdge(0, 7), -1);
}

TEST(ControlMesh, TwoComponentsAddTheirGenus) {
  MeshData a = test::torusData(6, 4), b = test::torusData(6, 4, 5.0, 1.0);
  const int offset = int(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (int v : b.faceVertices) a.faceVertices.push_back(v + offset);
  a.faceSizes.insert(a.faceSizes.end(), b.faceSizes.begin(), b.faceSizes.end());
  ControlMesh m = build(std::move(a));
  EXPECT_EQ(m.componentCount(), 2);
  EXPECT_EQ(m.genus(), 2);
}

TEST(ControlMesh, RefusesEmptyMesh) {
  MeshData d;
  d.positions = {{0, 0, 0}};
  EXPECT_EQ(refusal(d), "bad.obj: the mesh has no faces");
}

TEST(ControlMesh, RefusesNonFiniteAndHugeCoordinates) {
  MeshData d = test::cubeData();
  d.positions[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(d), "bad.obj: vertex 4 has a non-finite coordinate");
  d.positions[3].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(d), "bad.obj: vertex 4 has a non-finite coordinate");
  d.positions[3].y() = 1e300;
  EXPECT_EQ(refusal(d), "bad.obj: vertex 4 has a coordinate beyond 1e15");
}

// Precision: a mesh anywhere within 1e12 of its own size from the origin is taken (the modules
// work in its own frame); farther, double precision no longer keeps its surface.
TEST(ControlMesh, RefusesAMeshFartherFromTheOriginThanItsPrecisionReaches) {
  MeshData near = test::cubeData();  // 2 x 2 x 2, diagonal 3.46
  for (Vec3& p : near.positions) p += Vec3(1e12, 0, 0);
  EXPECT_TRUE(mesh::ControlMesh::create(near, "near.obj").ok());
  MeshData tiny = test::cubeData();
  for (Vec3& p : tiny.positions) p = 1e-9 * p + Vec3(0, 1e3, 0);
  EXPECT_TRUE(mesh::ControlMesh::create(tiny, "tiny.obj").ok());
  MeshData far = test::cubeData();
  for (Vec3& p : far.positions) p += Vec3(0, 0, 1e13);
  EXPECT_EQ(refusal(far),
            "bad.obj: the mesh lies 2.89e+12 times its own size from the origin; at most 1e12 "
            "keeps its surface precise (move it nearer to the origin)");
}

TEST(ControlMesh, RefusesBadFaces) {
  MeshData d = test::cubeData();
  d.faceVertices[5] = 8;
  EXPECT_EQ(refusal(d), "bad.obj: face 2: refers to vertex 9 but the mesh has 8 vertices");
  d = test::cubeData();
  d.faceVertices[5] = -1;
  EXPECT_EQ(refusal(d), "bad.obj: face 2: refers to vertex 0 but the mesh has 8 vertices");
  d = test::cubeData();
  d.faceVertices[6] = d.faceVertices[4];
  EXPECT_EQ(refusal(d), "bad.obj: face 2: uses vertex 5 twice");
  d = test::cubeData();
  d.faceSizes = {4, 4, 4, 4, 4, 2, 2};
  EXPECT_EQ(refusal(d), "bad.obj: face 6: has 2 vertices; a face needs at least 3");
  d = test::cubeData();
  d.faceSizes.push_back(3);
  EXPECT_NE(refusal(d).find("face sizes add up to 27 but 24"), std::string::npos);
}

TEST(ControlMesh, ErrorsNameTheSourceLineWhenKnown) {
  MeshData d = test::cubeData();
  d.faceVertices[6] = d.faceVertices[4];
  d.faceLines = {10, 11, 12, 13, 14, 15};
  EXPECT_EQ(refusal(d), "bad.obj: face 2 (line 11): uses vertex 5 twice");
}

TEST(ControlMesh, RefusesInconsistentOrientation) {
  MeshData d = test::cubeData();
  std::reverse(d.faceVertices.begin() + 4, d.faceVertices.begin() + 8);  // flip face 2
  std::string why = refusal(d);
  EXPECT_NE(why.find("inconsistent orientation"), std::string::npos) << why;
}

TEST(ControlMesh, RefusesNonManifoldEdge) {
  MeshData d = test::gridData(1);  // one quad 0 1 3 2
  d.positions.push_back({0.5, 0.5, 1});
  d.positions.push_back({0.5, -0.5, 1});
  // Two more faces on edge 0-1, in both directions, so orientation alone cannot explain it.
  d.faceVertices.insert(d.faceVertices.end(), {1, 0, 4, 0, 1, 5});
  d.faceSizes.insert(d.faceSizes.end(), {3, 3});
  std::string why = refusal(d);
  EXPECT_NE(why.find("non-manifold edge; aspect repair splits it"), std::string::npos) << why;
}

TEST(ControlMesh, RefusesNonManifoldVertex) {
  // Two triangles that share only vertex 0 (a bowtie).
  MeshData d;
  d.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  d.faceVertices = {0, 1, 2, 0, 3, 4};
  d.faceSizes = {3, 3};
  std::string why = refusal(d);
  EXPECT_EQ(why,
            "bad.obj: vertex 1 joins 2 separate fans of faces (non-manifold vertex; aspect repair "
            "splits it)");

  // Two closed fans through one vertex: two pyramids glued at their apex.
  MeshData p = test::pyramidData(), q = test::pyramidData();
  for (auto& x : q.positions) x = Vec3(x.x(), x.y(), 3.0 - x.z());
  // q's apex becomes p's apex; reverse q's faces to keep it outward.
  const int offset = 5;
  for (size_t f = 0, o = 0; f < q.faceSizes.size(); o += q.faceSizes[f], ++f) {
    std::vector<int> face(q.faceVertices.begin() + o, q.faceVertices.begin() + o + q.faceSizes[f]);
    std::reverse(face.begin(), face.end());
    for (int v : face) p.faceVertices.push_back(v == 4 ? 4 : v + offset);
    p.faceSizes.push_back(q.faceSizes[f]);
  }
  p.positions.insert(p.positions.end(), q.positions.begin(), q.positions.end());
  why = refusal(p);
  EXPECT_NE(why.find("vertex 5 joins separate fans"), std::string::npos) << why;
}

TEST(ControlMesh, ValidatesTags) {
  MeshData d = test::cubeData();
  d.creases = {{0, 6, 2.0f}};
  EXPECT_EQ(refusal(d), "bad.obj: crease 1-7 is not an edge of the mesh");
  d.creases = {{0, 1, -1.0f}};
  EXPECT_EQ(refusal(d), "bad.obj: crease 1-2 has an invalid sharpness");
  d.creases = {{0, 1, 10.0f}};
  d.corners = {{9, 1.0f}};
  EXPECT_EQ(refusal(d), "bad.obj: corner tag refers to vertex 10 which does not exist");
  d.corners = {{2, 1.0f}};
  d.holes = {6};
  EXPECT_EQ(refusal(d), "bad.obj: hole tag refers to face 7 which does not exist");
  d.holes = {0, 1, 2, 3, 4, 5};
  EXPECT_EQ(refusal(d), "bad.obj: every face is tagged as a hole: there is no surface");
  d.holes = {5};
  ControlMesh m = build(d);
  EXPECT_TRUE(m.isHole(5));
  EXPECT_FALSE(m.isHole(4));
  EXPECT_EQ(m.creases().size(), 1u);
  EXPECT_EQ(m.corners().size(), 1u);
}

TEST(ControlMesh, UnusedVerticesAreIgnored) {
  MeshData d = test::cubeData();
  d.positions.push_back({100, 100, 100});
  ControlMesh m = build(d);
  EXPECT_FALSE(m.isUsedVertex(8));
  EXPECT_EQ(m.eulerCharacteristic(), 2);
  EXPECT_LT(m.bounds().max.x(), 2.0);
}

}  // namespace
}  // namespace aspect::mesh
