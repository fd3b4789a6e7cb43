#include "aspect/mesh/repair.h"

#include <gtest/gtest.h>

#include "test_meshes.h"

namespace aspect::mesh {
namespace {

RepairedMesh repaired(const MeshData& d) {
  auto r = repairMesh(d, "test.obj");
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r).value() : RepairedMesh{};
}

// Both meshes side by side; `shareCoincident` makes the second use the first's vertices where
// they coincide (a truly non-manifold mesh rather than two touching ones).
MeshData joined(const MeshData& a, MeshData b, const Vec3& shift, bool shareCoincident) {
  MeshData d = a;
  const int offset = int(a.positions.size());
  std::vector<int> index(b.positions.size());
  for (size_t v = 0; v < b.positions.size(); ++v) {
    const Vec3 p = b.positions[v] + shift;
    index[v] = int(d.positions.size());
    if (shareCoincident)
      for (int u = 0; u < offset; ++u)
        if (a.positions[u] == p) index[v] = u;
    if (index[v] == int(d.positions.size())) d.positions.push_back(p);
  }
  for (int v : b.faceVertices) d.faceVertices.push_back(index[v]);
  d.faceSizes.insert(d.faceSizes.end(), b.faceSizes.begin(), b.faceSizes.end());
  return d;
}

TEST(Repair, AValidMeshComesBackUnchanged) {
  for (const MeshData& d :
       {test::cubeData(), test::torusData(4, 3), test::gridData(2), test::pentagonalPrismData()}) {
    RepairedMesh r = repaired(d);
    EXPECT_EQ(r.data.positions, d.positions);
    EXPECT_EQ(r.data.faceVertices, d.faceVertices);
    EXPECT_EQ(r.data.faceSizes, d.faceSizes);
    EXPECT_TRUE(describeRepair(r.report).empty());
  }
}

TEST(Repair, SplitsABowtieVertex) {
  MeshData d;  // two triangles sharing only vertex 0
  d.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  d.faceVertices = {0, 1, 2, 0, 3, 4};
  d.faceSizes = {3, 3};
  ASSERT_FALSE(ControlMesh::create(d, "test.obj").ok());
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.splitVertices, 1);
  EXPECT_EQ(r.report.splitPieces, 2);
  EXPECT_EQ(describeRepair(r.report),
            std::vector<std::string>{"split 1 non-manifold vertex into 2, one per fan of faces"});
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 6);
  EXPECT_EQ(m->componentCount(), 2);
  EXPECT_EQ(m->position(5), Vec3(0, 0, 0));  // the new piece is appended
}

// Two closed cubes that share one edge (and its two vertices) come apart as two closed cubes.
TEST(Repair, TwoSolidsOnOneEdgeStayClosed) {
  const MeshData d = joined(test::cubeData(), test::cubeData(), Vec3(-2, -2, 0), true);
  ASSERT_EQ(d.positions.size(), 14u);
  auto refused = ControlMesh::create(d, "test.obj");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("non-manifold edge; aspect repair splits it"),
            std::string::npos);
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.nonManifoldEdges, 1);
  EXPECT_EQ(r.report.splitVertices, 2);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 16);
  EXPECT_EQ(m->componentCount(), 2);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  EXPECT_EQ(m->genus(), 0);
}

// A strip of two quads with a fin on its middle edge: the strip's quads face each other across
// the edge (nothing lies between them below the strip) and stay joined; the fin comes off.
// Cutting every face on the edge apart would leave three loose quads.
TEST(Repair, FacesThatBoundOneSideStayJoined) {
  MeshData d;
  d.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0},
                 {1, 1, 0}, {2, 1, 0}, {1, 0, 1}, {1, 1, 1}};
  d.faceVertices = {0, 1, 4, 3, 1, 2, 5, 4, 1, 4, 7, 6};
  d.faceSizes = {4, 4, 4};
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.nonManifoldEdges, 1);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->componentCount(), 2);
  EXPECT_EQ(m->vertexCount(), 10);
  EXPECT_EQ(m->faceVertices(0)[1], m->faceVertices(1)[0]);  // the strip still shares its edge
  EXPECT_EQ(m->faceVertices(0)[2], m->faceVertices(1)[3]);
}

// Three faces running an edge the same way bound no solid: they are cut apart.
TEST(Repair, UnpairedFacesOnAnEdgeAreCutApart) {
  auto file = readObjData(test::assetPath("meshes/nonmanifold_edge.obj"));
  ASSERT_TRUE(file.ok()) << file.error().message;
  RepairedMesh r = repaired(file->data);
  EXPECT_EQ(r.report.nonManifoldEdges, 1);
  EXPECT_EQ(r.report.splitVertices, 2);
  EXPECT_EQ(r.report.splitPieces, 6);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->componentCount(), 3);
  EXPECT_EQ(m->boundaryLoopCount(), 3);
}

TEST(Repair, PyramidsTouchingAtTheApexBecomeTwoClosedSolids) {
  auto file = readObjData(test::assetPath("meshes/nonmanifold_vertex.obj"));
  ASSERT_TRUE(file.ok()) << file.error().message;
  RepairedMesh r = repaired(file->data);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->componentCount(), 2);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  EXPECT_EQ(r.report.splitVertices, 1);
}

