#include "aspect/samples/sample_store.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <tuple>

#include "aspect/util/check.h"

namespace aspect::samples {
namespace {

// A grid over a chart's domain box: the cell of a domain point.
struct Grid {
  int n = 1;
  Vec2 lo = Vec2::Zero(), cellSize = Vec2::Ones();
  int cellX(double s) const {
    return std::clamp(int(std::floor((s - lo.x()) / cellSize.x())), 0, n - 1);
  }
  int cellY(double t) const {
    return std::clamp(int(std::floor((t - lo.y()) / cellSize.y())), 0, n - 1);
  }
  DomainQuantizer quantizer;
  int cell(const BinnedSample& s) const {
    const Vec2 st = quantizer.decode(s.s, s.t);
    return cellY(st.y()) * n + cellX(st.x());
  }
  Vec2 centre(int x, int y) const {
    return lo + Vec2((x + 0.5) * cellSize.x(), (y + 0.5) * cellSize.y());
  }
};

Grid makeGrid(const manifold::Atlas& atlas, int chart, int n) {
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  Grid g;
  g.n = n;
  g.lo = lo;
  g.cellSize = (hi - lo) / n;
  g.quantizer = {lo, hi - lo};
  return g;
}

// The number of cells the samples occupy on an n x n grid.
size_t occupiedCells(const Grid& grid, std::span<const BinnedSample> samples,
                     std::vector<char>& seen) {
  seen.assign(size_t(grid.n) * grid.n, 0);
  size_t count = 0;
  for (const BinnedSample& s : samples) {
    char& c = seen[grid.cell(s)];
    count += !c;
    c = 1;
  }
  return count;
}

// The largest grid whose occupied cells hold at least the target on average, found by bisection
// (the average falls as the grid gets finer, up to noise).
int chooseGridSize(const manifold::Atlas& atlas, int chart, std::span<const BinnedSample> samples,
                   const BinningOptions& options) {
  // The finest grid whose occupied cells hold samplesPerCellTarget samples on average and that
  // still has a quarter of its cells occupied. The second condition matters for samples that
  // come in clusters at a few points (uniform capture: every direction at each of m x m points):
  // their occupied cells never fall below the target, and the grid would otherwise go to the
  // maximum with nearly every cell empty, each then filled from afar.
  std::vector<char> seen;
  auto fineEnough = [&](int n) {
    const long occupied = occupiedCells(makeGrid(atlas, chart, n), samples, seen);
    return double(samples.size()) / double(occupied) >= options.samplesPerCellTarget &&
           4 * occupied >= long(n) * n;
  };
  int lo = 1, hi = std::max(1, options.maxGridSize);
  if (fineEnough(hi)) return hi;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (fineEnough(mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

}  // namespace

int ChartBins::cellX(double s) const {
  return std::clamp(int(std::floor((s - lo.x()) / cellSize.x())), 0, gridSize - 1);
}
int ChartBins::cellY(double t) const {
  return std::clamp(int(std::floor((t - lo.y()) / cellSize.y())), 0, gridSize - 1);
}
std::span<const BinEntry> ChartBins::cell(int x, int y) const {
  const int c = y * gridSize + x;
  return {entries.data() + cellStart[c], entries.data() + cellStart[c + 1]};
}
size_t ChartBins::memoryBytes() const {
  return samples.capacity() * sizeof(BinnedSample) + cellStart.capacity() * sizeof(uint32_t) +
         entries.capacity() * sizeof(BinEntry) + fillRefs.capacity() * sizeof(uint32_t) +
         sources.capacity() * sizeof(SourceId);
}

SampleStore::SampleStore(const manifold::Atlas& atlas, const BinningOptions& options)
    : atlas_(&atlas),
      options_(options),
      bins_(directions::IcosahedralBins::withTargetCount(options.directionBinTarget)),
      charts_(atlas.chartCount()) {}

namespace {

// A 64-bit hash of the samples' bytes, eight at a time (FNV-1a's multiply on words, finished by
// a splitmix64 step): BinnedSample has no padding, so equal samples hash equally.
uint64_t hashSamples(const std::vector<BinnedSample>& samples) {
  static_assert(sizeof(BinnedSample) % sizeof(uint64_t) == 0);
  uint64_t h = 0xcbf29ce484222325ull ^ samples.size();
  const size_t words = samples.size() * sizeof(BinnedSample) / sizeof(uint64_t);
  const auto* bytes = reinterpret_cast<const unsigned char*>(samples.data());
  for (size_t i = 0; i < words; ++i) {
    uint64_t w;
    std::memcpy(&w, bytes + i * sizeof w, sizeof w);
    h = (h ^ w) * 0x100000001b3ull;
    h ^= h >> 29;
  }
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

// Bins one chart's samples: sorts them by (cell, bin), builds the per-cell entries, then fills
// empty (cell, bin) pairs near samples of that bin (seed section 5.1).
ChartBins binChart(const manifold::Atlas& atlas, int chart, std::vector<BinnedSample> samples,
                   int binCount, const BinningOptions& options) {
  ChartBins out;
  if (samples.empty()) return out;
  const int n = chooseGridSize(atlas, chart, samples, options);
  const Grid grid = makeGrid(atlas, chart, n);
  out.gridSize = n;
  out.lo = grid.lo;
  out.cellSize = grid.cellSize;
  out.quantizer = grid.quantizer;

  // Sort by (cell, bin), then by the samples' own content, so the same samples make the same
  // store whatever order their sources came in: a bake updated chart by chart is then the bake
  // from scratch, bit for bit (samples equal in every field are interchangeable).
  std::vector<std::pair<uint64_t, uint32_t>> order(samples.size());
  for (uint32_t i = 0; i < samples.size(); ++i)
    order[i] = {uint64_t(grid.cell(samples[i])) * binCount + samples[i].bin, i};
  auto content = [](const BinnedSample& b) {
    return std::tuple(b.source, b.s, b.t, b.direction, std::bit_cast<uint32_t>(b.rgb[0]),
                      std::bit_cast<uint32_t>(b.rgb[1]), std::bit_cast<uint32_t>(b.rgb[2]));
  };
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return content(samples[a.second]) < content(samples[b.second]);
  });
  out.samples.resize(samples.size());
  for (size_t i = 0; i < order.size(); ++i) out.samples[i] = samples[order[i].second];
  out.contentHash = hashSamples(out.samples);
  for (const BinnedSample& b : out.samples) out.sources.push_back(b.source);
  std::sort(out.sources.begin(), out.sources.end());
  out.sources.erase(std::unique(out.sources.begin(), out.sources.end()), out.sources.end());

  // Direct entries, grouped per cell.
  const int cells = n * n;
  std::vector<std::vector<BinEntry>> perCell(cells);
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && order[j].first == order[i].first) ++j;
    const int cell = int(order[i].first / binCount);
    perCell[cell].push_back(
        BinEntry{uint16_t(order[i].first % binCount), 0, uint32_t(i), uint32_t(j - i)});
    i = j;
  }

  // Fill: for each bin, every cell within the fill radius of that bin's samples that has none
  // of its own references the bin's `fillSamples` samples closest to the cell's centre.
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  const double radius = options.fillRadius * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const int reachX = int(std::ceil(radius / grid.cellSize.x())) + 1;
  const int reachY = int(std::ceil(radius / grid.cellSize.y())) + 1;
  if (options.fillSamples > 0 && radius > 0 && n > 1) {
    // The cells each bin occupies, with the entry there.
    std::vector<std::vector<std::pair<int, BinEntry>>> binCells(binCount);
    for (int c = 0; c < cells; ++c)
      for (const BinEntry& e : perCell[c]) binCells[e.bin].push_back({c, e});
    std::vector<int> occupied(cells, -1);  // per cell: index into binCells[bin], or -1
    struct Nearest {
      double d2;
      uint32_t index;
    };
    std::vector<Nearest> best;
    const double minCell = std::min(grid.cellSize.x(), grid.cellSize.y());
    const int maxReach = std::max(reachX, reachY);
    std::vector<int> ringOf(cells), queue;
    queue.reserve(cells);
    for (int bin = 0; bin < binCount; ++bin) {
      const auto& list = binCells[bin];
      if (list.empty() || int(list.size()) == cells) continue;
      for (size_t k = 0; k < list.size(); ++k) occupied[list[k].first] = int(k);
      // Each cell's distance in rings (Chebyshev, in cells) to the nearest occupied one: a
      // breadth-first pass from the occupied cells.
      std::fill(ringOf.begin(), ringOf.end(), std::numeric_limits<int>::max());
      queue.clear();
      for (const auto& entry : list) {
        ringOf[entry.first] = 0;
        queue.push_back(entry.first);
      }
      for (size_t q = 0; q < queue.size(); ++q) {
        const int c = queue[q], cx = c % n, cy = c / n;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = cx + dx, yy = cy + dy;
            if (xx < 0 || yy < 0 || xx >= n || yy >= n) continue;
            int& r = ringOf[yy * n + xx];
            if (r > ringOf[c] + 1) {
              r = ringOf[c] + 1;
              queue.push_back(yy * n + xx);
            }
          }
      }
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          if (occupied[y * n + x] >= 0) continue;
          const Vec2 centre = grid.centre(x, y);
          const int first = ringOf[y * n + x];
          if (first > maxReach) continue;  // no sample of this bin within reach
          best.clear();
          // Rings of cells outward from this one, from the nearest occupied ring: once the
          // fillSamples-th closest found is nearer than anything a further ring can hold, the
          // rest cannot change the choice (the full window was up to 2 reach + 1 cells across,
          // which made fill dominate binning for uniform captures).
          const size_t wanted = size_t(options.fillSamples);
          auto visit = [&](int xx, int yy) {
            if (xx < 0 || yy < 0 || xx >= n || yy >= n) return;
            if (std::abs(xx - x) > reachX || std::abs(yy - y) > reachY) return;
            const int k = occupied[yy * n + xx];
            if (k < 0) return;
            const BinEntry& e = list[k].second;
            for (uint32_t i = e.first; i < e.first + e.count; ++i) {
              const BinnedSample& s = out.samples[i];
              const double d2 = (out.st(s) - centre).squaredNorm();
              if (d2 <= radius * radius) best.push_back({d2, i});
            }
          };
          for (int ring = first; ring <= maxReach; ++ring) {
            for (int d = -ring; d <= ring; ++d) {
              visit(x + d, y - ring);
              if (ring > 0) visit(x + d, y + ring);
            }
            for (int d = -ring + 1; d <= ring - 1; ++d) {
              visit(x - ring, y + d);
              visit(x + ring, y + d);
            }
            if (best.size() >= wanted) {
              std::nth_element(best.begin(), best.begin() + (wanted - 1), best.end(),
                               [](const Nearest& a, const Nearest& b) { return a.d2 < b.d2; });
              const double beyond = (ring + 0.5) * minCell;
              if (best[wanted - 1].d2 < beyond * beyond) break;
            }
          }
          if (best.empty()) continue;
          const size_t keep = std::min(best.size(), size_t(options.fillSamples));
          std::partial_sort(best.begin(), best.begin() + keep, best.end(),
                            [](const Nearest& a, const Nearest& b) {
                              return a.d2 < b.d2 || (a.d2 == b.d2 && a.index < b.index);
                            });
          perCell[y * n + x].push_back(
              BinEntry{uint16_t(bin), 1, uint32_t(out.fillRefs.size()), uint32_t(keep)});
          for (size_t i = 0; i < keep; ++i) out.fillRefs.push_back(best[i].index);
        }
      for (const auto& [c, e] : list) occupied[c] = -1;
    }
  }

