#include "aspect/compress/fitted_representation.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "aspect/capture/snapshot.h"
#include "aspect/directions/octahedral.h"
#include "test_scene.h"

namespace aspect::compress {
namespace {

// Smooth colour in image space, different in every view.
io::ImageRGBA gradientImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(3.0 * u + seed));
      p[1] = float(0.3 + 0.4 * v * (1 + 0.2 * seed));
      p[2] = float(0.2 + 0.3 * u * v);
      p[3] = 1.0f;
    }
  return image;
}

struct Views {
  test::SurfaceScene s{"cube.obj"};
  samples::SampleStore store{*s.atlas};
  explicit Views(int count) {
    for (int i = 0; i < count; ++i) {
      const io::ImageRGBA image = gradientImage(80, 60, i);
      auto captured = capture::captureSnapshot(*s.atlas, *s.scene,
                                               test::orbitCamera(s, -40 + 40 * i, 25, 80, 60),
                                               image, samples::SourceId(i + 1), "view");
      EXPECT_TRUE(captured.ok());
      EXPECT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
    }
  }
};

constexpr FittedModel kModels[] = {FittedModel::Network5, FittedModel::Network4,
                                   FittedModel::Mixture};

FitOptions quickOptions(FittedModel model, uint32_t seed = 1) {
  FitOptions options;
  options.model = model;
  options.hiddenUnits = 8;
  options.gaussians = 6;
  options.epochs = 20;
  options.seed = seed;
  return options;
}

TEST(FittedRepresentation, EveryModelFitsTheSamplesFarBetterThanTheirMean) {
  Views views(3);
  for (FittedModel model : kModels) {
    FitStats stats;
    const auto fitted = FittedRepresentation::fit(views.store, quickOptions(model), {}, &stats);
    ASSERT_TRUE(fitted) << fittedModelName(model);
    EXPECT_EQ(stats.samples, long(views.store.sampleCount()));
    EXPECT_GT(stats.charts, 0);
    EXPECT_EQ(stats.bytes, fitted->parameterCount() * sizeof(float));
    EXPECT_LT(stats.rmsAfter, 0.5 * stats.rmsBefore) << fittedModelName(model);
    // A lookup at a sample answers what the model learnt there: near the sample's colour.
    double sum = 0.0;
    long count = 0;
    for (int c = 0; c < views.s.atlas->chartCount(); ++c)
      for (const samples::BinnedSample& s : views.store.chart(c).samples) {
        const auto colour = fitted->radianceInChart(c, views.store.chart(c).st(s),
                                                    directions::decodeOctahedral(s.direction));
        ASSERT_TRUE(colour);
        for (int ch = 0; ch < 3; ++ch) sum += std::pow((*colour)[ch] - s.rgb[ch], 2);
        count += 3;
      }
    EXPECT_LT(std::sqrt(sum / double(count)), 0.05) << fittedModelName(model);
  }
}

TEST(FittedRepresentation, ASeedGivesTheSameModelsAndAnotherSeedOthers) {
  Views views(2);
  for (FittedModel model : kModels) {
    const auto a = FittedRepresentation::fit(views.store, quickOptions(model, 7));
    const auto b = FittedRepresentation::fit(views.store, quickOptions(model, 7));
    const auto c = FittedRepresentation::fit(views.store, quickOptions(model, 8));
    ASSERT_TRUE(a && b && c);
    bool differs = false;
    for (int chart = 0; chart < views.s.atlas->chartCount(); ++chart)
      for (const samples::BinnedSample& s : views.store.chart(chart).samples) {
        const Vec2 st = views.store.chart(chart).st(s);
        const Vec3 d = directions::decodeOctahedral(s.direction);
        const auto x = a->radianceInChart(chart, st, d), y = b->radianceInChart(chart, st, d),
                   z = c->radianceInChart(chart, st, d);
        ASSERT_TRUE(x && y && z);
        ASSERT_EQ(*x, *y) << fittedModelName(model);
        differs = differs || *x != *z;
      }
    EXPECT_TRUE(differs) << fittedModelName(model);
  }
}

// Each chart's random numbers come from the seed and the chart: one thread or several, the same.
TEST(FittedRepresentation, OneThreadAndSeveralGiveTheSameModels) {
  Views views(2);
  for (FittedModel model : kModels) {
    const auto several = FittedRepresentation::fit(views.store, quickOptions(model));
    std::optional<FittedRepresentation> one;
    tbb::task_arena(1).execute(
        [&] { one = FittedRepresentation::fit(views.store, quickOptions(model)); });
    ASSERT_TRUE(several && one);
    for (int chart = 0; chart < views.s.atlas->chartCount(); ++chart)
      for (const samples::BinnedSample& s : views.store.chart(chart).samples) {
        const Vec2 st = views.store.chart(chart).st(s);
        const Vec3 d = directions::decodeOctahedral(s.direction);
        ASSERT_EQ(*several->radianceInChart(chart, st, d), *one->radianceInChart(chart, st, d))
            << fittedModelName(model);
      }
  }
}

TEST(FittedRepresentation, ChartsWithoutSamplesHaveNoModel) {
  Views views(1);
  const auto fitted = FittedRepresentation::fit(views.store, quickOptions(FittedModel::Mixture));
  ASSERT_TRUE(fitted);
  int unseen = 0;
  for (int c = 0; c < views.s.atlas->chartCount(); ++c)
    if (views.store.chart(c).samples.empty()) {
      ++unseen;
      EXPECT_FALSE(fitted->radianceInChart(c, Vec2(0.0, 0.0), Vec3::UnitY()));
    }
  EXPECT_GT(unseen, 0);  // one view sees half the cube at most
}

TEST(FittedRepresentation, CancellingStopsTheFit) {
  Views views(1);
  EXPECT_FALSE(FittedRepresentation::fit(views.store, quickOptions(FittedModel::Network5),
                                         [](double) { return false; }));
}

}  // namespace
}  // namespace aspect::compress
