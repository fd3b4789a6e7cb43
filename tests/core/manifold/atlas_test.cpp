#include "aspect/manifold/atlas.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "test_meshes.h"

namespace aspect::manifold {
namespace {

struct Surface {
  explicit Surface(mesh::ControlMesh m)
      : limit(std::move(subd::LimitSurface::create(m)).value()), atlas(Atlas::create(limit)) {}
  subd::LimitSurface limit;
  Atlas atlas;
};

std::unique_ptr<Surface> make(mesh::MeshData data) {
  return std::make_unique<Surface>(test::build(std::move(data)));
}
std::unique_ptr<Surface> makeExample(const std::string& name) {
  return std::make_unique<Surface>(test::loadExample(name));
}

subd::PtexCoord randomPoint(const mesh::ControlMesh& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (;;) {
    subd::PtexCoord p{int(rng() % m.ptexFaceCount()), U(rng), U(rng)};
    if (!m.isHole(m.ptexFaceOf(p.face))) return p;
  }
}

// Every mesh the properties below are checked on: the examples, and built meshes with
// triangles, pentagons, boundaries and valence 5 and 6.
std::vector<std::pair<std::string, std::unique_ptr<Surface>>> allSurfaces() {
  std::vector<std::pair<std::string, std::unique_ptr<Surface>>> out;
  for (const char* name : test::kClosedExamples) out.emplace_back(name, makeExample(name));
  out.emplace_back("pyramid", make(test::pyramidData()));
  out.emplace_back("pentagonal prism", make(test::pentagonalPrismData()));
  out.emplace_back("open grid", make(test::gridData(3)));
  out.emplace_back("fan disk 5", make(test::fanDiskData(5)));
  out.emplace_back("fan disk 6", make(test::fanDiskData(6)));
  return out;
}

TEST(Atlas, CubeHasThePapersTwentySixCharts) {
  auto s = makeExample("cube.obj");
  EXPECT_EQ(s->atlas.chartCount(), 26);
  EXPECT_EQ(s->atlas.chartCount(ChartKind::Vertex), 8);
  EXPECT_EQ(s->atlas.chartCount(ChartKind::Edge), 12);
  EXPECT_EQ(s->atlas.chartCount(ChartKind::Face), 6);
}

TEST(Atlas, ClosedQuadMeshesHaveVPlusEPlusFCharts) {
  for (const char* name : {"torus.obj", "genus2.obj"}) {
    auto s = makeExample(name);
    const mesh::ControlMesh& m = s->limit.mesh();
    EXPECT_EQ(s->atlas.chartCount(), m.vertexCount() + m.edgeCount() + m.faceCount()) << name;
  }
  auto t = make(test::torusData(7, 5));
  EXPECT_EQ(t->atlas.chartCount(), 35 + 70 + 35);
}

TEST(Atlas, HolesHaveNoFaceChart) {
  mesh::MeshData d = test::cubeData();
  d.holes = {2};
  auto s = make(d);
  EXPECT_EQ(s->atlas.chartCount(), 25);  // the hole's vertices and edges still touch other faces
  EXPECT_EQ(s->atlas.faceChart(2), -1);
  EXPECT_EQ(s->atlas.chartsAt(subd::PtexCoord{2, 0.5, 0.5}).count, 0);
}

TEST(Atlas, WeightsArePartitionOfUnityEverywhere) {
  for (auto& [name, s] : allSurfaces()) {
    std::mt19937 rng(11);
    const mesh::ControlMesh& m = s->limit.mesh();
    double maxError = 0.0;
    int minCount = 3;
    for (int i = 0; i < 100000; ++i) {
      ChartPoints charts = s->atlas.chartsAt(randomPoint(m, rng));
      double sum = 0.0;
      for (const ChartPoint& c : charts) {
        ASSERT_GE(c.weight, 0.0) << name;
        ASSERT_LE(c.weight, 1.0) << name;
        ASSERT_GE(c.chart, 0) << name;
        sum += c.weight;
      }
      minCount = std::min(minCount, charts.count);
      maxError = std::max(maxError, std::abs(sum - 1.0));
    }
    EXPECT_LT(maxError, 1e-12) << name;
    EXPECT_GE(minCount, 1) << name;
  }
}

TEST(Atlas, AGenericPointLiesInThreeCharts) {
  auto s = makeExample("cube.obj");
  std::mt19937 rng(2);
  long total = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) total += s->atlas.chartsAt(randomPoint(s->limit.mesh(), rng)).count;
  EXPECT_GT(double(total) / n, 2.99);
}

// Inverse then forward: every chart that contains a point maps its (s, t) back to that point.
TEST(Atlas, InverseThenForwardReturnsTheSamePoint) {
  for (auto& [name, s] : allSurfaces()) {
    std::mt19937 rng(4);
    const mesh::ControlMesh& m = s->limit.mesh();
    for (int i = 0; i < 5000; ++i) {
      subd::PtexCoord p = randomPoint(m, rng);
      const Vec3 X = s->limit.position(p);
      for (const ChartPoint& c : s->atlas.chartsAt(p)) {
        auto back = s->atlas.ptexFromChart(c.chart, c.st);
        ASSERT_TRUE(back.has_value()) << name << " chart " << c.chart;
        EXPECT_NEAR((s->limit.position(*back) - X).norm(), 0.0, 1e-9) << name;
      }
    }
  }
}

// Forward then inverse: a random (s, t) in a chart's domain comes back with the same (s, t).
TEST(Atlas, ForwardThenInverseReturnsTheSameChartCoordinates) {
  for (auto& [name, s] : allSurfaces()) {
    std::mt19937 rng(6);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    int inside = 0;
    for (int i = 0; i < 20000; ++i) {
      const int chart = int(rng() % s->atlas.chartCount());
      const Vec2 st(U(rng), U(rng));
      auto c = s->atlas.cornerFromChart(chart, st);
      if (!c) continue;
      ++inside;
      auto back = s->atlas.chartFromCorner(chart, *c);
      ASSERT_TRUE(back.has_value()) << name << " chart " << chart;
      EXPECT_NEAR((*back - st).norm(), 0.0, 1e-9) << name << " chart " << chart;
    }
    EXPECT_GT(inside, 5000) << name;
  }
}

TEST(Atlas, BoundaryChartsAreSectorsAndHalfDiamonds) {
  auto s = make(test::gridData(3));
  const Atlas& a = s->atlas;
  const mesh::ControlMesh& m = s->limit.mesh();
  const int corner = a.vertexChart(0);  // grid corner, valence 1
  EXPECT_TRUE(a.cornerFromChart(corner, Vec2(0.3, 0.2)).has_value());
  EXPECT_FALSE(a.cornerFromChart(corner, Vec2(0.3, -0.2)).has_value());
  // A quarter turn of the upper half disk is the corner's one quadrant.
  EXPECT_TRUE(a.cornerFromChart(corner, Vec2(0.01, 0.5)).has_value());
  const int e = m.findEdge(0, 1);
  ASSERT_TRUE(m.isBoundaryEdge(e));
  EXPECT_TRUE(a.cornerFromChart(a.edgeChart(e), Vec2(0.1, 0.2)).has_value());
  EXPECT_FALSE(a.cornerFromChart(a.edgeChart(e), Vec2(0.1, -0.2)).has_value());
  Vec2 lo, hi;
  a.domainBounds(a.edgeChart(e), &lo, &hi);
  EXPECT_EQ(lo.y(), 0.0);
}

// dX/ds and dX/dt by the chain rule agree with finite differences of the embedding. The stencil
// stays inside one corner quadrant: across ptex edges near extraordinary vertices the exact
// embedding is only C0 in its parameters (the surface itself is smooth).
TEST(Atlas, EmbeddingTangentsMatchFiniteDifferences) {
  for (auto& [name, s] : allSurfaces()) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> U(-0.95, 0.95);
    const double h = 1e-6;
    const double scale = s->limit.mesh().bounds().diagonal();
    const Atlas& a = s->atlas;
    int checked = 0;
    for (int i = 0; i < 4000 && checked < 1500; ++i) {
      const int chart = int(rng() % a.chartCount());
      const Vec2 st(U(rng), U(rng));
      auto c = a.cornerFromChart(chart, st);
      if (!c || st.norm() < 1e-2) continue;
      bool sameCorner = true;
      for (Vec2 d : {Vec2(h, 0), Vec2(-h, 0), Vec2(0, h), Vec2(0, -h)}) {
        auto cd = a.cornerFromChart(chart, st + d);
        sameCorner &= cd && cd->face == c->face && cd->corner == c->corner;
      }
      if (!sameCorner) continue;
      auto e = a.embed(chart, st);
      ++checked;
      const Vec3 fds =
          (a.embed(chart, st + Vec2(h, 0))->position - a.embed(chart, st - Vec2(h, 0))->position) /
          (2 * h);
      const Vec3 fdt =
          (a.embed(chart, st + Vec2(0, h))->position - a.embed(chart, st - Vec2(0, h))->position) /
          (2 * h);
      EXPECT_NEAR((fds - e->dXds).norm(), 0.0, 1e-5 * scale * (1 + e->dXds.norm()))
          << name << " chart " << chart;
      EXPECT_NEAR((fdt - e->dXdt).norm(), 0.0, 1e-5 * scale * (1 + e->dXdt.norm()))
          << name << " chart " << chart;
      // Orientation preserving: the chart's tangents span the outward normal.
      EXPECT_GT(e->dXds.cross(e->dXdt).dot(e->normal), 0.0) << name << " chart " << chart;
    }
    EXPECT_GT(checked, 500) << name;
  }
}