  out.cellStart.resize(cells + 1);
  out.cellStart[0] = 0;
  for (int c = 0; c < cells; ++c) {
    std::sort(perCell[c].begin(), perCell[c].end(),
              [](const BinEntry& a, const BinEntry& b) { return a.bin < b.bin; });
    out.cellStart[c + 1] = out.cellStart[c] + uint32_t(perCell[c].size());
  }
  out.entries.reserve(out.cellStart[cells]);
  for (int c = 0; c < cells; ++c)
    out.entries.insert(out.entries.end(), perCell[c].begin(), perCell[c].end());
  out.fillRefs.shrink_to_fit();
  return out;
}

}  // namespace

bool SampleStore::setSource(SourceId source, std::span<const Sample> samples,
                            const ProgressCallback& progress) {
  return replace(source, samples, nullptr, progress);
}

void SampleStore::setSourceInCharts(SourceId source, std::span<const int> charts,
                                    std::span<const Sample> samples) {
  std::vector<int> within(charts.begin(), charts.end());
  std::sort(within.begin(), within.end());
  within.erase(std::unique(within.begin(), within.end()), within.end());
  for (const Sample& s : samples)
    ASPECT_CHECK_MSG(std::binary_search(within.begin(), within.end(), int(s.chart)),
                     "sample outside the charts being replaced");
  replace(source, samples, &within, {});
}

