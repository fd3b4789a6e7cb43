#include "aspect/manifold/atlas.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <utility>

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

// Extraordinary vertices the tangent and frame tests look at: (name, surface, vertex).
struct EvCase {
  std::string name;
  std::unique_ptr<Surface> s;
  int vertex;
};
std::vector<EvCase> extraordinaryCases() {
  std::vector<EvCase> out;
  out.push_back({"valence 3 (cube)", makeExample("cube.obj"), 0});
  out.push_back({"valence 5", make(test::fanDiskData(5)), 0});
  out.push_back({"valence 6", make(test::fanDiskData(6)), 0});
  out.push_back({"boundary, 3 faces (L)", make(test::lShapeData()), 4});
  out.push_back({"boundary, 4 faces", make(test::halfFanData(4)), 0});
  return out;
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
  out.emplace_back("L shape (boundary vertex with 3 faces)", make(test::lShapeData()));
  out.emplace_back("half fan (boundary vertex with 4 faces)", make(test::halfFanData(4)));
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
      // The raw bumps never all vanish, so the zero-sum fallback never decides a weight.
      ASSERT_GE(charts.rawSum, 0.1) << name;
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
      // Within Atlas::kPolarTangentRadius of a polar chart's centre the tangents are, by design,
      // those at that radius.
      const bool polar = a.kind(chart) == ChartKind::Vertex ||
                         (a.kind(chart) == ChartKind::Face && a.mesh().faceSize(c->face) != 4);
      if (polar) {
        const PolarMap& map =
            a.kind(chart) == ChartKind::Vertex ? a.vertexMap(a.element(chart)) : a.faceMap(c->face);
        if (st.norm() < 1.5 * map.radiusOf(Atlas::kPolarTangentRadius)) continue;
      }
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
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    for (int chart = 0; chart < a.chartCount(); chart += 1 + a.chartCount() / 60) {
      for (int k = 0; k < 12; ++k) {
        const double r = U(rng);
        switch (a.kind(chart)) {
          case ChartKind::Vertex: {
            // Sector boundaries are the mesh edges out of the vertex.
            const PolarMap& map = a.vertexMap(a.element(chart));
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
  for (auto& [name, s, vertex] : extraordinaryCases()) {
    const Atlas& a = s->atlas;
    const int chart = a.vertexChart(vertex);
    const bool half = a.vertexMap(vertex).halfDisk;
    auto centre = a.frame(chart, Vec2::Zero());
    ASSERT_TRUE(centre.has_value()) << name;
    double worstT = 0.0, worstN = 0.0;
    for (int k = 0; k < 12; ++k) {
      const double angle = (half ? kPi : 2 * kPi) * k / 12 + 0.1;
      for (double r : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
        auto f = a.frame(chart, Vec2(r * std::cos(angle), r * std::sin(angle)));
        ASSERT_TRUE(f.has_value()) << name;
        // The frame tends to the vertex's frame, at the rate the normal does.
        EXPECT_LT((f->T - centre->T).norm(), 20 * r) << name << " r=" << r;
        EXPECT_LT((f->N - centre->N).norm(), 20 * r) << name << " r=" << r;
        worstT = std::max(worstT, (f->T - centre->T).norm() / r);
        worstN = std::max(worstN, (f->N - centre->N).norm() / r);
      }
    }
    std::printf("%s: frame |dT|/r <= %.3g, |dN|/r <= %.3g\n", name.c_str(), worstT, worstN);
  }
}

// Within Bfr's innermost approximating patch (2^-10 ptex of the vertex) its derivatives are
// unreliable (|dX/ds| at the centre was 3.5x the plateau at valence 3, 0.06x at valence 6); the
// atlas takes polar-chart tangents no closer than Atlas::kPolarTangentRadius. |dX/ds| at the
// centre and at chart radii 1e-3..1e-6 matches the plateau: a finite difference of positions at
// that radius (where Bfr is exact), which for interior vertices also matches |dX/ds| at 3x that
// radius (a real plateau).
TEST(Atlas, CentreTangentsMatchThePlateau) {
  for (auto& [name, s, vertex] : extraordinaryCases()) {
    const Atlas& a = s->atlas;
    const int chart = a.vertexChart(vertex);
    const PolarMap& map = a.vertexMap(vertex);
    const double plateauRadius = map.radiusOf(Atlas::kPolarTangentRadius);
    for (double angle : {0.0, 0.7, 1.6, 2.5, 4.0}) {
      if (map.halfDisk && angle > kPi) continue;
      const Vec2 dir(std::cos(angle), std::sin(angle));
      // Finite difference of the embedding's positions along s at the plateau radius.
      const Vec2 at = 1.001 * plateauRadius * dir;
      const double h = 1e-3 * plateauRadius;
      const Vec3 fd =
          (a.embed(chart, at + Vec2(h, 0))->position - a.embed(chart, at - Vec2(h, 0))->position) /
          (2 * h);
      const double plateau = a.embed(chart, at)->dXds.norm();
      EXPECT_NEAR(fd.norm(), plateau, 0.01 * plateau) << name << " angle " << angle;
      if (!map.halfDisk) {
        const double farther = a.embed(chart, 3.0 * plateauRadius * dir)->dXds.norm();
        EXPECT_NEAR(farther, plateau, 0.1 * plateau) << name << " angle " << angle;
      }
      if (angle == 0.0) {
        const double centre = a.embed(chart, Vec2::Zero())->dXds.norm();
        EXPECT_NEAR(centre, plateau, 0.1 * plateau) << name;
        std::printf("%s: |dX/ds| centre %.4g, plateau %.4g (chart radius %.3g)\n", name.c_str(),
                    centre, plateau, plateauRadius);
      }
      for (double r : {1e-3, 1e-4, 1e-5, 1e-6}) {
        auto e = a.embed(chart, r * dir);
        ASSERT_TRUE(e.has_value()) << name;
        EXPECT_NEAR(e->dXds.norm(), plateau, 0.1 * plateau)
            << name << " angle " << angle << " r " << r;
        EXPECT_NEAR(e->dXdt.norm(), a.embed(chart, at)->dXdt.norm(), 0.1 * plateau)
            << name << " angle " << angle << " r " << r;
      }
    }
  }
}

// The frame's first axis is continuous everywhere in a strongly curved chart, also where the
// surface turns so far that the centre's tangent projects short: walking the whole domain in
// small steps gives small changes. Thin slabs (a flattened cube) and the fish's fin, whose charts
// wrap around their thin edges.
TEST(Atlas, FramesAreContinuousInStronglyCurvedCharts) {
  std::vector<std::pair<std::string, std::unique_ptr<Surface>>> cases;
  {
    mesh::MeshData slab = test::cubeData();
    for (Vec3& p : slab.positions) p.z() *= 0.08;
    cases.emplace_back("thin slab", make(std::move(slab)));
  }
  cases.emplace_back("fish", makeExample("fish.obj"));
  for (auto& [name, s] : cases) {
    const Atlas& a = s->atlas;
    // The charts where the reference's projection gets short (the blend engages).
    std::vector<std::pair<double, int>> curved;
    for (int chart = 0; chart < a.chartCount(); ++chart) {
      auto centre = a.embed(chart, Vec2::Zero());
      if (!centre) continue;
      const Vec3 ref = centre->dXds.normalized();
      double shortest = 1.0;
      for (int i = 0; i <= 24; ++i)
        for (int j = 0; j <= 24; ++j) {
          auto e = a.embed(chart, Vec2(-0.99 + 1.98 * i / 24, -0.99 + 1.98 * j / 24));
          if (e) shortest = std::min(shortest, (ref - ref.dot(e->normal) * e->normal).norm());
        }
      curved.emplace_back(shortest, chart);
    }
    std::sort(curved.begin(), curved.end());
    ASSERT_LT(curved.front().first, 0.5) << name << ": no strongly curved chart";
    int walked = 0;
    for (size_t c = 0; c < curved.size() && c < 6 && curved[c].first < 0.6; ++c, ++walked) {
      const int chart = curved[c].second;
      const double step = 2e-3;
      double worst = 0.0, worstRatio = 0.0;
      for (int axis = 0; axis < 2; ++axis)
        for (int line = 0; line <= 16; ++line) {
          const double across = -0.98 + 1.96 * line / 16;
          std::optional<Frame> previous;
          for (double along = -1.0; along <= 1.0; along += step) {
            const Vec2 st = axis == 0 ? Vec2(along, across) : Vec2(across, along);
            auto f = a.frame(chart, st);
            if (f && previous) {
              const double dT = (f->T - previous->T).norm(), dN = (f->N - previous->N).norm();
              worst = std::max(worst, dT);
              // T follows the normal: where the surface turns fast (a fin's tip), T may turn
              // as fast, but never much faster.
              worstRatio = std::max(worstRatio, dT / (dN + 1e-3));
            }
            previous = f;
          }
        }
      // Small steps, small changes (a switch between two references would jump by ~1).
      EXPECT_LT(worst, 0.05) << name << " chart " << chart << " (" << toString(a.kind(chart))
                             << ")";
      EXPECT_LT(worstRatio, 2.5) << name << " chart " << chart << " (" << toString(a.kind(chart))
                                 << ")";
      std::printf(
          "%s chart %d (%s): shortest projection %.3f, largest step in T %.4f, |dT|/|dN| %.2f\n",
          name.c_str(), chart, toString(a.kind(chart)), curved[c].first, worst, worstRatio);
    }
    EXPECT_GE(walked, 1) << name;
  }
}

// With the characteristic exponent the limit surface moves linearly in the vertex chart's
// coordinate near an extraordinary vertex: |X(w) - X(0)| / |w| is the same at every radius, so
// chart tangents stay finite and non-zero. The plain power map (p = 1) drifts.
TEST(Atlas, VertexChartsAreLinearNearExtraordinaryVertices) {
  for (auto& [name, s, vertex] : extraordinaryCases()) {
    const mesh::ControlMesh& m = s->limit.mesh();
    const PolarMap& characteristic = s->atlas.vertexMap(vertex);
    const bool half = characteristic.halfDisk;
    // Chart radii; at boundary vertices (p ~ 0.7) those of corner radii 0.05 .. 0.005, which stay
    // above Bfr's innermost approximating patch (2^-10 ptex), where the limit is approximated by
    // a regular patch.
    std::vector<double> radii = {0.03, 0.01, 0.003};
    if (half)
      radii = {characteristic.radiusOf(0.05), characteristic.radiusOf(0.015),
               characteristic.radiusOf(0.005)};
    // Captured by name: clang 14 cannot capture structured bindings in a lambda.
    auto slopes = [&, v = vertex, surface = s.get()](const PolarMap& map, double angle) {
      std::vector<double> out;
      const int h0 = m.vertexRing(v)[0];
      const Vec3 X0 = surface->limit.position(
          ptexFromCorner(m, {m.halfedgeFace(h0), m.halfedgeCorner(h0), 0, 0}));
      for (double R : radii) {
        auto local = map.inverse(Vec2(R * std::cos(angle), R * std::sin(angle)));
        const int h = m.vertexRing(v)[local->sector];
        const CornerPoint c{m.halfedgeFace(h), m.halfedgeCorner(h), local->x, local->y};
        out.push_back((surface->limit.position(ptexFromCorner(m, c)) - X0).norm() / R);
      }
      return out;
    };
    ASSERT_NE(characteristic.p, 1.0) << name;
    PolarMap plain = characteristic;
    plain.p = 1.0;
    plain.rho = std::sqrt(0.5);
    // At a boundary vertex the boundary curve itself moves like r (eigenvalue 1/2), slower than
    // the interior (r^p): directions away from the boundary are linear.
    const std::vector<double> angles =
        half ? std::vector<double>{1.2, kPi / 2, 1.9} : std::vector<double>{0.3, 1.9, 4.0};
    for (double angle : angles) {
      auto good = slopes(characteristic, angle);
      auto bad = slopes(plain, angle);
      // Higher valences converge more slowly (their next eigenvalue is closer): 1 in 1000 at
      // valence 3 and 5, 7% at valence 6, against 37% to 63% for the plain map.
      EXPECT_NEAR(good.back() / good.front(), 1.0, 0.08) << name << " angle " << angle;
      EXPECT_GT(std::abs(bad.back() / bad.front() - 1.0), 0.25) << name;
      std::printf("%s angle %.2f: slope ratio %.4f (plain map %.4f)\n", name.c_str(), angle,
                  good.back() / good.front(), bad.back() / bad.front());
      // And the atlas's tangents there are finite and non-zero.
      const int chart = s->atlas.vertexChart(vertex);
      auto e = s->atlas.embed(chart, Vec2(0.01 * std::cos(angle), 0.01 * std::sin(angle)));
      const double length = half ? e->dXdt.norm() : e->dXds.norm();
      EXPECT_GT(length, 0.3 * good.back()) << name;
      EXPECT_LT(length, 3.0 * good.back()) << name;
    }
  }
}

// The atlas refers to its surface: a temporary surface does not compile.
template <class S>
concept CanCreateAtlasFrom = requires(S&& s) {
  Atlas::create(std::forward<S>(s));
};
static_assert(CanCreateAtlasFrom<const subd::LimitSurface&>);
static_assert(CanCreateAtlasFrom<subd::LimitSurface&>);
static_assert(!CanCreateAtlasFrom<subd::LimitSurface>);
static_assert(!CanCreateAtlasFrom<subd::LimitSurface&&>);

// Bad input to the inverse map is a programming error: checked, never read out of bounds.
TEST(AtlasDeathTest, ChartsAtChecksItsInput) {
  auto s = makeExample("cube.obj");
  const Atlas& a = s->atlas;
  EXPECT_DEATH(a.chartsAt(subd::PtexCoord{-1, 0.5, 0.5}), "out of range");
  EXPECT_DEATH(a.chartsAt(subd::PtexCoord{6, 0.5, 0.5}), "out of range");
  EXPECT_DEATH(a.chartsAt(subd::PtexCoord{0, std::nan(""), 0.5}), "finite");
  EXPECT_DEATH(a.chartsAt(subd::PtexCoord{0, 0.5, INFINITY}), "finite");
  // (u, v) just outside [0, 1] is clamped.
  EXPECT_EQ(a.chartsAt(subd::PtexCoord{0, -1e-9, 0.5}).count,
            a.chartsAt(subd::PtexCoord{0, 0.0, 0.5}).count);
}

TEST(Atlas, MemoryIsSmallPerElement) {
  auto s = makeExample("fish.obj");
  const mesh::ControlMesh& m = s->limit.mesh();
  EXPECT_LT(s->atlas.memoryBytes(),
            size_t(64) * (m.vertexCount() + m.edgeCount() + m.faceCount() + m.halfedgeCount()));
}

}  // namespace
}  // namespace aspect::manifold