// Walk a short segment in chart c's coordinates across a seam (a mesh edge or a corner quadrant
// boundary) and check that every chart's normalised weight has matching one-sided derivatives.
void expectWeightsC1Across(const Atlas& a, int chart, const Vec2& onSeam, const Vec2& direction,
                           const std::string& where) {
  const double h = 1e-4;
  auto weightsAt = [&](double tau) {
    std::vector<std::pair<int, double>> w;
    auto c = a.cornerFromChart(chart, onSeam + tau * direction);
    if (!c) return w;
    for (const ChartPoint& cp : a.chartsAt(*c)) w.emplace_back(cp.chart, cp.weight);
    return w;
  };
  auto weightOf = [](const std::vector<std::pair<int, double>>& w, int id) {
    for (auto& [c, value] : w)
      if (c == id) return value;
    return 0.0;
  };
  auto w0 = weightsAt(0), wp = weightsAt(h), wm = weightsAt(-h), wp2 = weightsAt(2 * h),
       wm2 = weightsAt(-2 * h);
  if (w0.empty() || wp.empty() || wm.empty() || wp2.empty() || wm2.empty()) return;
  std::vector<int> ids;
  for (auto* w : {&w0, &wp, &wm})
    for (auto& [c, value] : *w) ids.push_back(c);
  for (int id : ids) {
    // One-sided second-order derivative estimates on each side of the seam.
    const double right =
        (-3 * weightOf(w0, id) + 4 * weightOf(wp, id) - weightOf(wp2, id)) / (2 * h);
    const double left = (3 * weightOf(w0, id) - 4 * weightOf(wm, id) + weightOf(wm2, id)) / (2 * h);
    EXPECT_NEAR(left, right, 2e-3 * (1 + std::abs(left))) << where << ": weight of chart " << id;
    // And continuous.
    EXPECT_NEAR(weightOf(wp, id), weightOf(wm, id), 1e-2) << where;
  }
}

