#include "aspect/samples/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>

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

}  // namespace
}  // namespace aspect::samples
