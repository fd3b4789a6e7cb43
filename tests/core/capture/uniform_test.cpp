#include "aspect/capture/uniform.h"

#include <gtest/gtest.h>

#include <set>

#include "test_meshes.h"

namespace aspect::capture {
namespace {

TEST(Uniform, SamplesEveryChartFromOutwardDirections) {
  auto limit = std::move(subd::LimitSurface::create(test::loadExample("torus.obj"))).value();
  const manifold::Atlas atlas = manifold::Atlas::create(limit);
  UniformOptions options;
  options.pointsPerSide = 4;
  options.directionFrequency = 2;  // 42 directions, about half of them outward
  UniformStats stats;
  // The colour tells the direction, so the test can check it arrived with the sample.
  auto samples = captureUniform(
      atlas, [](const SurfacePoint&, const Vec3& d) { return Vec3(0.5 * (d + Vec3::Ones())); }, 4,
      options, {}, &stats);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  std::set<uint32_t> charts;
  for (const samples::Sample& s : *samples) {
    charts.insert(s.chart);
    ASSERT_EQ(s.source, 4);
    const auto e = atlas.embed(int(s.chart), Vec2(s.s, s.t));
    ASSERT_TRUE(e.has_value());
    const Vec3 d = s.outgoing();
    EXPECT_GT(d.dot(e->normal), options.minCosine - 1e-4);
    EXPECT_NEAR((s.colour() - 0.5 * (d + Vec3::Ones())).norm(), 0.0, 1e-4);
  }
  EXPECT_EQ(int(charts.size()), atlas.chartCount()) << "every chart is sampled";
  EXPECT_EQ(stats.samples, long(samples->size()));
  // Each point sees between a third and two thirds of the 42 directions.
  EXPECT_GT(double(stats.samples) / stats.points, 42 / 3.0);
  EXPECT_LT(double(stats.samples) / stats.points, 42 * 2 / 3.0);
}

TEST(Uniform, RefusesNonFiniteColours) {
  auto limit = std::move(subd::LimitSurface::create(test::loadExample("cube.obj"))).value();
  const manifold::Atlas atlas = manifold::Atlas::create(limit);
  auto r = captureUniform(
      atlas,
      [](const SurfacePoint& p, const Vec3&) {
        return p.chart == 5 ? Vec3(std::nan(""), 0, 0) : Vec3(1, 1, 1);
      },
      1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("chart 5"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("non-finite"), std::string::npos);
}

}  // namespace
}  // namespace aspect::capture
