#include "aspect/reconstruct/reconstructor.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <memory>
#include <mutex>

#include "lwr_rules.h"

namespace aspect::reconstruct::detail {

// The tables behind Reconstructor's first half of a query (lwr_rules.h): the same PointBins as
// the reference's plain scan, found with less work.
//
// Per cell, the bins of its nine-cell window, merged once: which of the nine cells hold the bin
// directly (a bit mask, and the sample range in each), its filled references that point outside
// the window (deduplicated), and its densities at the cell's four corners. A query finds each
// bin's k nearest samples by visiting the nine cells nearest first and stopping once a cell
// cannot hold anything nearer than the k-th found; with no hidden source it reads the densities
// instead of summing them.
struct WindowBin {
  uint16_t bin;
  uint16_t cellMask;            // bit 3 (dy + 1) + (dx + 1) for the cell at offset (dx, dy)
  uint32_t runBegin;            // into ChartTable::runs, one per bit of cellMask, in bit order
  uint32_t fillBegin, fillEnd;  // into ChartTable::fill
  float corner[4];              // cornerDensity, all sources visible (see interpolateDensity)
};
static_assert(sizeof(WindowBin) == 32);

// One cell's samples of one bin: [first, end) of ChartBins::samples, which the table holds
// reordered by the cell's quadrant (lower left, lower right, upper left, upper right); quadrant
// q is [split[q], split[q + 1]) with split[0] = first and split[4] = end.
struct Run {
  uint32_t split[5];
};

struct ChartTable {
  // What the table was built from; a re-binned chart has new arrays (see chartTable).
  const samples::BinnedSample* samplesData = nullptr;
  size_t sampleCount = 0, entryCount = 0, fillCount = 0;
  std::vector<uint32_t> cellStart;  // N * N + 1 offsets into windowBins
  std::vector<WindowBin> windowBins;
  std::vector<Run> runs;
  std::vector<uint32_t> fill;  // indices into ChartBins::samples
  // Per slot of ChartBins::samples, the runs reordered by quadrant: the sample there, its index
  // and what the gather reads of it, in 16 bytes (a cache line holds 4, against 2.7 of
  // BinnedSample).
  struct Slot {
    uint16_t s, t;
    uint32_t sample;
    uint32_t direction;
    samples::SourceId source;
  };
  static_assert(sizeof(Slot) == 16);
  std::vector<Slot> slots;
  std::vector<samples::SourceId> sources;  // the distinct sources of the chart

  bool builtFrom(const samples::ChartBins& cb) const {
    return samplesData == cb.samples.data() && sampleCount == cb.samples.size() &&
           entryCount == cb.entries.size() && fillCount == cb.fillRefs.size();
  }
};

struct ChartTables {
  explicit ChartTables(int charts) : slots(size_t(charts)) {}
  std::vector<std::atomic<const ChartTable*>> slots;
  std::mutex mutex;
  std::vector<std::unique_ptr<ChartTable>> owned;  // replaced tables stay until the end
};

}  // namespace aspect::reconstruct::detail

