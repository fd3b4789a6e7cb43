#pragma once
// The binned samples of seed section 5.1. Each chart's domain box is cut into an N x N grid of
// cells; inside a cell, samples are grouped by icosahedral direction bin. Empty (cell, bin) pairs
// near samples of that bin are filled with references to the one or two samples of the bin
// closest on the domain, within a fifth of the domain, so a query finds samples pointing the
// right way even where the surface point itself was not seen from there.
//
// Samples are kept once, sorted by (chart, cell, bin) and then by content, with their source, so
// a source can be replaced or removed by rebuilding only the charts it touches, and the same
// samples make the same store in whatever order they were added.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "aspect/directions/icosahedral_bins.h"
#include "aspect/manifold/atlas.h"
#include "aspect/samples/sample.h"
#include "aspect/util/progress.h"

namespace aspect::samples {

struct BinningOptions {
  int directionBinTarget = 800;   // icosahedral bins (seed: 800 to 1000): f = 9, 812 bins
  int samplesPerCellTarget = 64;  // grid size aims at this many samples per occupied cell
  int maxGridSize = 64;           // cells along each axis of a chart's domain box
  double fillRadius = 0.2;        // fill reaches this fraction of the domain box's larger side
  int fillSamples = 2;            // samples referenced by each filled (cell, bin) pair
};

// A sample as binned: the chart is implied by its place, the bin is cached, and (s, t) is
// quantised to 16 bits across the chart's domain box (a step of 3e-5 of a chart, far below a
// pixel's footprint). 24 bytes.
struct BinnedSample {
  uint16_t s, t;       // ChartBins::st() decodes them
  uint32_t direction;  // octahedral, world, outgoing
  float rgb[3];
  SourceId source;
  uint16_t bin;
};
static_assert(sizeof(BinnedSample) == 24);

// (s, t) in a domain box to 16 bits per coordinate and back.
struct DomainQuantizer {
  Vec2 lo = Vec2::Zero(), size = Vec2::Ones();
  static uint16_t encodeOne(double x, double lo, double size) {
    const double q = std::round((x - lo) / size * 65535.0);
    return uint16_t(std::clamp(q, 0.0, 65535.0));
  }
  uint16_t encodeS(double s) const { return encodeOne(s, lo.x(), size.x()); }
  uint16_t encodeT(double t) const { return encodeOne(t, lo.y(), size.y()); }
  Vec2 decode(uint16_t s, uint16_t t) const {
    return lo + Vec2(s * (size.x() / 65535.0), t * (size.y() / 65535.0));
  }
};

// One (cell, bin) pair: `count` samples from `first` (in ChartBins::samples, or, for a filled
// pair, in ChartBins::fillRefs, which index ChartBins::samples).
struct BinEntry {
  uint16_t bin;
  uint16_t filled;  // 1 when the pair was filled by propagation
  uint32_t first;
  uint32_t count;
};

struct ChartBins {
  int gridSize = 0;                   // N; 0 when the chart has no samples
  Vec2 lo = Vec2::Zero();             // the domain box
  Vec2 cellSize = Vec2::Ones();       // the box's size / N
  DomainQuantizer quantizer;          // the domain box, for BinnedSample::s and t
  std::vector<BinnedSample> samples;  // sorted by (cell, bin)
  std::vector<uint32_t> cellStart;    // N * N + 1 offsets into entries
  std::vector<BinEntry> entries;      // per cell, sorted by bin
  std::vector<uint32_t> fillRefs;
  // Of `samples`, which decide everything above: a hash of their bytes, and their sources
  // (ascending). An image representation's chart is baked again only when these change.
  uint64_t contentHash = 0;
  std::vector<SourceId> sources;

  // The cell containing st (clamped into the grid).
  int cellX(double s) const;
  int cellY(double t) const;
  std::span<const BinEntry> cell(int x, int y) const;
  Vec2 st(const BinnedSample& s) const { return quantizer.decode(s.s, s.t); }
  // The samples of one entry (direct or filled), as indices into `samples`.
  template <class F>
  void forEachSample(const BinEntry& e, F&& f) const {
    for (uint32_t i = 0; i < e.count; ++i) f(e.filled ? fillRefs[e.first + i] : e.first + i);
  }
  size_t memoryBytes() const;
};

struct StoreStatistics {
  size_t samples = 0;
  size_t filledPairs = 0, directPairs = 0;
  size_t memoryBytes = 0;  // samples, grids, entries and fill references
  double bytesPerSample() const { return samples ? double(memoryBytes) / samples : 0.0; }
};

class SampleStore {
 public:
  // The atlas must outlive the store.
  explicit SampleStore(const manifold::Atlas& atlas, const BinningOptions& options = {});

  const manifold::Atlas& atlas() const { return *atlas_; }
  const directions::IcosahedralBins& bins() const { return bins_; }
  const BinningOptions& options() const { return options_; }

  // Replaces every sample of `source` with `samples` (whose source fields must equal it and whose
  // charts must exist: checked). Only the charts that lose or gain samples are re-binned, in
  // parallel. Returns false if cancelled (the store is then unchanged).
  bool setSource(SourceId source, std::span<const Sample> samples,
                 const ProgressCallback& progress = {});
  // Replaces the source's samples in `charts` only with `samples` (each in one of them: checked);
  // its samples in other charts stay. For a source changing in a small region (a brush stroke as
  // it goes), far cheaper than setSource, and the same store as setSource with all of them.
  void setSourceInCharts(SourceId source, std::span<const int> charts,
                         std::span<const Sample> samples);
  void removeSource(SourceId source);
  bool hasSource(SourceId source) const;
  // A source's weight in reconstruction (1 by default; 0 hides it without re-binning).
  void setSourceWeight(SourceId source, float weight);
  float sourceWeight(SourceId source) const;
  // Whether any source has weight 0 (a reconstructor checks it once per query, not per sample).
  bool anyHiddenSource() const { return hiddenSources_ > 0; }

  const ChartBins& chart(int chart) const { return charts_[chart]; }
  size_t sampleCount() const;
  StoreStatistics statistics() const;

 private:
  bool replace(SourceId source, std::span<const Sample> samples, const std::vector<int>* within,
               const ProgressCallback& progress);

  const manifold::Atlas* atlas_;
  BinningOptions options_;
  directions::IcosahedralBins bins_;
  std::vector<ChartBins> charts_;
  std::vector<float> sourceWeights_;            // by SourceId; missing = 1
  int hiddenSources_ = 0;                       // of sourceWeights_, those equal to 0
  std::vector<std::vector<int>> sourceCharts_;  // by SourceId: the charts holding its samples
};

}  // namespace aspect::samples
