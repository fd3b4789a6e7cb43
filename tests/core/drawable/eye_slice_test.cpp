#include "aspect/drawable/eye_slice.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "aspect/capture/snapshot.h"
#include "test_scene.h"

namespace aspect::drawable {
namespace {

io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = float(0.5 + 0.4 * std::sin(0.3 * x + seed));
      p[1] = float(0.5 + 0.4 * std::sin(0.2 * y * (1 + 0.1 * seed)));
      p[2] = float(0.5 + 0.3 * std::sin(0.1 * (x + 2 * y) + seed));
      p[3] = 1.0f;
    }
  return image;
}

camera::Camera orbitCamera(const test::SurfaceScene& s, double azimuth, double elevation) {
  const Bounds3 b = s.scene->tessellation().bounds();
  const double a = azimuth * kPi / 180, e = elevation * kPi / 180;
  const Vec3 dir(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  return camera::Camera::lookAt(b.center() + 1.5 * b.diagonal() * dir, b.center(), Vec3::UnitY(),
                                35.0, 120, 90)
      .value();
}

// The cube seen from all round, baked small.
struct BakedCube {
  test::SurfaceScene s{"cube.obj"};
  samples::SampleStore store{*s.atlas};
  std::optional<compress::ImageRepresentation> rep;
  BakedCube() {
    for (int i = 0; i < 6; ++i) {
      const camera::Camera cam = orbitCamera(s, 60.0 * i, i % 2 ? 30 : -30);
      auto captured = capture::captureSnapshot(*s.atlas, *s.scene, cam, patternImage(120, 90, i),
                                               samples::SourceId(i + 1), "view");
      EXPECT_TRUE(captured.ok());
      EXPECT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
    }
    compress::BakeOptions options;
    options.layout.fixedCells = 5;
    options.layout.fixedDirections = 6;
    rep = compress::ImageRepresentation::bake(reconstruct::Reconstructor(store), options);
  }
};

BakedCube& cube() {
  static BakedCube baked;
  return baked;
}

const float* texel(const EyeSlice& slice, int chart, int i, int j) {
  const SliceTile& t = slice.tile(chart);
  return slice.texels().data() + (size_t(t.y + j) * slice.atlasWidth() + t.x + i) * 4;
}

TEST(EyeSlice, TilesArePackedWithoutOverlapAndSizedByTheCells) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  const EyeSlice slice(*c.rep);
  std::vector<uint8_t> used(size_t(slice.atlasWidth()) * slice.atlasHeight(), 0);
  for (int chart = 0; chart < slice.chartCount(); ++chart) {
    const SliceTile& t = slice.tile(chart);
    // An odd number of texels per cell (cell centres are texel centres), at least 24 a chart.
    const int n = c.rep->chart(chart).cells;
    if (n == 0) {
      EXPECT_EQ(t.size, 0);
      continue;
    }
    EXPECT_EQ(t.size % n, 0);
    EXPECT_EQ(t.size / n % 2, 1);
    EXPECT_GE(t.size, slice.options().minTexelsPerChart);
    EXPECT_LT(t.size - 2 * n, slice.options().minTexelsPerChart);
    for (int j = -1; j <= t.size; ++j)  // the tile and its gutter
      for (int i = -1; i <= t.size; ++i) {
        ASSERT_GE(t.x + i, 0);
        ASSERT_GE(t.y + j, 0);
        ASSERT_LT(t.x + i, slice.atlasWidth());
        ASSERT_LT(t.y + j, slice.atlasHeight());
        EXPECT_EQ(used[size_t(t.y + j) * slice.atlasWidth() + t.x + i]++, 0);
      }
  }
}