namespace aspect::reconstruct {
namespace {

using detail::ChartTable;
using detail::Near;
using detail::WindowBin;

std::unique_ptr<ChartTable> buildChartTable(const samples::SampleStore& store,
                                            const samples::ChartBins& cb) {
  auto table = std::make_unique<ChartTable>();
  table->samplesData = cb.samples.data();
  table->sampleCount = cb.samples.size();
  table->entryCount = cb.entries.size();
  table->fillCount = cb.fillRefs.size();
  for (const samples::BinnedSample& bs : cb.samples) table->sources.push_back(bs.source);
  // Each direct entry's samples by quadrant of its cell (then by index).
  table->slots.resize(cb.samples.size());
  const double stepsPerCell = 65535.0 / std::max(1, cb.gridSize);
  auto quadrantOf = [&](const samples::BinnedSample& bs, int x, int y) {
    return int(bs.s >= (x + 0.5) * stepsPerCell) + 2 * int(bs.t >= (y + 0.5) * stepsPerCell);
  };
  std::vector<std::array<uint32_t, 4>> entrySplit(cb.entries.size());
  for (int y = 0; y < cb.gridSize; ++y)
    for (int x = 0; x < cb.gridSize; ++x) {
      const uint32_t e0 = cb.cellStart[size_t(y) * cb.gridSize + x];
      for (uint32_t e = e0; e < cb.cellStart[size_t(y) * cb.gridSize + x + 1]; ++e) {
        const samples::BinEntry& entry = cb.entries[e];
        if (entry.filled) continue;
        std::array<uint32_t, 4> count{};
        for (uint32_t i = entry.first; i < entry.first + entry.count; ++i)
          ++count[size_t(quadrantOf(cb.samples[i], x, y))];
        std::array<uint32_t, 4> at{};
        at[0] = entry.first;
        for (int q = 1; q < 4; ++q) at[size_t(q)] = at[size_t(q - 1)] + count[size_t(q - 1)];
        entrySplit[e] = at;
        for (uint32_t i = entry.first; i < entry.first + entry.count; ++i) {
          const uint32_t slot = at[size_t(quadrantOf(cb.samples[i], x, y))]++;
          const samples::BinnedSample& bs = cb.samples[i];
          table->slots[slot] = {bs.s, bs.t, i, bs.direction, bs.source};
        }
      }
    }
  std::sort(table->sources.begin(), table->sources.end());
  table->sources.erase(std::unique(table->sources.begin(), table->sources.end()),
                       table->sources.end());
  const int n = cb.gridSize;
  table->cellStart.assign(size_t(n) * n + 1, 0);
  struct Ref {
    uint16_t bin;
    int slot;
    const samples::BinEntry* entry;
  };
  std::vector<Ref> window;
  std::vector<uint32_t> fill;
  for (int cy = 0; cy < n; ++cy)
    for (int cx = 0; cx < n; ++cx) {
      window.clear();
      for (int y = std::max(0, cy - 1); y <= std::min(n - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(n - 1, cx + 1); ++x)
          for (const samples::BinEntry& e : cb.cell(x, y))
            window.push_back({e.bin, 3 * (y - cy + 1) + (x - cx + 1), &e});
      std::stable_sort(window.begin(), window.end(),
                       [](const Ref& a, const Ref& b) { return a.bin < b.bin; });
      for (size_t i = 0; i < window.size();) {
        WindowBin wb{};
        wb.bin = window[i].bin;
        wb.runBegin = uint32_t(table->runs.size());
        fill.clear();
        // One cell holds a bin in one entry, directly or filled; in slot order.
        std::array<const samples::BinEntry*, 9> direct{};
        size_t j = i;
        for (; j < window.size() && window[j].bin == wb.bin; ++j) {
          const samples::BinEntry& e = *window[j].entry;
          if (!e.filled) {
            direct[size_t(window[j].slot)] = &e;
            continue;
          }
          for (uint32_t r = e.first; r < e.first + e.count; ++r) {
            const uint32_t index = cb.fillRefs[r];
            const Vec2 p = cb.st(cb.samples[index]);
            if (std::abs(cb.cellX(p.x()) - cx) > 1 || std::abs(cb.cellY(p.y()) - cy) > 1)
              fill.push_back(index);
          }
        }
        for (int slot = 0; slot < 9; ++slot)
          if (const samples::BinEntry* e = direct[size_t(slot)]) {
            wb.cellMask |= uint16_t(1u << slot);
            const std::array<uint32_t, 4>& split = entrySplit[size_t(e - cb.entries.data())];
            table->runs.push_back({{split[0], split[1], split[2], split[3], e->first + e->count}});
          }
        std::sort(fill.begin(), fill.end());
        fill.erase(std::unique(fill.begin(), fill.end()), fill.end());
        wb.fillBegin = uint32_t(table->fill.size());
        table->fill.insert(table->fill.end(), fill.begin(), fill.end());
        wb.fillEnd = uint32_t(table->fill.size());
        wb.corner[0] = detail::cornerDensity(store, cb, wb.bin, cx, cy, false);
        wb.corner[1] = detail::cornerDensity(store, cb, wb.bin, cx + 1, cy, false);
        wb.corner[2] = detail::cornerDensity(store, cb, wb.bin, cx, cy + 1, false);
        wb.corner[3] = detail::cornerDensity(store, cb, wb.bin, cx + 1, cy + 1, false);
        table->windowBins.push_back(wb);
        i = j;
      }
      table->cellStart[size_t(cy) * n + cx + 1] = uint32_t(table->windowBins.size());
    }
  return table;
}

// Per-thread scratch of the fast gather.
struct GatherScratch {
  detail::PointBins point;
  std::vector<char> hidden;  // per source, while a query runs
};

GatherScratch& gatherScratch() {
  thread_local GatherScratch s;
  return s;
}

// The fast first half of a query: the PointBins gatherPlainly (reference_reconstructor.cpp)
// builds, from the chart's table.
void gatherFast(const samples::SampleStore& store, const ChartTable& table, int chart,
                const Vec2& st, int k, GatherScratch& g) {
  detail::PointBins& out = g.point;
  const samples::ChartBins& cb = store.chart(chart);
  out.clear(k, store, cb, st);
  if (cb.gridSize == 0) return;
  const int n = cb.gridSize;
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  const uint32_t wbBegin = table.cellStart[size_t(cy) * n + cx];
  const uint32_t wbEnd = table.cellStart[size_t(cy) * n + cx + 1];
  if (wbBegin == wbEnd) return;
  const detail::DomainMetric& metric = out.metric;

  // Hidden sources, looked up once per query rather than per sample.
  bool hiding = false;
  if (store.anyHiddenSource())
    for (samples::SourceId src : table.sources) {
      if (g.hidden.size() <= src) g.hidden.resize(size_t(src) + 1, 0);
      g.hidden[src] = store.sourceWeight(src) <= 0.0f;
      hiding = hiding || g.hidden[src];
    }

  // The nine cells and their quadrants nearest first, with lower bounds of their samples'
  // squared distances (a cell x holds the steps floor(x 65535 / N) .. ceil((x + 1) 65535 / N),
  // give or take rounding: a step of margin); and a bound for the samples outside the window
  // (the filled references).
  const double stepsPerCell = 65535.0 / n;
  auto gap = [](float lo, float hi, float q) { return std::max({0.0f, lo - q, q - hi}); };
  std::array<float, 9> bound;
  std::array<std::array<float, 4>, 9> quadrantBound;
  std::array<std::array<uint8_t, 4>, 9> quadrantOrder;
  std::array<int, 9> slots;
  int slotCount = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= n || y >= n) continue;
      const int slot = 3 * (dy + 1) + (dx + 1);
      const double s0 = x * stepsPerCell, t0 = y * stepsPerCell;
      const float u[2] = {
          gap(float(s0 - 1.0), float(s0 + 0.5 * stepsPerCell + 1.0), metric.qs),
          gap(float(s0 + 0.5 * stepsPerCell - 1.0), float(s0 + stepsPerCell + 1.0), metric.qs)};
      const float v[2] = {
          gap(float(t0 - 1.0), float(t0 + 0.5 * stepsPerCell + 1.0), metric.qt) * metric.aspect,
          gap(float(t0 + 0.5 * stepsPerCell - 1.0), float(t0 + stepsPerCell + 1.0), metric.qt) *
              metric.aspect};
      std::array<float, 4>& qb = quadrantBound[size_t(slot)];
      std::array<uint8_t, 4>& qo = quadrantOrder[size_t(slot)];
      for (int q = 0; q < 4; ++q) {
        const float b = u[q & 1] * u[q & 1] + v[q >> 1] * v[q >> 1];
        qb[size_t(q)] = b;
        int at = q;
        for (; at > 0 && b < qb[qo[size_t(at - 1)]]; --at) qo[size_t(at)] = qo[size_t(at - 1)];
        qo[size_t(at)] = uint8_t(q);
      }
      const float b = qb[qo[0]];
      bound[size_t(slot)] = b;
      int at = slotCount++;
      for (; at > 0 && b < bound[size_t(slots[size_t(at - 1)])]; --at)
        slots[size_t(at)] = slots[size_t(at - 1)];
      slots[size_t(at)] = slot;
    }
  float outside = 0.0f;
  {
    const float loS = float(std::max(0, cx - 1) * stepsPerCell + 1.0);
    const float hiS = float((std::min(n - 1, cx + 1) + 1) * stepsPerCell - 1.0);
    const float loT = float(std::max(0, cy - 1) * stepsPerCell + 1.0);
    const float hiT = float((std::min(n - 1, cy + 1) + 1) * stepsPerCell - 1.0);
    const float u = std::min(metric.qs - loS, hiS - metric.qs);
    const float v = std::min(metric.qt - loT, hiT - metric.qt) * metric.aspect;
    const float d = std::min(u, v);
    outside = d > 0.0f ? d * d : 0.0f;
  }
  const Vec2 fraction = detail::cellFraction(cb, st);
  const ChartTable::Slot* slotAt = table.slots.data();