TEST(Atlas, BlendsAreC1AcrossSeams) {
  for (auto& [name, s] : allSurfaces()) {
    const Atlas& a = s->atlas;
    const mesh::ControlMesh& m = s->limit.mesh();
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    for (int chart = 0; chart < a.chartCount(); chart += 1 + a.chartCount() / 60) {
      for (int k = 0; k < 12; ++k) {
        const double r = U(rng);
        switch (a.kind(chart)) {
          case ChartKind::Vertex: {
            // Sector boundaries are the mesh edges out of the vertex.
            const PolarMap map = m.isBoundaryVertex(a.element(chart))
                                     ? PolarMap::boundary(m.valence(a.element(chart)))
                                     : PolarMap::interior(m.valence(a.element(chart)));
            const int sector = int(rng() % map.sectors);
            const Vec2 on = map.forward(sector, r, 0.0);
            const Vec2 across(-on.y(), on.x());
            expectWeightsC1Across(a, chart, on, across.normalized(), name + " vertex chart");
            break;
          }
          case ChartKind::Edge:
            expectWeightsC1Across(a, chart, Vec2(2 * r - 1, 0.0), Vec2(0, 1), name + " edge t=0");
            expectWeightsC1Across(a, chart, Vec2(0.0, 0.9 * (r - 0.5)), Vec2(1, 0),
                                  name + " edge s=0");
            break;
          case ChartKind::Face:
            expectWeightsC1Across(a, chart, Vec2(0.0, 2 * r - 1), Vec2(1, 0), name + " face s=0");
            expectWeightsC1Across(a, chart, Vec2(2 * r - 1, 0.0), Vec2(0, 1), name + " face t=0");
            break;
        }
      }
    }
  }
}