// Exporters that give every face its own vertices: welding makes the cube again.
TEST(Repair, WeldsExactDuplicates) {
  const MeshData cube = test::cubeData();
  MeshData d;
  for (size_t f = 0, o = 0; f < cube.faceSizes.size(); o += size_t(cube.faceSizes[f]), ++f) {
    for (int i = 0; i < cube.faceSizes[f]; ++i) {
      d.faceVertices.push_back(int(d.positions.size()));
      d.positions.push_back(cube.positions[cube.faceVertices[o + size_t(i)]]);
    }
    d.faceSizes.push_back(cube.faceSizes[f]);
  }
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.weldedVertices, 16);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 8);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  EXPECT_EQ(m->faceVertices(0)[0], 0);
}

TEST(Repair, NegativeZeroWeldsWithZero) {
  MeshData d = test::gridData(1);
  const int n = int(d.positions.size());
  ASSERT_EQ(d.positions[0], Vec3(0, 0, 0));
  d.positions.push_back(Vec3(-0.0, 0.0, -0.0));  // a second quad uses it in place of vertex 0
  d.positions.push_back(Vec3(0, -1, 0));
  d.positions.push_back(Vec3(1, -1, 0));
  d.faceVertices.insert(d.faceVertices.end(), {n, n + 1, n + 2, 1});
  d.faceSizes.push_back(4);
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.weldedVertices, 1);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->boundaryLoopCount(), 1);
  EXPECT_EQ(m->componentCount(), 1);
}

TEST(Repair, DropsUnusedVerticesAndDegenerateFacesAndKeepsTags) {
  MeshData d = test::cubeData();
  d.positions.insert(d.positions.begin(), Vec3(9, 9, 9));  // unused, before every other
  for (int& v : d.faceVertices) ++v;
  d.faceVertices.insert(d.faceVertices.end(), {1, 2, 2, 1});  // nothing left once repeats go
  d.faceSizes.push_back(4);
  d.creases = {{1, 2, 2.5f}};  // the edge -1,-1,-1 to 1,-1,-1
  d.corners = {{7, 10.0f}};
  d.holes = {2, 6};  // face 6 is the degenerate one
  d.faceLines = {10, 11, 12, 13, 14, 15, 16};
  RepairedMesh r = repaired(d);
  EXPECT_EQ(r.report.unusedVertices, 1);
  EXPECT_EQ(r.report.degenerateFaces, 1);
  EXPECT_EQ(r.report.repeatedCorners, 2);
  EXPECT_EQ(r.report.droppedTags, 1);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->vertexCount(), 8);
  EXPECT_EQ(m->faceCount(), 6);
  EXPECT_EQ(r.data.positions, test::cubeData().positions);
  ASSERT_EQ(m->creases().size(), 1u);
  EXPECT_EQ(m->creases()[0].v0, 0);
  EXPECT_EQ(m->creases()[0].v1, 1);
  ASSERT_EQ(m->corners().size(), 1u);
  EXPECT_EQ(m->corners()[0].vertex, 6);
  EXPECT_EQ(m->holes(), std::vector<int>{2});
  EXPECT_EQ(r.data.faceLines, (std::vector<int>{10, 11, 12, 13, 14, 15}));
  EXPECT_EQ(describeRepair(r.report),
            (std::vector<std::string>{
                "removed 2 repeated corners (a vertex next to itself in a face)",
                "dropped 1 face left with fewer than 3 vertices", "dropped 1 unused vertex",
                "dropped 1 tag on elements that no longer exist"}));
}

// A repaired mesh holds the split pieces at the same positions; repairing it again changes
// nothing (the pieces are welded and split again the same way).
TEST(Repair, RepairingTwiceChangesNothingMore) {
  const MeshData d = joined(test::cubeData(), test::cubeData(), Vec3(-2, -2, 0), true);
  RepairedMesh once = repaired(d);
  RepairedMesh twice = repaired(once.data);
  EXPECT_EQ(twice.data.positions, once.data.positions);
  EXPECT_EQ(twice.data.faceVertices, once.data.faceVertices);
  EXPECT_TRUE(describeRepair(twice.report).empty());
}

TEST(Repair, SplitEdgeCarriesItsCreaseOntoEveryPiece) {
  MeshData d = joined(test::cubeData(), test::cubeData(), Vec3(-2, -2, 0), true);
  // The shared edge runs from (-1,-1,-1), vertex 0, to (-1,-1,1), vertex 4.
  d.creases = {{0, 4, 10.0f}};
  RepairedMesh r = repaired(d);
  auto m = ControlMesh::create(r.data, "test.obj");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->creases().size(), 2u);
}

TEST(Repair, RefusesIndicesOutOfRange) {
  MeshData d = test::cubeData();
  d.faceVertices[3] = 42;
  auto r = repairMesh(d, "test.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "test.obj: face 1 refers to vertex 43 but the mesh has 8");
}

}  // namespace
}  // namespace aspect::mesh