  const size_t kk = size_t(k);
  out.nears.resize(size_t(wbEnd - wbBegin) * kk);
  size_t used = 0;
  for (uint32_t w = wbBegin; w < wbEnd; ++w) {
    const WindowBin& wb = table.windowBins[w];
    Near* best = out.nears.data() + used;
    size_t have = 0;
    float kth = std::numeric_limits<float>::infinity();
    // The nearest's direction and source, kept as it is found (the slot has them at hand).
    uint32_t repDirection = 0;
    samples::SourceId repSource = 0;
    auto insert = [&](float d2, uint32_t index, uint32_t direction, samples::SourceId source) {
      const Near c{d2, index};
      if (have == kk && !(c < best[kk - 1])) return;
      if (hiding && g.hidden[source]) return;
      size_t at = have < kk ? have++ : kk - 1;
      for (; at > 0 && c < best[at - 1]; --at) best[at] = best[at - 1];
      best[at] = c;
      if (at == 0) {
        repDirection = direction;
        repSource = source;
      }
      if (have == kk) kth = best[kk - 1].d2;
    };
    for (int i = 0; i < slotCount; ++i) {
      const int slot = slots[size_t(i)];
      if (bound[size_t(slot)] > kth) break;
      const uint32_t bit = 1u << slot;
      if (!(wb.cellMask & bit)) continue;
      const detail::Run& run =
          table.runs[wb.runBegin + uint32_t(std::popcount(uint32_t(wb.cellMask) & (bit - 1)))];
      // The cell's quadrants nearest first: the nearest samples come early, so later ones are
      // mostly passed over at a glance.
      for (int j = 0; j < 4; ++j) {
        const int q = quadrantOrder[size_t(slot)][size_t(j)];
        if (quadrantBound[size_t(slot)][size_t(q)] > kth) break;
        for (uint32_t at = run.split[q]; at < run.split[q + 1]; ++at) {
          const ChartTable::Slot& sample = slotAt[at];
          const float d2 = metric.d2(sample.s, sample.t);
          if (d2 <= kth) insert(d2, sample.sample, sample.direction, sample.source);
        }
      }
    }
    if (wb.fillBegin < wb.fillEnd && outside <= kth)
      for (uint32_t r = wb.fillBegin; r < wb.fillEnd; ++r) {
        const uint32_t index = table.fill[r];
        const samples::BinnedSample& bs = cb.samples[index];
        const float d2 = metric.d2(bs.s, bs.t);
        if (d2 <= kth) insert(d2, index, bs.direction, bs.source);
      }
    if (have == 0) continue;  // only hidden sources
    detail::BinRecord record;
    record.bin = wb.bin;
    record.repSource = repSource;
    record.repDirection = directions::decodeOctahedral(repDirection);
    if (!hiding) {
      record.density = detail::interpolateDensity(fraction, wb.corner);
    } else {
      const float corner[4] = {detail::cornerDensity(store, cb, wb.bin, cx, cy, true),
                               detail::cornerDensity(store, cb, wb.bin, cx + 1, cy, true),
                               detail::cornerDensity(store, cb, wb.bin, cx, cy + 1, true),
                               detail::cornerDensity(store, cb, wb.bin, cx + 1, cy + 1, true)};
      record.density = detail::interpolateDensity(fraction, corner);
    }
    record.nearBegin = uint32_t(used);
    record.nearEnd = uint32_t(used + have);
    used += have;
    out.bins.push_back(record);
  }
  out.nears.resize(used);
}

// One chart's answers toward every direction. `atSurfacePoint`: st came from Atlas::chartsAt (so
// it is in the domain), and `normal` is the surface's there when known.
void inChart(const samples::SampleStore& store, const ChartTable& table, int chart, const Vec2& st,
             bool atSurfacePoint, const Vec3* normal, std::span<const Vec3> outgoing,
             std::span<std::optional<Vec3>> out, const ReconstructOptions& options,
             std::vector<GatheredSample>* gathered = nullptr) {
  for (auto& o : out) o.reset();
  if (!atSurfacePoint && !detail::inDomain(store.atlas(), chart, st)) return;
  std::optional<manifold::Frame> frame;
  if (detail::needsFrame(options, gathered != nullptr)) {
    frame = detail::chartFrame(store.atlas(), chart, st, normal);
    if (!frame) return;
  }
  GatherScratch& g = gatherScratch();
  gatherFast(store, table, chart, st, std::max(1, options.samplesPerDirection), g);
  const samples::ChartBins& cb = store.chart(chart);
  for (size_t i = 0; i < outgoing.size(); ++i)
    out[i] = detail::answer(store, cb, g.point, frame ? &*frame : nullptr, st, outgoing[i], options,
                            gathered);
}

}  // namespace

