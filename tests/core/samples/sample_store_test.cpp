#include "aspect/samples/sample_store.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "test_meshes.h"

namespace aspect::samples {
namespace {

struct Cube {
  Cube()
      : limit(std::move(subd::LimitSurface::create(test::loadExample("cube.obj"))).value()),
        atlas(manifold::Atlas::create(limit)) {}
  subd::LimitSurface limit;
  manifold::Atlas atlas;
};

// Random samples inside chart domains, directions in a few clusters that drift across the domain
// (like snapshots from a perspective camera: each view's direction changes with the point).
std::vector<Sample> randomSamples(const manifold::Atlas& atlas, SourceId source, int count,
                                  uint32_t seed, int charts = -1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 0.01);
  const Vec3 clusters[3] = {Vec3(1, 0.3, 0.2).normalized(), Vec3(-0.2, 1, 0.1).normalized(),
                            Vec3(0.1, -0.4, 1).normalized()};
  std::vector<Sample> out;
  const int chartCount = charts < 0 ? atlas.chartCount() : charts;
  while (int(out.size()) < count) {
    const int chart = int(rng() % chartCount);
    Vec2 lo, hi;
    atlas.domainBounds(chart, &lo, &hi);
    const Vec2 st(lo.x() + (u(rng) + 1) / 2 * (hi.x() - lo.x()),
                  lo.y() + (u(rng) + 1) / 2 * (hi.y() - lo.y()));
    if (!atlas.cornerFromChart(chart, st)) continue;
    const Vec3 drift = 0.25 * Vec3(st.x(), st.y(), -st.x());
    const Vec3 d = (clusters[rng() % 3] + drift + Vec3(g(rng), g(rng), g(rng))).normalized();
    Sample s;
    s.chart = uint32_t(chart);
    s.s = float(st.x());
    s.t = float(st.y());
    s.direction = directions::encodeOctahedral(d);
    s.rgb[0] = float(rng() % 256) / 255.0f;
    s.rgb[1] = float(source);
    s.rgb[2] = 0.5f;
    s.source = source;
    out.push_back(s);
  }
  return out;
}

// Every sample with its chart, as a comparable tuple; (s, t) quantised as the store keeps it.
using Key = std::tuple<int, uint16_t, uint16_t, uint32_t, float, float, float, int>;
std::multiset<Key> contents(const SampleStore& store) {
  std::multiset<Key> keys;
  for (int c = 0; c < store.atlas().chartCount(); ++c)
    for (const BinnedSample& s : store.chart(c).samples)
      keys.insert({c, s.s, s.t, s.direction, s.rgb[0], s.rgb[1], s.rgb[2], s.source});
  return keys;
}
std::multiset<Key> contents(const manifold::Atlas& atlas, std::span<const Sample> samples) {
  std::multiset<Key> keys;
  for (const Sample& s : samples) {
    Vec2 lo, hi;
    atlas.domainBounds(int(s.chart), &lo, &hi);
    const DomainQuantizer q{lo, hi - lo};
    keys.insert({int(s.chart), q.encodeS(s.s), q.encodeT(s.t), s.direction, s.rgb[0], s.rgb[1],
                 s.rgb[2], s.source});
  }
  return keys;
}

TEST(SampleStore, QuantisedDomainPointsAreWithinAStepOfTheOriginal) {
  const DomainQuantizer q{Vec2(-1, 0), Vec2(2, 1)};
  for (double s : {-1.0, -0.3, 0.0, 0.123456, 1.0})
    for (double t : {0.0, 0.5, 0.999}) {
      const Vec2 back = q.decode(q.encodeS(s), q.encodeT(t));
      EXPECT_NEAR(back.x(), s, 2.0 / 65535 / 2 + 1e-12);
      EXPECT_NEAR(back.y(), t, 1.0 / 65535 / 2 + 1e-12);
    }
}

TEST(SampleStore, EverySampleIsInItsCellAndBinExactlyOnce) {
  Cube cube;
  SampleStore store(cube.atlas);
  const auto samples = randomSamples(cube.atlas, 1, 40000, 7);
  ASSERT_TRUE(store.setSource(1, samples));
  EXPECT_EQ(store.sampleCount(), samples.size());
  EXPECT_EQ(contents(store), contents(cube.atlas, samples));
  for (int c = 0; c < cube.atlas.chartCount(); ++c) {
    const ChartBins& cb = store.chart(c);
    if (cb.samples.empty()) continue;
    ASSERT_GE(cb.gridSize, 1);
    std::vector<int> seen(cb.samples.size(), 0);
    for (int y = 0; y < cb.gridSize; ++y)
      for (int x = 0; x < cb.gridSize; ++x) {
        int previousBin = -1;
        for (const BinEntry& e : cb.cell(x, y)) {
          EXPECT_GT(int(e.bin), previousBin) << "entries sorted by bin, one per bin";
          previousBin = e.bin;
          if (e.filled) continue;
          for (uint32_t i = e.first; i < e.first + e.count; ++i) {
            const BinnedSample& s = cb.samples[i];
            ++seen[i];
            EXPECT_EQ(cb.cellX(cb.st(s).x()), x);
            EXPECT_EQ(cb.cellY(cb.st(s).y()), y);
            EXPECT_EQ(s.bin, e.bin);
            EXPECT_EQ(int(s.bin), store.bins().nearest(directions::decodeOctahedral(s.direction)));
          }
        }
      }
    for (int n : seen) ASSERT_EQ(n, 1);
  }
}

TEST(SampleStore, GridsHoldTensToHundredsOfSamplesPerCell) {
  Cube cube;
  SampleStore store(cube.atlas);
  ASSERT_TRUE(store.setSource(1, randomSamples(cube.atlas, 1, 200000, 3)));
  for (int c = 0; c < cube.atlas.chartCount(); ++c) {
    const ChartBins& cb = store.chart(c);
    ASSERT_GT(cb.gridSize, 1);
    int occupied = 0;
    for (int y = 0; y < cb.gridSize; ++y)
      for (int x = 0; x < cb.gridSize; ++x) {
        bool direct = false;
        for (const BinEntry& e : cb.cell(x, y)) direct = direct || !e.filled;
        occupied += direct;
      }
    // The finest grid whose occupied cells still hold the target (64) on average: between the
    // target and what one step coarser gives (about (N / (N - 1))^2 more).
    const double perCell = double(cb.samples.size()) / occupied;
    const double coarser = std::pow(double(cb.gridSize) / (cb.gridSize - 1), 2.0);
    EXPECT_GE(perCell, store.options().samplesPerCellTarget) << "chart " << c;
    EXPECT_LE(perCell, 1.2 * coarser * store.options().samplesPerCellTarget) << "chart " << c;
  }
}

TEST(SampleStore, FillReferencesTheClosestSamplesOfTheBinWithinAFifthOfTheDomain) {
  Cube cube;
  BinningOptions options;
  options.samplesPerCellTarget = 16;
  SampleStore store(cube.atlas, options);
  ASSERT_TRUE(store.setSource(1, randomSamples(cube.atlas, 1, 80000, 11)));
  size_t filled = 0, missing = 0;
  for (int c = 0; c < cube.atlas.chartCount(); ++c) {
    const ChartBins& cb = store.chart(c);
    Vec2 lo, hi;
    cube.atlas.domainBounds(c, &lo, &hi);
    const double radius = options.fillRadius * std::max(hi.x() - lo.x(), hi.y() - lo.y());
    // Brute force: per bin, the samples of the chart.
    std::map<int, std::vector<uint32_t>> byBin;
    for (uint32_t i = 0; i < cb.samples.size(); ++i) byBin[cb.samples[i].bin].push_back(i);
    for (int y = 0; y < cb.gridSize; ++y)
      for (int x = 0; x < cb.gridSize; ++x) {
        const Vec2 centre = cb.lo + Vec2((x + 0.5) * cb.cellSize.x(), (y + 0.5) * cb.cellSize.y());
        std::map<int, const BinEntry*> entries;
        for (const BinEntry& e : cb.cell(x, y)) entries[e.bin] = &e;
        for (const auto& [bin, indices] : byBin) {
          auto it = entries.find(bin);
          if (it != entries.end() && !it->second->filled) continue;  // the cell has its own
          std::vector<std::pair<double, uint32_t>> near;
          for (uint32_t i : indices) {
            const double d2 = (cb.st(cb.samples[i]) - centre).squaredNorm();
            if (d2 <= radius * radius) near.push_back({d2, i});
          }
          std::sort(near.begin(), near.end());
          if (near.empty()) {
            EXPECT_TRUE(it == entries.end()) << "a fill beyond the radius";
            continue;
          }
          if (it == entries.end()) {
            ++missing;
            continue;
          }
          ++filled;
          const BinEntry& e = *it->second;
          ASSERT_EQ(e.count, std::min<size_t>(near.size(), options.fillSamples));
          for (uint32_t k = 0; k < e.count; ++k)
            EXPECT_DOUBLE_EQ((cb.st(cb.samples[cb.fillRefs[e.first + k]]) - centre).squaredNorm(),
                             near[k].first);
        }
      }
  }
  EXPECT_GT(filled, 500u);
  EXPECT_EQ(missing, 0u) << "every empty pair with a sample of its bin in reach is filled";
}

TEST(SampleStore, ReplacingAndRemovingASourceMatchesBuildingWithoutIt) {
  Cube cube;
  const auto a = randomSamples(cube.atlas, 1, 30000, 1);
  const auto b = randomSamples(cube.atlas, 2, 30000, 2, 10);  // only the first ten charts
  const auto b2 = randomSamples(cube.atlas, 2, 5000, 5, 4);
  SampleStore store(cube.atlas);
  ASSERT_TRUE(store.setSource(1, a));
  ASSERT_TRUE(store.setSource(2, b));
  EXPECT_TRUE(store.hasSource(2));
  ASSERT_TRUE(store.setSource(2, b2));  // replace
  std::vector<Sample> expected = a;
  expected.insert(expected.end(), b2.begin(), b2.end());
  EXPECT_EQ(contents(store), contents(cube.atlas, expected));

  // The result does not depend on the order the sources came in.
  SampleStore fresh(cube.atlas);
  ASSERT_TRUE(fresh.setSource(2, b2));
  ASSERT_TRUE(fresh.setSource(1, a));
  for (int c = 0; c < cube.atlas.chartCount(); ++c) {
    EXPECT_EQ(store.chart(c).gridSize, fresh.chart(c).gridSize);
    EXPECT_EQ(store.chart(c).entries.size(), fresh.chart(c).entries.size());
  }

  store.removeSource(2);
  EXPECT_FALSE(store.hasSource(2));
  EXPECT_EQ(contents(store), contents(cube.atlas, a));
  store.removeSource(1);
  EXPECT_EQ(store.sampleCount(), 0u);
  for (int c = 0; c < cube.atlas.chartCount(); ++c) EXPECT_EQ(store.chart(c).gridSize, 0);
}

// Replacing a source's samples in some charts gives the same store as setting all of them anew,
// and leaves its samples in the other charts alone.
TEST(SampleStore, ReplacingASourceInSomeChartsMatchesSettingItAnew) {
  Cube cube;
  const std::vector<Sample> a = randomSamples(cube.atlas, 1, 4000, 11);
  const std::vector<Sample> b = randomSamples(cube.atlas, 2, 3000, 12);
  SampleStore store(cube.atlas);
  ASSERT_TRUE(store.setSource(1, a));
  ASSERT_TRUE(store.setSource(2, b));
  // Source 2 changes in charts 3 and 5 (and newly gains chart 7's samples of another set).
  const std::vector<int> charts = {3, 5, 7};
  std::vector<Sample> replacement, changed;
  for (const Sample& s : randomSamples(cube.atlas, 2, 3000, 13))
    if (s.chart == 3 || s.chart == 5 || s.chart == 7) replacement.push_back(s);
  for (const Sample& s : b)
    if (s.chart != 3 && s.chart != 5 && s.chart != 7) changed.push_back(s);
  changed.insert(changed.end(), replacement.begin(), replacement.end());
  ASSERT_FALSE(replacement.empty());
  store.setSourceInCharts(2, charts, replacement);

  SampleStore anew(cube.atlas);
  ASSERT_TRUE(anew.setSource(1, a));
  ASSERT_TRUE(anew.setSource(2, changed));
  EXPECT_EQ(contents(store), contents(anew));
  for (int c = 0; c < cube.atlas.chartCount(); ++c)
    EXPECT_EQ(store.chart(c).contentHash, anew.chart(c).contentHash) << "chart " << c;
  // Its charts are still known: removing the source removes every sample of it.
  store.removeSource(2);
  SampleStore onlyA(cube.atlas);
  ASSERT_TRUE(onlyA.setSource(1, a));
  EXPECT_EQ(contents(store), contents(onlyA));
}

TEST(SampleStore, ACancelledRebuildLeavesTheStoreAsItWas) {
  Cube cube;
  SampleStore store(cube.atlas);
  const auto a = randomSamples(cube.atlas, 1, 20000, 1);
  ASSERT_TRUE(store.setSource(1, a));
  EXPECT_FALSE(
      store.setSource(1, randomSamples(cube.atlas, 1, 100, 9), [](double) { return false; }));
  EXPECT_EQ(contents(store), contents(cube.atlas, a));
}

TEST(SampleStore, SourceWeightsDefaultToOne) {
  Cube cube;
  SampleStore store(cube.atlas);
  EXPECT_EQ(store.sourceWeight(7), 1.0f);
  store.setSourceWeight(7, 0.25f);
  EXPECT_EQ(store.sourceWeight(7), 0.25f);
  EXPECT_EQ(store.sourceWeight(6), 1.0f);
}

TEST(SampleStore, IndexAddsLittleToTheSamples) {
  Cube cube;
  SampleStore store(cube.atlas);
  ASSERT_TRUE(store.setSource(1, randomSamples(cube.atlas, 1, 200000, 4)));
  const StoreStatistics stats = store.statistics();
  // 24 bytes of sample; the grid, the entries and the fill references share the other eight.
  EXPECT_LE(stats.bytesPerSample(), 32.0);
  EXPECT_GE(stats.bytesPerSample(), 24.0);
}

}  // namespace
}  // namespace aspect::samples
