#include "aspect/samples/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "test_meshes.h"

namespace aspect::samples {
namespace {

// A view's samples on a grid over part of one chart's domain (s from `from` to `to`, as fractions).
std::vector<Sample> viewOf(const manifold::Atlas& atlas, int chart, SourceId source, double from,
                           double to) {
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  std::vector<Sample> out;
  for (int j = 0; j <= 40; ++j)
    for (int i = 0; i <= 40; ++i) {
      const double fs = from + (to - from) * i / 40.0, ft = j / 40.0;
      const Vec2 st(lo.x() + fs * (hi.x() - lo.x()), lo.y() + ft * (hi.y() - lo.y()));
      if (!atlas.cornerFromChart(chart, st)) continue;
      Sample s;
      s.chart = uint32_t(chart);
      s.s = float(st.x());
      s.t = float(st.y());
      s.direction = directions::encodeOctahedral(Vec3(0.2, 0.3, 1).normalized());
      s.source = source;
      out.push_back(s);
    }
  return out;
}

double controlDiagonal(const subd::LimitSurface& limit) {
  Bounds3 b;
  for (const Vec3& p : limit.mesh().positions()) b.add(p);
  return b.diagonal();
}

// The cube's surface with an empty store, and its first face chart.
struct CubeStore {
  subd::LimitSurface limit =
      std::move(subd::LimitSurface::create(test::loadExample("cube.obj"))).value();
  manifold::Atlas atlas = manifold::Atlas::create(limit);
  SampleStore store{atlas};
  int chart = firstFaceChart(atlas);
  static int firstFaceChart(const manifold::Atlas& atlas) {
    int c = 0;
    while (atlas.kind(c) != manifold::ChartKind::Face) ++c;
    return c;
  }
};

TEST(Coverage, CountsTheVisibleViewsThatSawEachPoint) {
  CubeStore cube;
  const manifold::Atlas& atlas = cube.atlas;
  SampleStore& store = cube.store;
  const int chart = cube.chart;
  // A face chart: the whole of it seen by view 2, its first half also by view 1 and view 3.
  ASSERT_TRUE(store.setSource(1, viewOf(atlas, chart, 1, 0.0, 0.5)));
  ASSERT_TRUE(store.setSource(2, viewOf(atlas, chart, 2, 0.0, 1.0)));
  ASSERT_TRUE(store.setSource(3, viewOf(atlas, chart, 3, 0.0, 0.5)));
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  auto at = [&](const CoverageMap& map, double fs, double ft) {
    return map.viewsSeeing(chart, lo + Vec2(fs, ft).cwiseProduct(hi - lo));
  };
  const CoverageMap all(store);
  EXPECT_EQ(at(all, 0.2, 0.5), 3);
  EXPECT_EQ(at(all, 0.85, 0.5), 1);
  store.setSourceWeight(3, 0.0f);  // a hidden view does not count
  EXPECT_EQ(at(CoverageMap(store), 0.2, 0.5), 2);
  // Another chart nobody saw.
  EXPECT_EQ(all.viewsSeeing(chart == 0 ? 1 : 0, Vec2::Zero()), 0);
}

// The directions a view saw are "seen"; the opposite side of the sphere is not.
TEST(Coverage, DirectionBinsTowardAViewAreSeenAndTheOthersNot) {
  CubeStore cube;
  SampleStore& store = cube.store;
  ASSERT_TRUE(store.setSource(1, viewOf(cube.atlas, cube.chart, 1, 0.0, 1.0)));
  const Vec3 toward = Vec3(0.2, 0.3, 1).normalized();  // viewOf's direction
  std::vector<DirectionState> states = directionStates(store);
  ASSERT_EQ(states.size(), size_t(store.bins().count()));
  EXPECT_EQ(states[size_t(store.bins().nearest(toward))], DirectionState::Seen);
  EXPECT_NE(states[size_t(store.bins().nearest(-toward))], DirectionState::Seen);
  EXPECT_EQ(std::count(states.begin(), states.end(), DirectionState::Seen), 1);
  store.setSourceWeight(1, 0.0f);  // hidden: nothing is seen
  states = directionStates(store);
  EXPECT_EQ(std::count(states.begin(), states.end(), DirectionState::Seen), 0);
}

// Every point of the surface lies in exactly one face chart: what lets sourceSites take each
// sample once.
TEST(Coverage, EveryPointLiesInExactlyOneFaceChart) {
  for (const char* example : {"cube.obj", "fish.obj"}) {
    const subd::LimitSurface limit =
        std::move(subd::LimitSurface::create(test::loadExample(example))).value();
    const manifold::Atlas atlas = manifold::Atlas::create(limit);
    std::mt19937 random(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < 400; ++i) {
      const subd::PtexCoord p{int(random() % uint32_t(limit.ptexFaceCount())), unit(random),
                              unit(random)};
      int faceCharts = 0;
      for (const manifold::ChartPoint& c : atlas.chartsAt(p))
        faceCharts += atlas.kind(c.chart) == manifold::ChartKind::Face;
      EXPECT_EQ(faceCharts, 1) << example << " ptex " << p.face << " (" << p.u << ", " << p.v
                               << ")";
    }
  }
}

// A source's sites are its samples' surface points, each once, thinned to the number asked for.
TEST(Coverage, SourceSitesAreWhereTheSourcesSamplesLie) {
  CubeStore cube;
  const manifold::Atlas& atlas = cube.atlas;
  std::vector<Sample> samples = viewOf(atlas, cube.chart, 4, 0.0, 1.0);
  const size_t onFace = samples.size();
  // The same source's samples in a vertex chart as well (a capture puts a pixel's sample in
  // every chart there): not counted again.
  int vertexChart = 0;
  while (atlas.kind(vertexChart) != manifold::ChartKind::Vertex) ++vertexChart;
  for (const Sample& s : viewOf(atlas, vertexChart, 4, 0.0, 1.0)) samples.push_back(s);
  ASSERT_TRUE(cube.store.setSource(4, samples));
  ASSERT_TRUE(cube.store.setSource(5, viewOf(atlas, cube.chart, 5, 0.0, 0.3)));

  const std::vector<Vec3> all = sourceSites(cube.store, 4, 1'000'000);
  EXPECT_EQ(all.size(), onFace);
  // Each is one of the face chart's samples' points (to the store's 16-bit quantisation).
  const double diagonal = controlDiagonal(cube.limit);
  for (size_t i = 0; i < all.size(); i += 37) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < onFace; ++k)
      nearest = std::min(
          nearest,
          (atlas.embed(cube.chart, Vec2(samples[k].s, samples[k].t))->position - all[i]).norm());
    EXPECT_LT(nearest, 1e-3 * diagonal);
  }
  const std::vector<Vec3> thinned = sourceSites(cube.store, 4, 200);
  EXPECT_LE(thinned.size(), 200u);
  EXPECT_GE(thinned.size(), 100u);
  EXPECT_TRUE(sourceSites(cube.store, 9, 200).empty());  // no such source
  cube.store.removeSource(4);
  EXPECT_TRUE(sourceSites(cube.store, 4, 200).empty());
  EXPECT_FALSE(sourceSites(cube.store, 5, 200).empty());
}

}  // namespace
}  // namespace aspect::samples