Reconstructor::Reconstructor(const samples::SampleStore& store)
    : store_(&store), tables_(std::make_shared<detail::ChartTables>(store.atlas().chartCount())) {}

const detail::ChartTable& Reconstructor::chartTable(int chart) const {
  const samples::ChartBins& cb = store_->chart(chart);
  std::atomic<const ChartTable*>& slot = tables_->slots[size_t(chart)];
  const ChartTable* table = slot.load(std::memory_order_acquire);
  if (table && table->builtFrom(cb)) return *table;
  std::lock_guard lock(tables_->mutex);
  table = slot.load(std::memory_order_relaxed);
  if (table && table->builtFrom(cb)) return *table;
  tables_->owned.push_back(buildChartTable(*store_, cb));
  slot.store(tables_->owned.back().get(), std::memory_order_release);
  return *tables_->owned.back();
}

void Reconstructor::radianceInChart(int chart, const Vec2& st, std::span<const Vec3> outgoing,
                                    std::span<std::optional<Vec3>> out,
                                    const ReconstructOptions& options) const {
  inChart(*store_, chartTable(chart), chart, st, false, nullptr, outgoing, out, options);
}

std::optional<Vec3> Reconstructor::radianceInChart(int chart, const Vec2& st, const Vec3& outgoing,
                                                   const ReconstructOptions& options) const {
  std::optional<Vec3> out;
  radianceInChart(chart, st, {&outgoing, 1}, {&out, 1}, options);
  return out;
}