// Every filled texel is the representation's colour at its surface point toward the eye.
TEST(EyeSlice, TexelsHoldTheLookupTowardTheEye) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  EyeSlice slice(*c.rep);
  const Eye eye = Eye::of(orbitCamera(c.s, 20, 25));
  const std::vector<int> filled = slice.update(eye, 0.0);
  ASSERT_FALSE(filled.empty());
  const manifold::Atlas& atlas = *c.s.atlas;
  std::mt19937 rng(2);
  int checked = 0;
  for (int chart : filled) {
    const int size = slice.tile(chart).size;
    std::uniform_int_distribution<int> pick(0, size - 1);
    for (int n = 0; n < 10; ++n) {
      const int i = pick(rng), j = pick(rng);
      const Vec2 st =
          compress::chartFromGrid(atlas, chart, Vec2((i + 0.5) / size, (j + 0.5) / size));
      const auto e = atlas.embed(chart, st);
      const float* t = texel(slice, chart, i, j);
      const auto expected =
          e ? c.rep->radianceInChart(chart, st, eye.from(e->position)) : std::nullopt;
      if (!expected) {
        EXPECT_EQ(t[3], 0.0f);
        continue;
      }
      EXPECT_EQ(t[3], 1.0f);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(t[k], (*expected)[k], 1e-4);
      ++checked;
      // The gutter repeats the edge.
      if (i == 0) {
        EXPECT_EQ(texel(slice, chart, -1, j)[0], t[0]);
      }
      if (j == size - 1) {
        EXPECT_EQ(texel(slice, chart, i, size)[1], t[1]);
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// A slice that reuses another's surface points (the editor's, after an edit) is the slice made
// from scratch: the same tiles and, filled for the same eye, the same texels; whether the tiles
// kept their sizes (reused), lost their data (size 0) or are new.
TEST(EyeSlice, ReusingAnotherSlicesPointsGivesTheSliceMadeFromScratch) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  // Two of the six views: charts only the others saw have no data.
  samples::SampleStore fewer = c.store;
  for (int i = 3; i <= 6; ++i) fewer.removeSource(samples::SourceId(i));
  compress::BakeOptions options;
  options.layout.fixedCells = 5;
  options.layout.fixedDirections = 6;
  const auto partial =
      compress::ImageRepresentation::bake(reconstruct::Reconstructor(fewer), options);
  ASSERT_TRUE(partial);
  options.layout.fixedCells = 7;
  const auto finer =
      compress::ImageRepresentation::bake(reconstruct::Reconstructor(c.store), options);
  ASSERT_TRUE(finer);
  int lost = 0;
  for (int chart = 0; chart < c.rep->chartCount(); ++chart)
    lost += c.rep->chart(chart).cells > 0 && partial->chart(chart).cells == 0;
  ASSERT_GT(lost, 0);

  const Eye eye = Eye::of(orbitCamera(c.s, 20, 25)), turned = Eye::of(orbitCamera(c.s, 50, 5));
  // Equal tiles; the same texels filled for one eye, then the same charts refilled for another
  // (which reads each chart's bounding box), then the same everywhere from a colour of each
  // texel's own surface point (which reads every point, facing or not).
  auto same = [&](EyeSlice& a, EyeSlice& b) {
    ASSERT_EQ(a.chartCount(), b.chartCount());
    for (int chart = 0; chart < a.chartCount(); ++chart) {
      EXPECT_EQ(a.tile(chart).x, b.tile(chart).x);
      EXPECT_EQ(a.tile(chart).y, b.tile(chart).y);
      EXPECT_EQ(a.tile(chart).size, b.tile(chart).size);
    }
    const std::vector<int> filled = a.update(eye, 0.0);
    EXPECT_FALSE(filled.empty());
    EXPECT_EQ(filled, b.update(eye, 0.0));
    EXPECT_EQ(a.texels(), b.texels());
    EXPECT_EQ(a.update(turned, 0.5), b.update(turned, 0.5));
    EXPECT_EQ(a.texels(), b.texels());
    const manifold::Atlas& atlas = *c.s.atlas;
    auto colour = [&](int chart, const Vec2& st) -> std::optional<Vec3> {
      const auto e = atlas.embed(chart, st);
      if (!e) return std::nullopt;
      return Vec3(0.5 + 0.5 * e->normal.x(), 0.5 + 0.5 * e->normal.y(), st.x() * st.y());
    };
    a.fillWith(colour);
    b.fillWith(colour);
    EXPECT_EQ(a.texels(), b.texels());
  };
  // How many charts of `slice` share `reused`'s points: exactly those whose tile kept its size.
  auto shared = [](const EyeSlice& slice, const EyeSlice& reused) {
    int count = 0;
    for (int chart = 0; chart < slice.chartCount(); ++chart) {
      const bool kept = slice.tile(chart).size == reused.tile(chart).size;
      EXPECT_EQ(slice.sharesPoints(chart, reused), kept) << chart;
      count += slice.sharesPoints(chart, reused);
    }
    return count;
  };
  EyeSlice all(*c.rep);
  all.update(Eye::of(orbitCamera(c.s, -70, 10)), 0.0);  // filled for another eye meanwhile
  const compress::ImageRepresentation* reps[] = {&*partial, &*finer, &*c.rep};
  int sharedCharts[3];
  for (int r = 0; r < 3; ++r) {
    EyeSlice reused(*reps[r], {}, &all), scratch(*reps[r]);
    sharedCharts[r] = shared(reused, all);
    same(reused, scratch);
  }
  EXPECT_GT(sharedCharts[0], 0);                    // the charts that kept their data
  EXPECT_LT(sharedCharts[0], c.rep->chartCount());  // but not those that lost it
  EXPECT_EQ(sharedCharts[2], c.rep->chartCount());  // the same representation: all
  // And the other way: charts that gained data are computed, the rest shared.
  EyeSlice fromPartial(*partial);
  EyeSlice reused(*c.rep, {}, &fromPartial), scratch(*c.rep);
  EXPECT_GT(shared(reused, fromPartial), 0);
  same(reused, scratch);
}

// A colour that is the same from every eye (the editor's coverage heat map) fills every texel
// of the surface, gutters included, and leaves the rest transparent.
TEST(EyeSlice, AnEyeIndependentFillColoursEveryTexelOfTheSurface) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  EyeSlice slice(*c.rep);
  slice.fillWith([](int chart, const Vec2& st) -> std::optional<Vec3> {
    if (chart % 2) return std::nullopt;
    return Vec3(0.25, 0.5, std::clamp(st.x() * 0.0 + 0.75, 0.0, 1.0));
  });
  int coloured = 0, transparent = 0;
  for (int chart = 0; chart < slice.chartCount(); ++chart) {
    const int size = slice.tile(chart).size;
    for (int j = -1; j <= size; j += std::max(1, size / 3))
      for (int i = -1; i <= size; i += std::max(1, size / 3)) {
        const float* t = texel(slice, chart, std::clamp(i, -1, size), std::clamp(j, -1, size));
        if (chart % 2 || t[3] == 0.0f) {
          EXPECT_EQ(t[3], 0.0f);
          ++transparent;
          continue;
        }
        EXPECT_EQ(t[0], 0.25f);
        EXPECT_EQ(t[2], 0.75f);
        ++coloured;
      }
  }
  EXPECT_GT(coloured, 50);
  EXPECT_GT(transparent, 50);
  // The next update fills every facing chart with the eye's colours again.
  EXPECT_FALSE(slice.update(Eye::of(orbitCamera(c.s, 20, 25)), 0.0).empty());
}

TEST(EyeSlice, RefillsOnlyTheFacingChartsTheEyeTurnedPast) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  EyeSlice slice(*c.rep);
  const std::vector<int> first = slice.update(Eye::of(orbitCamera(c.s, 0, 20)), 0.5);
  int withData = 0;
  for (int chart = 0; chart < slice.chartCount(); ++chart) withData += slice.tile(chart).size > 0;
  ASSERT_GT(first.size(), 10u);
  EXPECT_LT(int(first.size()), withData);  // the back of the cube is not filled
  EXPECT_TRUE(slice.update(Eye::of(orbitCamera(c.s, 0, 20)), 0.5).empty());
  EXPECT_TRUE(slice.update(Eye::of(orbitCamera(c.s, 0.1, 20)), 0.5).empty());
  const std::vector<int> turned = slice.update(Eye::of(orbitCamera(c.s, 10, 20)), 0.5);
  EXPECT_FALSE(turned.empty());
  // Charts facing away keep no texels (alpha 0) after the first fill from the front.
  for (int chart = 0; chart < slice.chartCount(); ++chart) {
    if (slice.tile(chart).size == 0) continue;
    const bool filled = std::binary_search(first.begin(), first.end(), chart) ||
                        std::binary_search(turned.begin(), turned.end(), chart);
    if (filled) continue;
    for (int j = 0; j < slice.tile(chart).size; ++j)
      for (int i = 0; i < slice.tile(chart).size; ++i)
        EXPECT_EQ(texel(slice, chart, i, j)[3], 0.0f);
  }
  // A chart whose data changed is refilled for the same eye; nothing else is.
  const int changed = first.front();
  slice.invalidate({changed});
  EXPECT_EQ(slice.update(Eye::of(orbitCamera(c.s, 10, 20)), 0.5), std::vector<int>{changed});
}

TEST(EyeSlice, ACancelledRefillLeavesItsChartsForTheNextOne) {
  BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  const Eye eye = Eye::of(orbitCamera(c.s, 30, 10));
  EyeSlice uninterrupted(*c.rep);
  const std::vector<int> all = uninterrupted.update(eye, 0.5);
  ASSERT_FALSE(all.empty());
  EyeSlice slice(*c.rep);
  const std::atomic<bool> cancelled{true};
  EXPECT_TRUE(slice.update(eye, 0.5, &cancelled).empty());
  // Nothing was marked filled: the next refill for the same eye does every chart, and the
  // texels are those of the refill that was never interrupted.
  EXPECT_EQ(slice.update(eye, 0.5), all);
  EXPECT_EQ(slice.texels(), uninterrupted.texels());
}

}  // namespace
}  // namespace aspect::drawable
