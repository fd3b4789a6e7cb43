#include "aspect/raycast/tessellation.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "aspect/util/log.h"
#include "test_meshes.h"

namespace aspect::raycast {
namespace {

// Collects log messages while alive.
struct LogCapture {
  std::vector<std::string> messages;
  LogCapture() {
    setLogSink([this](LogLevel level, std::string_view m) {
      if (level != LogLevel::Info) messages.emplace_back(m);
    });
  }
  ~LogCapture() {
    setLogSink([](LogLevel level, std::string_view m) {  // like the default sink
      if (level != LogLevel::Info)
        std::fprintf(stderr, "aspect: %.*s\n", static_cast<int>(m.size()), m.data());
    });
  }
};

subd::LimitSurface surfaceOf(mesh::MeshData data) {
  auto s = subd::LimitSurface::create(test::build(std::move(data)));
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return std::move(s).value();
}

Vec3 vertex(const Tessellation& t, uint32_t i) {
  return t.vertex(int(i));
}

Vec3 corner(const Tessellation& t, int tri, int k) {
  return vertex(t, t.triangles()[3 * tri + k]);
}

// (b1, b2) barycentrics of corner k.
std::pair<float, float> cornerBarycentric(int k) {
  return k == 0 ? std::pair{0.0f, 0.0f} : k == 1 ? std::pair{1.0f, 0.0f} : std::pair{0.0f, 1.0f};
}

// Directed edge -> number of uses.
std::map<std::pair<uint32_t, uint32_t>, int> directedEdges(const Tessellation& t) {
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  const auto& tris = t.triangles();
  for (int i = 0; i < t.triangleCount(); ++i)
    for (int k = 0; k < 3; ++k) ++edges[{tris[3 * i + k], tris[3 * i + (k + 1) % 3]}];
  return edges;
}

struct Named {
  std::string name;
  mesh::MeshData data;
};

std::vector<Named> closedMeshes() {
  std::vector<Named> out = {{"cube", test::cubeData()},
                            {"torus", test::torusData(12, 8)},
                            {"pyramid", test::pyramidData()},
                            {"pentagonal prism", test::pentagonalPrismData()}};
  return out;
}

// A torus with one vertex pulled far out: the faces around it are much more curved than the
// rest, so their grids are finer and their neighbours are stitched to them.
mesh::MeshData spikedTorusData() {
  mesh::MeshData data = test::torusData(12, 8);
  data.positions[0] *= 2.5;
  return data;
}

// And a flat grid with one raised vertex: flat faces need the fewest segments.
mesh::MeshData bumpGridData() {
  mesh::MeshData data = test::gridData(8);
  for (Vec3& p : data.positions)
    if (std::abs(p.x() - 0.5) < 1e-9 && std::abs(p.y() - 0.5) < 1e-9) p.z() = 0.4;
  return data;
}

void expectClosedOrientedManifold(const subd::LimitSurface& surface, const std::string& name) {
  const Tessellation t = Tessellation::build(surface);
  ASSERT_GT(t.triangleCount(), 0) << name;
  const auto edges = directedEdges(t);
  int bad = 0;
  for (const auto& [e, count] : edges) {
    auto twin = edges.find({e.second, e.first});
    if (count != 1 || twin == edges.end() || twin->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << name << ": triangle edges not used exactly once in each direction";
  // Every vertex is used, and the Euler characteristic is the control mesh's.
  std::set<uint32_t> used(t.triangles().begin(), t.triangles().end());
  EXPECT_EQ(static_cast<int>(used.size()), t.vertexCount()) << name;
  const int64_t V = t.vertexCount(), E = static_cast<int64_t>(edges.size()) / 2,
                F = t.triangleCount();
  EXPECT_EQ(V - E + F, surface.mesh().eulerCharacteristic()) << name;
}

TEST(Tessellation, ClosedMeshesGiveClosedOrientedManifolds) {
  for (auto& [name, data] : closedMeshes()) expectClosedOrientedManifold(surfaceOf(data), name);
  expectClosedOrientedManifold(surfaceOf(spikedTorusData()), "spiked torus");
  for (const std::string& name : test::closedExamples()) {
    auto s = subd::LimitSurface::create(test::loadExample(name));
    ASSERT_TRUE(s.ok()) << s.error().message;
    expectClosedOrientedManifold(*s, name);
  }
}

TEST(Tessellation, GridSizesFollowTheSegmentCount) {
  const auto cube = surfaceOf(test::cubeData());
  const Tessellation t = Tessellation::build(cube);
  const int N = t.segmentsPerEdge();
  EXPECT_EQ(N % 2, 0);
  EXPECT_GE(N, 2);
  EXPECT_LE(N, 64);
  EXPECT_EQ(t.triangleCount(), 6 * N * N * 2);
  EXPECT_EQ(t.vertexCount(), 6 * N * N + 2);                  // closed genus 0: V = F/2 + 2
  EXPECT_EQ(t.vertices().size(), 3u * t.vertexCount() + 4u);  // 16 bytes of padding
  EXPECT_NEAR(t.tolerance(), 2e-4 * cube.mesh().bounds().diagonal(), 1e-15);

  for (int e = 0; e < cube.mesh().edgeCount(); ++e) EXPECT_EQ(t.segmentsOnEdge(e), N);

  // A finer tolerance never coarsens the grid; the bounds are honoured (and made even).
  TessellationOptions fine;
  fine.relativeTolerance = 1e-6;
  {
    LogCapture capture;
    EXPECT_EQ(Tessellation::build(cube, fine).segmentsPerEdge(), 64);
    fine.maxSegmentsPerEdge = 9;
    EXPECT_EQ(Tessellation::build(cube, fine).segmentsPerEdge(), 8);
    // An unreachable tolerance is reported.
    ASSERT_EQ(capture.messages.size(), 2u);
    EXPECT_NE(capture.messages[0].find("above the tolerance"), std::string::npos)
        << capture.messages[0];
  }
  TessellationOptions coarse;
  coarse.relativeTolerance = 0.5;
  coarse.minSegmentsPerEdge = 3;
  EXPECT_EQ(Tessellation::build(cube, coarse).segmentsPerEdge(), 4);
}

// The stored (u, v) of every triangle corner evaluates to that corner's vertex: shared vertices
// agree between the ptex faces that meet there.
void expectCornersOnSurface(const subd::LimitSurface& surface, const std::string& name) {
  const Tessellation t = Tessellation::build(surface);
  const double scale = surface.mesh().bounds().diagonal();
  double worst = 0.0;
  for (int i = 0; i < t.triangleCount(); ++i)
    for (int k = 0; k < 3; ++k) {
      const auto [b1, b2] = cornerBarycentric(k);
      const subd::PtexCoord at = t.ptexAt(i, b1, b2);
      EXPECT_EQ(at.face, t.param(i).ptexFace);
      worst = std::max(worst, (surface.position(at) - corner(t, i, k)).norm());
    }
  EXPECT_LT(worst, 1e-6 * scale) << name;
}

TEST(Tessellation, PtexOfCornersReproducesTheVertices) {
  for (auto& [name, data] : closedMeshes()) expectCornersOnSurface(surfaceOf(data), name);
  expectCornersOnSurface(surfaceOf(test::gridData(3)), "grid");
  expectCornersOnSurface(surfaceOf(spikedTorusData()), "spiked torus");
  expectCornersOnSurface(surfaceOf(bumpGridData()), "bump grid");
  for (const std::string& name : test::closedExamples()) {
    auto s = subd::LimitSurface::create(test::loadExample(name));
    ASSERT_TRUE(s.ok());
    expectCornersOnSurface(*s, name);
  }
}

// Random points of random triangles are within the tolerance of the limit surface at their
// interpolated ptex coordinate (within `ptexSlack` times the tolerance), and their distance to
// the surface (along its normal) is within the tolerance.
void expectWithinTolerance(const subd::LimitSurface& surface, const std::string& name,
                           const TessellationOptions& options = {}, double ptexSlack = 1.0) {
  const Tessellation t = Tessellation::build(surface, options);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> tri(0, t.triangleCount() - 1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  double worst = 0.0, worstDistance = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const int k = tri(rng);
    float b1 = unit(rng), b2 = unit(rng);
    if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
    const Vec3 p = (1.0 - b1 - b2) * corner(t, k, 0) + b1 * corner(t, k, 1) + b2 * corner(t, k, 2);
    const subd::LimitPoint s = surface.evaluate(t.ptexAt(k, b1, b2));
    worst = std::max(worst, (p - s.P).norm());
    worstDistance = std::max(worstDistance, std::abs((p - s.P).dot(s.normal())));
  }
  EXPECT_LE(worst, ptexSlack * t.tolerance())
      << name << " with " << t.segmentsPerEdge() << " segments";
  EXPECT_LE(worstDistance, t.tolerance()) << name;
}

TEST(Tessellation, TrianglesAreWithinTheToleranceOfTheLimitSurface) {
  for (auto& [name, data] : closedMeshes()) expectWithinTolerance(surfaceOf(data), name);
  expectWithinTolerance(surfaceOf(test::fanDiskData(3)), "fan of 3");
  expectWithinTolerance(surfaceOf(test::fanDiskData(5)), "fan of 5");
  expectWithinTolerance(surfaceOf(test::fanDiskData(7)), "fan of 7");
  expectWithinTolerance(surfaceOf(spikedTorusData()), "spiked torus");
  {
    // Next to a boundary extraordinary vertex the surface mixes two powers of r (the boundary
    // curve moves like r, the interior like r^0.8), which no single characteristic map
    // linearises: there the ptex coordinate of a hit may be off by somewhat more than the
    // tolerance even at the finest grid (the tessellation says so in a warning); the distance
    // to the surface is still within it.
    LogCapture capture;
    expectWithinTolerance(surfaceOf(test::lShapeData()), "L shape", {}, 2.0);
  }
  TessellationOptions loose;
  loose.relativeTolerance = 1e-2;
  expectWithinTolerance(surfaceOf(test::cubeData()), "cube (loose)", loose);
  expectWithinTolerance(surfaceOf(test::pentagonalPrismData()), "prism (loose)", loose);
  for (const std::string& name : test::closedExamples()) {
    auto s = subd::LimitSurface::create(test::loadExample(name));
    ASSERT_TRUE(s.ok());
    expectWithinTolerance(*s, name);
  }
}

TEST(Tessellation, EachFaceIsAsFineAsItsOwnCurvatureNeeds) {
  const auto grid = surfaceOf(bumpGridData());
  const Tessellation t = Tessellation::build(grid);
  const mesh::ControlMesh& mesh = grid.mesh();
  int coarsest = 1 << 30;
  for (int e = 0; e < mesh.edgeCount(); ++e) {
    EXPECT_EQ(t.segmentsOnEdge(e) % 2, 0);
    coarsest = std::min(coarsest, t.segmentsOnEdge(e));
  }
  // Far from the bump the grid is flat: the fewest segments. Next to it, many more.
  EXPECT_EQ(coarsest, 2);
  EXPECT_GE(t.segmentsPerEdge(), 8 * coarsest);
  // So the whole costs a fraction of one grid as fine as the finest face everywhere.
  const int uniform = 2 * mesh.faceCount() * t.segmentsPerEdge() * t.segmentsPerEdge();
  EXPECT_LT(t.triangleCount(), uniform / 4) << t.triangleCount() << " of " << uniform;
  expectWithinTolerance(grid, "bump grid");

  // Every edge has the finer count of its two faces; the coarser face stitches to it.
  const auto torus = surfaceOf(spikedTorusData());
  const Tessellation s = Tessellation::build(torus);
  std::set<int> counts;
  for (int e = 0; e < torus.mesh().edgeCount(); ++e) counts.insert(s.segmentsOnEdge(e));
  EXPECT_GE(counts.size(), 3u);
  expectClosedOrientedManifold(torus, "spiked torus");
}

// Triangle normals agree with the limit surface's outward normal.
void expectOutward(const subd::LimitSurface& surface, const std::string& name, bool closed) {
  const Tessellation t = Tessellation::build(surface);
  int disagree = 0;
  double volume = 0.0;
  for (int i = 0; i < t.triangleCount(); ++i) {
    const Vec3 a = corner(t, i, 0), b = corner(t, i, 1), c = corner(t, i, 2);
    const Vec3 n = (b - a).cross(c - a);
    const Vec3 limitNormal = surface.evaluate(t.ptexAt(i, 1.0f / 3, 1.0f / 3)).normal();
    disagree += !(n.dot(limitNormal) > 0.0);
    volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_EQ(disagree, 0) << name;
  if (closed) {
    EXPECT_GT(volume, 0.0) << name << ": the enclosed volume must be positive";
  }
}

TEST(Tessellation, CreasedMeshesAreClosedAndWithinTolerance) {
  auto m = mesh::readObj(test::assetPath("meshes/creased_cube.obj"));
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_FALSE(m->creases().empty());
  auto s = subd::LimitSurface::create(*m);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expectClosedOrientedManifold(*s, "creased cube");
  expectCornersOnSurface(*s, "creased cube");
  // Next to the cusp of the sharp corner the finest grid leaves the ptex coordinate about twice
  // the tolerance off (the tessellation says so in a warning); the distance is within it.
  LogCapture capture;
  expectWithinTolerance(*s, "creased cube", {}, 2.0);
  ASSERT_FALSE(capture.messages.empty());
  EXPECT_NE(capture.messages[0].find("above the tolerance"), std::string::npos);
}

TEST(Tessellation, TrianglesFaceOutward) {
  for (auto& [name, data] : closedMeshes()) expectOutward(surfaceOf(data), name, true);
  expectOutward(surfaceOf(spikedTorusData()), "spiked torus", true);
  expectOutward(surfaceOf(bumpGridData()), "bump grid", false);
  expectOutward(surfaceOf(test::gridData(4)), "grid", false);
  for (const std::string& name : test::closedExamples()) {
    auto s = subd::LimitSurface::create(test::loadExample(name));
    ASSERT_TRUE(s.ok());
    expectOutward(*s, name, true);
  }
}

TEST(Tessellation, OpenGridBoundaryLiesOnTheLimitBoundary) {
  const int k = 3;
  const auto grid = surfaceOf(test::gridData(k));
  const Tessellation t = Tessellation::build(grid);
  const int N = t.segmentsPerEdge();
  const auto edges = directedEdges(t);
  int boundary = 0;
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    if (edges.count({e.second, e.first})) continue;
    ++boundary;
    // The limit boundary of the flat grid is the square's outline (boundaries interpolate).
    for (uint32_t v : {e.first, e.second}) {
      const Vec3 p = vertex(t, v);
      const double d =
          std::min({std::abs(p.x()), std::abs(p.x() - 1), std::abs(p.y()), std::abs(p.y() - 1)});
      EXPECT_LT(d, 1e-6) << p.transpose();
    }
    const Vec3 a = vertex(t, e.first), b = vertex(t, e.second);
    EXPECT_TRUE(std::abs(a.x() - b.x()) < 1e-6 || std::abs(a.y() - b.y()) < 1e-6);
  }
  EXPECT_EQ(boundary, 4 * k * N);
  // And the boundary of a gently curved disk is where the ptex boundary meets boundary edges:
  // every boundary triangle edge has both corners on a ptex side that belongs to a boundary edge.
  const auto disk = surfaceOf(test::fanDiskData(5));
  const Tessellation d = Tessellation::build(disk);
  const mesh::ControlMesh& mesh = disk.mesh();
  const auto diskEdges = directedEdges(d);
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> where;  // edge -> (tri, corner)
  for (int i = 0; i < d.triangleCount(); ++i)
    for (int c = 0; c < 3; ++c)
      where[{d.triangles()[3 * i + c], d.triangles()[3 * i + (c + 1) % 3]}] = {i, c};
  int diskBoundary = 0;
  for (const auto& [e, count] : diskEdges) {
    if (diskEdges.count({e.second, e.first})) continue;
    ++diskBoundary;
    const auto [tri, c] = where[e];
    const TriangleParam& p = d.param(tri);
    const int c1 = (c + 1) % 3;
    // Quads only here: side v = 0 is edge 0, u = 1 edge 1, v = 1 edge 2, u = 0 edge 3.
    int side = -1;
    if (p.v[c] == 0 && p.v[c1] == 0) side = 0;
    if (p.u[c] == 1 && p.u[c1] == 1) side = 1;
    if (p.v[c] == 1 && p.v[c1] == 1) side = 2;
    if (p.u[c] == 0 && p.u[c1] == 0) side = 3;
    ASSERT_GE(side, 0);
    const int f = mesh.ptexFaceOf(p.ptexFace);
    EXPECT_TRUE(mesh.isBoundaryEdge(mesh.halfedgeEdge(mesh.faceOffset(f) + side)));
  }
  int boundarySegments = 0;
  for (int e = 0; e < mesh.edgeCount(); ++e)
    if (mesh.isBoundaryEdge(e)) boundarySegments += d.segmentsOnEdge(e);
  EXPECT_EQ(diskBoundary, boundarySegments);
}

TEST(Tessellation, HoleFacesHaveNoTriangles) {
  mesh::MeshData data = test::cubeData();
  data.holes = {1};  // the top face (z = 1)
  const auto cube = surfaceOf(data);
  const Tessellation t = Tessellation::build(cube);
  const int N = t.segmentsPerEdge();
  EXPECT_EQ(t.triangleCount(), 5 * N * N * 2);
  for (int i = 0; i < t.triangleCount(); ++i)
    EXPECT_NE(cube.mesh().ptexFaceOf(t.param(i).ptexFace), 1);
  // The hole's outline is the only boundary: N segments per edge of the hole.
  const auto edges = directedEdges(t);
  int boundary = 0;
  for (const auto& [e, count] : edges) boundary += !edges.count({e.second, e.first});
  EXPECT_EQ(boundary, 4 * N);
}

// The counts are known before anything is allocated: a tessellation that would need more than
// the limit is refused with its size and the limit; one that fits is built, to the triangle as
// the refusal counted it.
TEST(Tessellation, RefusesWhatWouldExceedTheMemoryLimit) {
  const auto cube = surfaceOf(test::cubeData());
  const Tessellation fits = Tessellation::build(cube);
  TessellationOptions tight;
  tight.memoryLimitBytes = 900;
  auto refused = Tessellation::create(cube, tight);
  ASSERT_FALSE(refused.ok());
  const std::string& message = refused.error().message;
  EXPECT_NE(message.find(std::to_string(fits.triangleCount()) + " triangles"), std::string::npos)
      << message;
  EXPECT_NE(message.find("900 bytes"), std::string::npos) << message;
  EXPECT_NE(message.find("refused before allocating"), std::string::npos) << message;
  tight.memoryLimitBytes = 64u << 20;
  auto made = Tessellation::create(cube, tight);
  ASSERT_TRUE(made.ok()) << made.error().message;
  EXPECT_EQ(made->triangleCount(), fits.triangleCount());
}

}  // namespace
}  // namespace aspect::raycast