void Reconstructor::radiance(const subd::PtexCoord& p, std::span<const Vec3> outgoing,
                             std::span<std::optional<Vec3>> out,
                             const ReconstructOptions& options) const {
  detail::blendCharts(
      store_->atlas(), p, outgoing, out, detail::needsFrame(options, false),
      [&](int chart, const Vec2& st, const Vec3* normal, std::span<std::optional<Vec3>> one) {
        inChart(*store_, chartTable(chart), chart, st, true, normal, outgoing, one, options);
      });
}

std::optional<Vec3> Reconstructor::radiance(const subd::PtexCoord& p, const Vec3& outgoing,
                                            const ReconstructOptions& options) const {
  std::optional<Vec3> out;
  radiance(p, {&outgoing, 1}, {&out, 1}, options);
  return out;
}

std::vector<GatheredSample> Reconstructor::gather(int chart, const Vec2& st, const Vec3& outgoing,
                                                  const ReconstructOptions& options) const {
  std::vector<GatheredSample> out;
  std::optional<Vec3> colour;
  inChart(*store_, chartTable(chart), chart, st, false, nullptr, {&outgoing, 1}, {&colour, 1},
          options, &out);
  return out;
}

std::optional<Vec3> Reconstructor::nearestSample(int chart, const Vec2& st,
                                                 const Vec3& outgoing) const {
  const samples::ChartBins& cb = store_->chart(chart);
  if (cb.gridSize == 0) return std::nullopt;
  const int bin = store_->bins().nearest(outgoing);
  const int cx = cb.cellX(st.x()), cy = cb.cellY(st.y());
  for (const samples::BinEntry& e : cb.cell(cx, cy)) {
    if (e.bin != bin) continue;
    double best = std::numeric_limits<double>::infinity();
    const samples::BinnedSample* found = nullptr;
    cb.forEachSample(e, [&](uint32_t i) {
      const samples::BinnedSample& bs = cb.samples[i];
      if (store_->sourceWeight(bs.source) <= 0.0f) return;
      const double d2 = (cb.st(bs) - st).squaredNorm();
      if (d2 < best) {
        best = d2;
        found = &bs;
      }
    });
    if (found) return Vec3(found->rgb[0], found->rgb[1], found->rgb[2]);
  }
  return std::nullopt;
}

}  // namespace aspect::reconstruct
