#include "aspect/mesh/primitives.h"

#include <gtest/gtest.h>

namespace aspect::mesh {
namespace {

TEST(Primitives, TorusIsAClosedRegularGenusOneMesh) {
  auto m = ControlMesh::create(torusMeshData(10, 6, 3.0, 1.0), "torus");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->faceCount(), 60);
  EXPECT_EQ(m->edgeCount(), 120);
  EXPECT_EQ(m->genus(), 1);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  EXPECT_TRUE(m->extraordinaryVertices().empty());
  // Outward: the first face's normal points away from the tube's core circle.
  auto f = m->faceVertices(0);
  const Vec3 n =
      (m->position(f[1]) - m->position(f[0])).cross(m->position(f[3]) - m->position(f[0]));
  const Vec3 centre =
      0.25 * (m->position(f[0]) + m->position(f[1]) + m->position(f[2]) + m->position(f[3]));
  const Vec3 core = 3.0 * Vec3(centre.x(), centre.y(), 0).normalized();
  EXPECT_GT(n.dot(centre - core), 0.0);
  EXPECT_NEAR(m->bounds().max.x(), 4.0, 1e-12);
}

TEST(Primitives, TriangulatedTorusHasTwiceTheFacesAndValenceSixVertices) {
  auto m = ControlMesh::create(torusMeshData(10, 6, 3.0, 1.0, TorusFaces::Triangles), "torus");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->faceCount(), 120);
  EXPECT_EQ(m->genus(), 1);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  for (int v = 0; v < m->vertexCount(); ++v) EXPECT_EQ(m->valence(v), 6);
}

TEST(Primitives, BipyramidHasTwoVerticesOfTheAskedValence) {
  auto m = ControlMesh::create(bipyramidMeshData(100), "bipyramid");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->faceCount(), 200);
  EXPECT_EQ(m->genus(), 0);
  EXPECT_EQ(m->boundaryLoopCount(), 0);
  EXPECT_EQ(m->valence(100), 100);
  EXPECT_EQ(m->valence(101), 100);
  EXPECT_EQ(m->valence(0), 4);
  // Outward: the first face (ring, ring, top apex) faces up and out.
  auto f = m->faceVertices(0);
  const Vec3 n =
      (m->position(f[1]) - m->position(f[0])).cross(m->position(f[2]) - m->position(f[0]));
  EXPECT_GT(n.dot(m->position(f[0]) + m->position(f[2])), 0.0);
}

}  // namespace
}  // namespace aspect::mesh