bool SampleStore::replace(SourceId source, std::span<const Sample> samples,
                          const std::vector<int>* within, const ProgressCallback& progress) {
  const int chartCount = atlas_->chartCount();
  // Bucket the new samples by chart (a counting sort), binning their directions on the way.
  std::vector<uint32_t> start(chartCount + 1, 0);
  for (const Sample& s : samples) {
    ASPECT_CHECK_MSG(s.source == source, "sample of another source");
    ASPECT_CHECK_MSG(s.chart < uint32_t(chartCount), "sample of a chart that does not exist");
    ++start[s.chart + 1];
  }
  for (int c = 0; c < chartCount; ++c) start[c + 1] += start[c];
  std::vector<BinnedSample> incoming(samples.size());
  {
    std::vector<uint32_t> cursor(start.begin(), start.end() - 1);
    std::vector<DomainQuantizer> boxes(chartCount);
    for (int c = 0; c < chartCount; ++c) {
      Vec2 lo, hi;
      atlas_->domainBounds(c, &lo, &hi);
      boxes[c] = {lo, hi - lo};
    }
    for (const Sample& s : samples) {
      const DomainQuantizer& q = boxes[s.chart];
      incoming[cursor[s.chart]++] = BinnedSample{
          q.encodeS(s.s), q.encodeT(s.t), s.direction, {s.rgb[0], s.rgb[1], s.rgb[2]}, source, 0};
    }
    tbb::parallel_for(size_t(0), incoming.size(), [&](size_t i) {
      incoming[i].bin =
          uint16_t(bins_.nearest(directions::decodeOctahedral(incoming[i].direction)));
    });
  }

  // The charts that lose or gain samples (all of them within `within`, if given).
  std::vector<int> touched;
  if (within) {
    touched = *within;
  } else if (source < sourceCharts_.size()) {
    touched = sourceCharts_[source];
  }
  std::vector<int> gained;
  for (int c = 0; c < chartCount; ++c)
    if (start[c + 1] > start[c]) gained.push_back(c);
  touched.insert(touched.end(), gained.begin(), gained.end());
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  // Only some charts replaced: the source keeps its charts outside them.
  if (within && source < sourceCharts_.size())
    for (int c : sourceCharts_[source])
      if (!std::binary_search(within->begin(), within->end(), c)) gained.push_back(c);
  std::sort(gained.begin(), gained.end());

  // Re-bin into new chart records first, so a cancelled rebuild leaves the store as it was.
  std::vector<ChartBins> rebuilt(touched.size());
  std::atomic<bool> cancelled{false};
  std::mutex progressMutex;
  size_t done = 0;
  tbb::parallel_for(size_t(0), touched.size(), [&](size_t k) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    const int c = touched[k];
    std::vector<BinnedSample> all;
    const ChartBins& old = charts_[c];
    all.reserve(old.samples.size() + (start[c + 1] - start[c]));
    for (const BinnedSample& s : old.samples)
      if (s.source != source) all.push_back(s);
    all.insert(all.end(), incoming.begin() + start[c], incoming.begin() + start[c + 1]);
    rebuilt[k] = binChart(*atlas_, c, std::move(all), bins_.count(), options_);
    if (progress) {
      std::lock_guard lock(progressMutex);
      ++done;
      if (!cancelled && !progress(double(done) / touched.size())) cancelled = true;
    }
  });
  if (cancelled) return false;

  for (size_t k = 0; k < touched.size(); ++k) charts_[touched[k]] = std::move(rebuilt[k]);
  if (source >= sourceCharts_.size()) sourceCharts_.resize(size_t(source) + 1);
  sourceCharts_[source] = std::move(gained);
  return true;
}