TEST(Atlas, SharpnessKeepsAPartitionOfUnityAndSharpensTheDominantChart) {
  auto s = makeExample("cube.obj");
  std::mt19937 rng(10);
  const subd::PtexCoord p{0, 0.16, 0.41};  // in a vertex-edge overlap
  ChartPoints soft = s->atlas.chartsAt(p);
  BlendOptions crisp;
  crisp.sharpness = 8.0;
  s->atlas.setBlendOptions(crisp);
  ChartPoints sharp = s->atlas.chartsAt(p);
  double softMax = 0, sharpMax = 0, sum = 0;
  for (const ChartPoint& c : soft) softMax = std::max(softMax, c.weight);
  for (const ChartPoint& c : sharp) {
    sharpMax = std::max(sharpMax, c.weight);
    sum += c.weight;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_LT(softMax, 0.99);
  EXPECT_GT(sharpMax, softMax);
}

// The local frame moves continuously along chart coordinates, across every seam, and near
// extraordinary vertices of valence 3, 5 and 6 it converges as the point approaches the vertex.
TEST(Atlas, FramesAreContinuousAcrossSeams) {
  for (auto& [name, s] : allSurfaces()) {
    const Atlas& a = s->atlas;
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> U(-0.9, 0.9);
    const double h = 1e-5;
    for (int i = 0; i < 3000; ++i) {
      const int chart = int(rng() % a.chartCount());
      Vec2 st(U(rng), U(rng));
      // Put half of the points exactly on a seam of the chart's coordinates.
      if (i % 2) (i % 4 == 1 ? st.x() : st.y()) = 0.0;
      if (st.norm() < 0.05) continue;
      auto f0 = a.frame(chart, st - Vec2(h, h)), f1 = a.frame(chart, st + Vec2(h, h));
      if (!f0 || !f1) continue;
      EXPECT_LT((f0->T - f1->T).norm(), 1e-2) << name << " chart " << chart;
      EXPECT_LT((f0->N - f1->N).norm(), 1e-2) << name << " chart " << chart;
    }
  }
}

TEST(Atlas, FramesConvergeAtExtraordinaryVertices) {
  std::vector<std::pair<std::string, std::unique_ptr<Surface>>> cases;
  cases.emplace_back("valence 3 (cube)", makeExample("cube.obj"));
  cases.emplace_back("valence 5", make(test::fanDiskData(5)));
  cases.emplace_back("valence 6", make(test::fanDiskData(6)));
  for (auto& [name, s] : cases) {
    const Atlas& a = s->atlas;
    const int chart = a.vertexChart(0);
    auto centre = a.frame(chart, Vec2::Zero());
    ASSERT_TRUE(centre.has_value()) << name;
    for (int k = 0; k < 12; ++k) {
      const double angle = 2 * kPi * k / 12 + 0.1;
      for (double r : {1e-2, 1e-3, 1e-4}) {
        auto f = a.frame(chart, Vec2(r * std::cos(angle), r * std::sin(angle)));
        ASSERT_TRUE(f.has_value()) << name;
        // The frame tends to the vertex's frame, at the rate the normal does.
        EXPECT_LT((f->T - centre->T).norm(), 20 * r) << name << " r=" << r;
        EXPECT_LT((f->N - centre->N).norm(), 20 * r) << name << " r=" << r;
      }
    }
  }
}

// With the characteristic exponent the limit surface moves linearly in the vertex chart's
// coordinate near an extraordinary vertex: |X(w) - X(0)| / |w| is the same at every radius, so
// chart tangents stay finite and non-zero. The plain power map (p = 1) drifts.
TEST(Atlas, VertexChartsAreLinearNearExtraordinaryVertices) {
  for (int k : {3, 5, 6}) {
    auto s = k == 3 ? makeExample("cube.obj") : make(test::fanDiskData(k));
    const mesh::ControlMesh& m = s->limit.mesh();
    auto slopes = [&](const PolarMap& map, double angle) {
      std::vector<double> out;
      const int h0 = m.vertexRing(0)[0];
      const Vec3 X0 =
          s->limit.position(ptexFromCorner(m, {m.halfedgeFace(h0), m.halfedgeCorner(h0), 0, 0}));
      for (double R : {0.03, 0.01, 0.003}) {
        auto local = map.inverse(Vec2(R * std::cos(angle), R * std::sin(angle)));
        const int h = m.vertexRing(0)[local->sector];
        const CornerPoint c{m.halfedgeFace(h), m.halfedgeCorner(h), local->x, local->y};
        out.push_back((s->limit.position(ptexFromCorner(m, c)) - X0).norm() / R);
      }
      return out;
    };
    const PolarMap characteristic = PolarMap::interior(k);
    PolarMap plain = characteristic;
    plain.p = 1.0;
    plain.rho = std::sqrt(0.5);
    for (double angle : {0.3, 1.9, 4.0}) {
      auto good = slopes(characteristic, angle);
      auto bad = slopes(plain, angle);
      // Higher valences converge more slowly (their next eigenvalue is closer): 1 in 1000 at
      // valence 3 and 5, 7% at valence 6, against 37% to 63% for the plain map.
      EXPECT_NEAR(good.back() / good.front(), 1.0, 0.08) << "valence " << k << " angle " << angle;
      EXPECT_GT(std::abs(bad.back() / bad.front() - 1.0), 0.25) << "valence " << k;
      // And the atlas's tangent there is finite and non-zero.
      const int chart = s->atlas.vertexChart(0);
      const double length =
          s->atlas.embed(chart, Vec2(0.01 * std::cos(angle), 0.01 * std::sin(angle)))->dXds.norm();
      EXPECT_GT(length, 0.3 * good.back());
      EXPECT_LT(length, 3.0 * good.back());
    }
  }
}

TEST(Atlas, MemoryIsSmallPerElement) {
  auto s = makeExample("fish.obj");
  const mesh::ControlMesh& m = s->limit.mesh();
  EXPECT_LT(s->atlas.memoryBytes(),
            size_t(64) * (m.vertexCount() + m.edgeCount() + m.faceCount() + m.halfedgeCount()));
}

}  // namespace
}  // namespace aspect::manifold
