#include "aspect/samples/coverage.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace aspect::samples {

CoverageMap::CoverageMap(const SampleStore& store) : charts_(store.atlas().chartCount()) {
  tbb::parallel_for(0, int(charts_.size()), [&](int c) {
    const ChartBins& bins = store.chart(c);
    Chart& chart = charts_[size_t(c)];
    chart.gridSize = bins.gridSize;
    chart.lo = bins.lo;
    chart.cellSize = bins.cellSize;
    chart.cells.resize(size_t(bins.gridSize) * bins.gridSize);
    for (int y = 0; y < bins.gridSize; ++y)
      for (int x = 0; x < bins.gridSize; ++x) {
        std::vector<SourceId>& sources = chart.cells[size_t(y) * bins.gridSize + x];
        for (const BinEntry& e : bins.cell(x, y)) {
          if (e.filled) continue;  // propagated from elsewhere: not seen here
          for (uint32_t i = 0; i < e.count; ++i) {
            const SourceId s = bins.samples[e.first + i].source;
            if (store.sourceWeight(s) > 0.0f) sources.push_back(s);
          }
        }
        std::sort(sources.begin(), sources.end());
        sources.erase(std::unique(sources.begin(), sources.end()), sources.end());
      }
  });
}

int CoverageMap::viewsSeeing(int chartIndex, const Vec2& st) const {
  const Chart& chart = charts_[size_t(chartIndex)];
  if (chart.gridSize == 0) return 0;
  // Outside the samples' box (and its ring of neighbours) nothing was seen.
  const Vec2 cell = (st - chart.lo).cwiseQuotient(chart.cellSize);
  if ((cell.array() < -1.0).any() || (cell.array() > chart.gridSize + 1.0).any()) return 0;
  const int n = chart.gridSize;
  const int cx = std::clamp(int(std::floor(cell.x())), 0, n - 1);
  const int cy = std::clamp(int(std::floor(cell.y())), 0, n - 1);
  // A handful of views at most: a small sorted union.
  SourceId seen[64];
  int count = 0;
  for (int y = std::max(0, cy - 1); y <= std::min(n - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(n - 1, cx + 1); ++x)
      for (SourceId s : chart.cells[size_t(y) * n + x]) {
        if (std::find(seen, seen + count, s) != seen + count) continue;
        if (count == 64) return count;  // "64 or more" is all a heat map needs
        seen[count++] = s;
      }
  return count;
}

std::vector<DirectionState> directionStates(const SampleStore& store) {
  std::vector<DirectionState> states(size_t(store.bins().count()), DirectionState::Empty);
  for (int c = 0; c < store.atlas().chartCount(); ++c) {
    const ChartBins& bins = store.chart(c);
    for (const BinEntry& e : bins.entries) {
      DirectionState& state = states[e.bin];
      if (state == DirectionState::Seen) continue;
      if (e.filled) {
        state = DirectionState::Filled;
        continue;
      }
      for (uint32_t i = 0; i < e.count && state != DirectionState::Seen; ++i)
        if (store.sourceWeight(bins.samples[e.first + i].source) > 0.0f)
          state = DirectionState::Seen;
    }
  }
  return states;
}

std::vector<Vec3> sourceSites(const SampleStore& store, SourceId source, size_t maxSites) {
  const manifold::Atlas& atlas = store.atlas();
  std::vector<int> charts;
  size_t total = 0;
  for (int c = 0; c < atlas.chartCount(); ++c) {
    if (atlas.kind(c) != manifold::ChartKind::Face) continue;
    const ChartBins& bins = store.chart(c);
    if (!std::binary_search(bins.sources.begin(), bins.sources.end(), source)) continue;
    charts.push_back(c);
    for (const BinnedSample& s : bins.samples) total += s.source == source;
  }
  if (total == 0 || maxSites == 0) return {};
  // Every stride-th sample in the store's order (cell by cell), so the thinning is even.
  const size_t stride = (total + maxSites - 1) / maxSites;
  std::vector<Vec3> sites;
  sites.reserve(total / stride + 1);
  size_t index = 0;
  for (int c : charts)
    for (const BinnedSample& s : store.chart(c).samples) {
      if (s.source != source) continue;
      if (index++ % stride != 0) continue;
      if (auto e = atlas.embed(c, store.chart(c).st(s))) sites.push_back(e->position);
    }
  return sites;
}

}  // namespace aspect::samples