void SampleStore::removeSource(SourceId source) {
  setSource(source, {});
}

bool SampleStore::hasSource(SourceId source) const {
  return source < sourceCharts_.size() && !sourceCharts_[source].empty();
}

void SampleStore::setSourceWeight(SourceId source, float weight) {
  ASPECT_CHECK_MSG(std::isfinite(weight) && weight >= 0.0f, "source weights are finite and >= 0");
  if (source >= sourceWeights_.size()) sourceWeights_.resize(size_t(source) + 1, 1.0f);
  sourceWeights_[source] = weight;
  hiddenSources_ = int(std::count(sourceWeights_.begin(), sourceWeights_.end(), 0.0f));
}

float SampleStore::sourceWeight(SourceId source) const {
  return source < sourceWeights_.size() ? sourceWeights_[source] : 1.0f;
}

size_t SampleStore::sampleCount() const {
  size_t n = 0;
  for (const ChartBins& c : charts_) n += c.samples.size();
  return n;
}

StoreStatistics SampleStore::statistics() const {
  StoreStatistics stats;
  for (const ChartBins& c : charts_) {
    stats.samples += c.samples.size();
    for (const BinEntry& e : c.entries) (e.filled ? stats.filledPairs : stats.directPairs)++;
    stats.memoryBytes += c.memoryBytes();
  }
  stats.memoryBytes +=
      charts_.capacity() * sizeof(ChartBins) + sourceWeights_.capacity() * sizeof(float);
  for (const auto& v : sourceCharts_) stats.memoryBytes += v.capacity() * sizeof(int);
  return stats;
}

}  // namespace aspect::samples
