#include "aspect/compress/image_representation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>

#include "aspect/compress/chart_blend.h"

namespace aspect::compress {
namespace {

bool isFullDiamond(const manifold::Atlas& atlas, int chart) {
  return atlas.kind(chart) == manifold::ChartKind::Edge &&
         !atlas.mesh().isBoundaryEdge(atlas.element(chart));
}

// The largest stereographic radius a square may need: tan(63.4 degrees), directions up to 127
// degrees from the cell's normal. Past that the projection stretches a few samples (grazing views
// of a strongly curved chart) over most of the square.
constexpr double kMaxRadius = 2.0;

// A point of the chart's domain near grid point g: g itself when it is in the domain, else the
// point where the segment from g to the grid's centre enters it. Cells whose centres lie outside
// a round domain (a vertex chart's disk) take their frame and fill from there.
std::optional<Vec2> domainPointNear(const manifold::Atlas& atlas, int chart, const Vec2& g) {
  auto inside = [&](const Vec2& q) {
    const Vec2 st = chartFromGrid(atlas, chart, q);
    return atlas.cornerFromChart(chart, st).has_value() && atlas.frame(chart, st).has_value();
  };
  if (inside(g)) return chartFromGrid(atlas, chart, g);
  const Vec2 centre(0.5, 0.5);
  if (!inside(centre)) return std::nullopt;
  double lo = 0.0, hi = 1.0;  // fraction of the way from the centre to g
  for (int i = 0; i < 24; ++i) {
    const double mid = 0.5 * (lo + hi);
    (inside(centre + mid * (g - centre)) ? lo : hi) = mid;
  }
  return chartFromGrid(atlas, chart, centre + lo * (g - centre));
}

struct Cell {
  Vec2 st = Vec2::Zero();  // where the cell's frame and fill are taken
  manifold::Frame frame;
  bool valid = false;  // false when no point of the domain could be found (never for real charts)
};

std::vector<Cell> cellsOf(const manifold::Atlas& atlas, int chart, int n) {
  std::vector<Cell> cells(size_t(n) * n);
  for (int cy = 0; cy < n; ++cy)
    for (int cx = 0; cx < n; ++cx) {
      Cell& cell = cells[size_t(cy) * n + cx];
      const auto st = domainPointNear(atlas, chart, Vec2((cx + 0.5) / n, (cy + 0.5) / n));
      if (!st) continue;
      cell.st = *st;
      cell.frame = *atlas.frame(chart, *st);
      cell.valid = true;
    }
  return cells;
}

Vec2 project(const manifold::Frame& frame, const Vec3& d, bool* ok) {
  const Vec3 l = frame.toLocal(d);
  *ok = 1.0 + l.y() > 1e-6;
  return *ok ? Vec2(Vec2(l.x(), l.z()) / (1.0 + l.y())) : Vec2::Zero();
}

// n and m of one chart from its samples (see the header).
ChartLayout chooseLayout(const samples::ChartBins& cb, const manifold::Atlas& atlas, int chart,
                         const ImageLayoutOptions& o) {
  ChartLayout layout;
  if (cb.gridSize == 0 || cb.samples.empty()) return layout;
  // Spatial density: the samples of the source that gave the chart the most, over the part of
  // the grid they cover (a 16 x 16 occupancy grid), is about one per pixel of that view.
  std::vector<std::pair<samples::SourceId, uint32_t>> bySource;
  for (const samples::BinnedSample& s : cb.samples) {
    auto it = std::find_if(bySource.begin(), bySource.end(),
                           [&](const auto& p) { return p.first == s.source; });
    if (it == bySource.end())
      bySource.push_back({s.source, 1});
    else
      ++it->second;
  }
  const auto top =
      *std::max_element(bySource.begin(), bySource.end(),
                        [](const auto& a, const auto& b) { return a.second < b.second; });
  constexpr int kOcc = 16;
  std::vector<uint8_t> occupied(kOcc * kOcc, 0);
  std::vector<uint8_t> bins(size_t(65536 / 8), 0);
  int distinctBins = 0;
  for (const samples::BinnedSample& s : cb.samples) {
    if (!(bins[s.bin >> 3] & (1 << (s.bin & 7)))) {
      bins[s.bin >> 3] |= uint8_t(1 << (s.bin & 7));
      ++distinctBins;
    }
    if (s.source != top.first) continue;
    const Vec2 g = gridFromChart(atlas, chart, cb.st(s));
    const int x = std::clamp(int(g.x() * kOcc), 0, kOcc - 1);
    const int y = std::clamp(int(g.y() * kOcc), 0, kOcc - 1);
    occupied[size_t(y) * kOcc + x] = 1;
  }
  const double covered =
      double(std::accumulate(occupied.begin(), occupied.end(), 0)) / (kOcc * kOcc);
  const double spacing = std::sqrt(double(top.second) / std::max(covered, 1.0 / (kOcc * kOcc)));
  layout.cells = o.fixedCells > 0 ? o.fixedCells
                                  : std::clamp(int(std::ceil(spacing * o.cellsPerSampleSpacing)),
                                               o.minCells, o.maxCells);
  // Direction spread: as many pixels in the outward disk (pi / 4 of the square) as the chart's
  // samples occupy icosahedral bins.
  layout.directions = o.fixedDirections > 0
                          ? o.fixedDirections
                          : std::clamp(int(std::ceil(std::sqrt(distinctBins * 4.0 / kPi))),
                                       o.minDirections, o.maxDirections);
  // The budget, per chart: at most maxPixelsPerSample pixels per sample of its own. Per chart,
  // so that a chart's layout depends on its samples alone and a change elsewhere (a brush dab,
  // one more view) leaves it, and its tile, as they were (update()).
  if (o.fixedCells <= 0) {
    const double side = std::sqrt(o.maxPixelsPerSample * double(cb.samples.size()));
    layout.cells = std::clamp(std::min(layout.cells, int(std::floor(side / layout.directions))),
                              o.minCells, o.maxCells);
  }
  return layout;
}

// The direction square's radius: the samples' directions in their cells' frames, and the
// outward hemisphere of every corner of every cell (a lookup inside the cell asks for those).
float chooseRadius(const samples::ChartBins& cb, const manifold::Atlas& atlas, int chart, int n,
                   const std::vector<Cell>& cells) {
  double r = 1.0;
  auto cellAt = [&](const Vec2& g) -> const Cell& {
    const int x = std::clamp(int(g.x() * n), 0, n - 1), y = std::clamp(int(g.y() * n), 0, n - 1);
    return cells[size_t(y) * n + x];
  };
  for (const samples::BinnedSample& s : cb.samples) {
    const Cell& cell = cellAt(gridFromChart(atlas, chart, cb.st(s)));
    if (!cell.valid) continue;
    bool ok = false;
    const Vec2 uv = project(cell.frame, directions::decodeOctahedral(s.direction), &ok);
    if (ok) r = std::max(r, uv.cwiseAbs().maxCoeff());
  }
  for (int cy = 0; cy < n; ++cy)
    for (int cx = 0; cx < n; ++cx) {
      const Cell& cell = cells[size_t(cy) * n + cx];
      if (!cell.valid) continue;
      for (int corner = 0; corner < 4; ++corner) {
        const Vec2 g((cx + (corner & 1)) / double(n), (cy + (corner >> 1)) / double(n));
        const auto st = domainPointNear(atlas, chart, g);
        if (!st) continue;
        const auto e = atlas.embed(chart, *st);
        if (!e) continue;
        // The point's horizon in the cell's frame: at angle 90 degrees plus the normals' angle.
        const double c = std::clamp(e->normal.dot(cell.frame.N), -1.0, 1.0);
        const double theta = 0.5 * kPi + std::acos(c);
        r = std::max(r, std::tan(0.5 * std::min(theta, 0.99 * kPi)));
      }
    }
  return float(std::min(r, kMaxRadius) * 1.0001);
}

// Shelf packing of the tiles, largest first, into pages `size` wide and at most `size` tall.
std::vector<std::pair<int, int>> pack(std::vector<ChartLayout>& charts, int size) {
  std::vector<int> order;
  for (int c = 0; c < int(charts.size()); ++c)
    if (charts[c].cells > 0) order.push_back(c);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return charts[a].tileSize() > charts[b].tileSize(); });
  std::vector<std::pair<int, int>> pages;
  int page = -1, x = 0, y = 0, shelf = 0, width = 0;
  for (int c : order) {
    ChartLayout& L = charts[c];
    const int t = L.tileSize();
    if (page < 0 || x + t > size) {  // next shelf
      y += shelf;
      x = 0;
      shelf = 0;
    }
    if (page < 0 || y + t > size) {  // next page
      if (page >= 0) pages.back() = {width, y + shelf};
      pages.push_back({0, 0});
      ++page;
      x = y = shelf = width = 0;
    }
    L.page = page;
    L.x = x;
    L.y = y;
    x += t;
    shelf = std::max(shelf, t);
    width = std::max(width, x);
  }
  if (page >= 0) pages.back() = {width, y + shelf};
  return pages;
}

uint64_t mix64(uint64_t h) {  // splitmix64's finaliser
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

uint64_t hashText(const std::string& text) {  // FNV-1a
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

// A chart's key (ImageRepresentation::chartKey): what its tile is a function of.
uint64_t keyOfChart(const samples::SampleStore& store, int chart, uint64_t optionsHash) {
  const samples::ChartBins& cb = store.chart(chart);
  uint64_t h = mix64(optionsHash ^ mix64(cb.contentHash + cb.samples.size()));
  for (samples::SourceId source : cb.sources)
    h = mix64(h ^ ((uint64_t(source) << 32) | std::bit_cast<uint32_t>(store.sourceWeight(source))));
  return h == 0 ? 1 : h;
}

}  // namespace

std::string bakeOptionsText(const BakeOptions& options) {
  const reconstruct::ReconstructOptions& r = options.reconstruct;
  const ImageLayoutOptions& l = options.layout;
  return "bake " + std::to_string(kBakeVersion) + "; k " + std::to_string(r.samplesPerDirection) +
         " n " + std::to_string(r.directionBins) + " fit " + std::to_string(int(r.fit)) + " yiq " +
         std::to_string(r.yiq) + " chroma " + std::to_string(r.chromaSamples) + "; cells " +
         std::to_string(l.minCells) + "-" + std::to_string(l.maxCells) + "/" +
         std::to_string(l.fixedCells) + " directions " + std::to_string(l.minDirections) + "-" +
         std::to_string(l.maxDirections) + "/" + std::to_string(l.fixedDirections) + " spacing " +
         std::to_string(l.cellsPerSampleSpacing) + " budget " +
         std::to_string(l.maxPixelsPerSample) + " page " + std::to_string(l.pageSize) + "; fit " +
         std::to_string(options.fitSamples) + " " + std::to_string(options.fitStiffness) + " " +
         std::to_string(options.fitIterations);
}

Vec2 gridFromChart(const manifold::Atlas& atlas, int chart, const Vec2& st) {
  if (isFullDiamond(atlas, chart))
    return Vec2(0.5 * (st.x() + st.y() + 1.0), 0.5 * (st.y() - st.x() + 1.0));
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  return (st - lo).cwiseQuotient(hi - lo);
}

Vec2 chartFromGrid(const manifold::Atlas& atlas, int chart, const Vec2& g) {
  if (isFullDiamond(atlas, chart)) return Vec2(g.x() - g.y(), g.x() + g.y() - 1.0);
  Vec2 lo, hi;
  atlas.domainBounds(chart, &lo, &hi);
  return lo + g.cwiseProduct(hi - lo);
}

// How far past its range (below) a fitted pixel may go, as a fraction of the range: an
// interpolated lookup reproduces a drawn edge only if the pixels beside it overshoot (clamped to
// the range itself the fish's drawings fell from over 35 dB to 32, at half of it to 34.9), and
// not much more (unclamped, ringing drew dark specks on the plastic sphere's novel views).
constexpr float kFitOvershoot = 1.0f;

// Least squares over one chart's tile (BakeOptions::fitSamples): minimises
//   sum over samples |lookup(sample) - colour|^2 + stiffness * sum over pixels |pixel - filled|^2
// by conjugate gradients from the filled values, the three channels at once (same matrix).
// Returns the sums (squared error, samples) before and after, for the statistics.
std::pair<std::pair<double, double>, std::pair<double, double>> ImageRepresentation::fitTile(
    ImageRepresentation& rep, int chart, const samples::SampleStore& store,
    const BakeOptions& options) {
  const ChartLayout& L = rep.charts_[chart];
  const int t = L.tileSize(), width = rep.pageSizes_[L.page].first;
  float* page = rep.pages_[L.page].data();
  auto at = [&](int pixel) {
    return page + (size_t(L.y + pixel / t) * width + L.x + pixel % t) * 3;
  };
  const samples::ChartBins& cb = store.chart(chart);
  std::vector<StencilTap> taps;
  std::vector<int> rowStart{0};
  std::vector<Vec3f> colours;
  StencilTap buffer[kMaxStencil];
  float maxColour = 0.0f;
  for (const samples::BinnedSample& s : cb.samples) {
    if (store.sourceWeight(s.source) <= 0.0f) continue;
    const int count =
        rep.stencil(chart, cb.st(s), directions::decodeOctahedral(s.direction), buffer);
    if (count == 0) continue;
    taps.insert(taps.end(), buffer, buffer + count);
    rowStart.push_back(int(taps.size()));
    colours.emplace_back(s.rgb[0], s.rgb[1], s.rgb[2]);
    maxColour = std::max({maxColour, s.rgb[0], s.rgb[1], s.rgb[2]});
  }
  const size_t pixels = size_t(t) * t;
  std::vector<Vec3f> x0(pixels), x(pixels);
  for (size_t i = 0; i < pixels; ++i) x0[i] = x[i] = Eigen::Map<const Vec3f>(at(int(i)));
  // Each pixel's range: its value before the fit and the colours of the samples whose lookups
  // it takes part in. Where views disagree (a highlight one view saw and its neighbour did not)
  // the least-squares fit rings, and a pixel pushed far past every colour near it drew a dark
  // or bright speck in novel views; it is held to its range and kFitOvershoot of it.
  std::vector<Vec3f> lowest = x0, highest = x0;
  for (size_t row = 0; row + 1 < rowStart.size(); ++row)
    for (int k = rowStart[row]; k < rowStart[row + 1]; ++k) {
      const int pixel = taps[k].pixel;
      lowest[pixel] = lowest[pixel].cwiseMin(colours[row]);
      highest[pixel] = highest[pixel].cwiseMax(colours[row]);
    }
  const float lambda = float(options.fitStiffness);
  auto residual = [&](const std::vector<Vec3f>& v) {
    double sum = 0.0;
    for (size_t r = 0; r + 1 < rowStart.size(); ++r) {
      Vec3f e = -colours[r];
      for (int k = rowStart[r]; k < rowStart[r + 1]; ++k) e += taps[k].weight * v[taps[k].pixel];
      sum += e.squaredNorm() / 3.0;
    }
    return std::pair<double, double>(sum, double(colours.size()));
  };
  const auto before = residual(x);
  if (colours.empty()) return {before, before};
  // M v = lambda v + A^T A v
  auto apply = [&](const std::vector<Vec3f>& v, std::vector<Vec3f>& out) {
    for (size_t i = 0; i < pixels; ++i) out[i] = lambda * v[i];
    for (size_t r = 0; r + 1 < rowStart.size(); ++r) {
      Vec3f a = Vec3f::Zero();
      for (int k = rowStart[r]; k < rowStart[r + 1]; ++k) a += taps[k].weight * v[taps[k].pixel];
      for (int k = rowStart[r]; k < rowStart[r + 1]; ++k) out[taps[k].pixel] += taps[k].weight * a;
    }
  };
  std::vector<Vec3f> b(pixels), r(pixels), p(pixels), q(pixels);
  for (size_t i = 0; i < pixels; ++i) b[i] = lambda * x0[i];
  for (size_t row = 0; row + 1 < rowStart.size(); ++row)
    for (int k = rowStart[row]; k < rowStart[row + 1]; ++k)
      b[taps[k].pixel] += taps[k].weight * colours[row];
  apply(x, q);
  Vec3f rs = Vec3f::Zero();
  for (size_t i = 0; i < pixels; ++i) {
    r[i] = b[i] - q[i];
    p[i] = r[i];
    rs += r[i].cwiseProduct(r[i]);
  }
  for (int iteration = 0; iteration < options.fitIterations; ++iteration) {
    if (rs.maxCoeff() <= 1e-12f) break;
    apply(p, q);
    Vec3f pq = Vec3f::Zero();
    for (size_t i = 0; i < pixels; ++i) pq += p[i].cwiseProduct(q[i]);
    const Vec3f alpha = rs.cwiseQuotient(pq.cwiseMax(1e-20f));
    Vec3f next = Vec3f::Zero();
    for (size_t i = 0; i < pixels; ++i) {
      x[i] += alpha.cwiseProduct(p[i]);
      r[i] -= alpha.cwiseProduct(q[i]);
      next += r[i].cwiseProduct(r[i]);
    }
    const Vec3f beta = next.cwiseQuotient(rs.cwiseMax(1e-20f));
    for (size_t i = 0; i < pixels; ++i) p[i] = r[i] + beta.cwiseProduct(p[i]);
    rs = next;
  }
  for (size_t i = 0; i < pixels; ++i) {
    // Never darker than black nor brighter than the chart's brightest sample or own pixel (a
    // PNG page then clips nothing the samples did not hold).
    const Vec3f slack = kFitOvershoot * (highest[i] - lowest[i]);
    const float ceiling = std::max(maxColour, x0[i].maxCoeff());
    x[i] = x[i].cwiseMax((lowest[i] - slack).cwiseMax(0.0f))
               .cwiseMin((highest[i] + slack).cwiseMin(ceiling));
    float* out = at(int(i));
    out[0] = x[i].x();
    out[1] = x[i].y();
    out[2] = x[i].z();
  }
  return {before, residual(x)};
}

std::optional<ImageRepresentation> ImageRepresentation::bake(
    const reconstruct::Reconstructor& reconstructor, const BakeOptions& options,
    const ProgressCallback& progress, BakeStats* stats) {
  return bakeFrom(nullptr, reconstructor, options, progress, stats);
}

std::optional<ImageRepresentation> ImageRepresentation::update(
    const ImageRepresentation& previous, const reconstruct::Reconstructor& reconstructor,
    const BakeOptions& options, const ProgressCallback& progress, BakeStats* stats) {
  return bakeFrom(&previous, reconstructor, options, progress, stats);
}

std::optional<ImageRepresentation> ImageRepresentation::bakeFrom(
    const ImageRepresentation* previous, const reconstruct::Reconstructor& reconstructor,
    const BakeOptions& options, const ProgressCallback& progress, BakeStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const samples::SampleStore& store = reconstructor.store();
  const manifold::Atlas& atlas = store.atlas();
  const int chartCount = std::max(0, atlas.chartCount());
  const ImageLayoutOptions& lo = options.layout;
  if (previous && (previous->atlas_ != &atlas || int(previous->chartKeys_.size()) != chartCount))
    previous = nullptr;

  ImageRepresentation rep;
  rep.atlas_ = &atlas;
  rep.charts_.resize(size_t(chartCount));
  rep.chartKeys_.resize(size_t(chartCount));
  // kept[c]: the chart's key is previous's, so its layout and tile are too.
  std::vector<uint8_t> kept(size_t(chartCount), 0);
  const uint64_t optionsHash = hashText(bakeOptionsText(options));
  tbb::parallel_for(0, chartCount, [&](int c) {
    rep.chartKeys_[c] = keyOfChart(store, c, optionsHash);
    ChartLayout& L = rep.charts_[c];
    kept[c] = previous && previous->chartKeys_[c] == rep.chartKeys_[c];
    if (kept[c]) {
      L.cells = previous->charts_[c].cells;
      L.directions = previous->charts_[c].directions;
    } else {
      L = chooseLayout(store.chart(c), atlas, c, lo);
    }
  });
  std::vector<std::vector<Cell>> cells(static_cast<size_t>(chartCount));
  tbb::parallel_for(0, chartCount, [&](int c) {
    ChartLayout& L = rep.charts_[c];
    if (L.cells == 0) return;
    if (kept[c]) {
      L.radius = previous->charts_[c].radius;
      return;
    }
    cells[c] = cellsOf(atlas, c, L.cells);
    L.radius = chooseRadius(store.chart(c), atlas, c, L.cells, cells[c]);
  });
  rep.pageSizes_ = pack(rep.charts_, lo.pageSize);
  for (const auto& [w, h] : rep.pageSizes_) rep.pages_.emplace_back(size_t(w) * h * 3, 0.0f);
  rep.computeFrames(previous, &kept);

  std::atomic<bool> cancelled{false};
  std::atomic<long> projected{0}, reconstructed{0}, emptyCells{0};
  std::atomic<size_t> donePixels{0};
  std::atomic<int> bakedCharts{0}, keptCharts{0};
  double pixelsToBake = 0.0;
  for (int c = 0; c < chartCount; ++c)
    if (!kept[c]) pixelsToBake += double(rep.charts_[c].tileSize()) * rep.charts_[c].tileSize();
  const double allPixels = std::max(1.0, pixelsToBake);
  std::mutex progressMutex, residualMutex;
  double lastReported = -1.0;
  std::pair<double, double> residualBefore{0.0, 0.0}, residualAfter{0.0, 0.0};
  tbb::parallel_for(
      0, chartCount,
      [&](int c) {
        const ChartLayout& L = rep.charts_[c];
        if (L.cells == 0 || cancelled.load(std::memory_order_relaxed)) return;
        const int n = L.cells, m = L.directions, t = L.tileSize();
        if (kept[c]) {
          const ChartLayout& B = previous->charts_[c];
          const float* from = previous->pages_[B.page].data();
          const int fromWidth = previous->pageSizes_[B.page].first;
          float* to = rep.pages_[L.page].data();
          const int toWidth = rep.pageSizes_[L.page].first;
          for (int row = 0; row < t; ++row)
            std::copy_n(from + (size_t(B.y + row) * fromWidth + B.x) * 3, size_t(t) * 3,
                        to + (size_t(L.y + row) * toWidth + L.x) * 3);
          keptCharts.fetch_add(1, std::memory_order_relaxed);
          return;
        }
        bakedCharts.fetch_add(1, std::memory_order_relaxed);
        const samples::ChartBins& cb = store.chart(c);
        const double r = L.radius;
        std::vector<Vec3> sum(size_t(t) * t, Vec3::Zero());
        std::vector<int> count(size_t(t) * t, 0);
        for (const samples::BinnedSample& s : cb.samples) {
          if (store.sourceWeight(s.source) <= 0.0f) continue;
          const Vec2 g = gridFromChart(atlas, c, cb.st(s));
          const int cx = std::clamp(int(g.x() * n), 0, n - 1);
          const int cy = std::clamp(int(g.y() * n), 0, n - 1);
          const Cell& cell = cells[c][size_t(cy) * n + cx];
          if (!cell.valid) continue;
          bool ok = false;
          const Vec2 uv = project(cell.frame, directions::decodeOctahedral(s.direction), &ok);
          if (!ok) continue;
          const int i = int(std::floor((uv.x() + r) / (2.0 * r) * m));
          const int j = int(std::floor((uv.y() + r) / (2.0 * r) * m));
          if (i < 0 || j < 0 || i >= m || j >= m) continue;
          const size_t p = size_t(cy * m + j) * t + (cx * m + i);
          sum[p] += Vec3(s.rgb[0], s.rgb[1], s.rgb[2]);
          ++count[p];
        }
        std::vector<float>& page = rep.pages_[L.page];
        const int pageWidth = rep.pageSizes_[L.page].first;
        std::vector<std::optional<Vec3>> block(size_t(m) * m), lwr;
        std::vector<Vec3> toward;
        std::vector<size_t> at;
        for (int cy = 0; cy < n; ++cy)
          for (int cx = 0; cx < n; ++cx) {
            if (cancelled.load(std::memory_order_relaxed)) return;
            const Cell& cell = cells[c][size_t(cy) * n + cx];
            bool any = false;
            // The pixels no sample landed in take LWR at the cell's centre, all in one batch
            // (the reconstructor gathers the samples near the centre once for all of them).
            toward.clear();
            at.clear();
            for (int j = 0; j < m; ++j)
              for (int i = 0; i < m; ++i) {
                const size_t p = size_t(cy * m + j) * t + (cx * m + i);
                std::optional<Vec3>& v = block[size_t(j) * m + i];
                v.reset();
                if (count[p] > 0) {
                  v = sum[p] / count[p];
                  projected.fetch_add(1, std::memory_order_relaxed);
                } else if (cell.valid) {
                  const Vec2 uv(-r + (i + 0.5) * 2.0 * r / m, -r + (j + 0.5) * 2.0 * r / m);
                  toward.push_back(manifold::inverseStereographic(cell.frame, uv));
                  at.push_back(size_t(j) * m + i);
                }
              }
            lwr.resize(toward.size());
            if (!toward.empty())
              reconstructor.radianceInChart(c, cell.st, toward, lwr, options.reconstruct);
            for (size_t q = 0; q < at.size(); ++q) {
              block[at[q]] = lwr[q];
              if (lwr[q]) reconstructed.fetch_add(1, std::memory_order_relaxed);
            }
            for (const auto& v : block) any = any || v.has_value();
            if (!any) {
              rep.empty_[rep.cellOffset_[c] + size_t(cy) * n + cx] = 1;
              emptyCells.fetch_add(1, std::memory_order_relaxed);
              continue;
            }
            // Pixels the reconstruction left without an answer take the cell's mean, so the
            // square stays smooth for interpolation and compression.
            Vec3 mean = Vec3::Zero();
            int valid = 0;
            for (const auto& v : block)
              if (v) mean += *v, ++valid;
            mean /= valid;
            for (int j = 0; j < m; ++j)
              for (int i = 0; i < m; ++i) {
                const Vec3 v = block[size_t(j) * m + i].value_or(mean);
                float* out = &page[(size_t(L.y + cy * m + j) * pageWidth + (L.x + cx * m + i)) * 3];
                out[0] = float(v.x());
                out[1] = float(v.y());
                out[2] = float(v.z());
              }
          }
        if (options.fitSamples) {
          const auto [before, after] = fitTile(rep, c, store, options);
          std::lock_guard lock(residualMutex);
          residualBefore.first += before.first;
          residualBefore.second += before.second;
          residualAfter.first += after.first;
          residualAfter.second += after.second;
        }
        const size_t done = donePixels.fetch_add(size_t(t) * t) + size_t(t) * t;
        if (progress) {
          std::lock_guard lock(progressMutex);
          const double fraction = std::max(lastReported, double(done) / allPixels);
          if (fraction > lastReported) {
            lastReported = fraction;
            if (!progress(fraction)) cancelled = true;
          }
        }
      },
      tbb::simple_partitioner());
  if (cancelled) return std::nullopt;
  if (stats) {
    stats->pixels = rep.pixelCount();
    stats->projectedPixels = projected;
    stats->reconstructedPixels = reconstructed;
    stats->emptyCells = emptyCells;
    stats->bakedCharts = bakedCharts;
    stats->keptCharts = keptCharts;
    stats->rmsBeforeFit = std::sqrt(residualBefore.first / std::max(residualBefore.second, 1.0));
    stats->rmsAfterFit = std::sqrt(residualAfter.first / std::max(residualAfter.second, 1.0));
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return rep;
}

Status ImageRepresentation::checkLayout(const manifold::Atlas& atlas,
                                        const std::vector<ChartLayout>& charts,
                                        const std::vector<std::pair<int, int>>& pageSizes,
                                        const std::vector<std::vector<uint32_t>>& emptyCells) {
  return checkLayout(atlas.chartCount(), charts, pageSizes, emptyCells);
}

Status ImageRepresentation::checkLayout(int chartCount, const std::vector<ChartLayout>& charts,
                                        const std::vector<std::pair<int, int>>& pageSizes,
                                        const std::vector<std::vector<uint32_t>>& emptyCells) {
  if (int(charts.size()) != chartCount)
    return Error{"the layout has " + std::to_string(charts.size()) + " charts, the mesh " +
                 std::to_string(chartCount)};
  if (emptyCells.size() != charts.size())
    return Error{"the layout's empty cells do not match its charts"};
  long pagePixels = 0, pixels = 0, cells = 0;
  for (size_t p = 0; p < pageSizes.size(); ++p) {
    if (pageSizes[p].first <= 0 || pageSizes[p].second <= 0 || pageSizes[p].first > kMaxPageSide ||
        pageSizes[p].second > kMaxPageSide)
      return Error{"page " + std::to_string(p) + " has the wrong size"};
    pagePixels += long(pageSizes[p].first) * pageSizes[p].second;
    if (pagePixels > kMaxPagePixels)
      return Error{"the pages have more than " + std::to_string(kMaxPagePixels) + " pixels"};
  }
  for (size_t c = 0; c < charts.size(); ++c) {
    const ChartLayout& L = charts[c];
    const std::string where = "chart " + std::to_string(c) + ": ";
    if (L.cells == 0) {
      if (!emptyCells[c].empty())
        return Error{where + "empty cells listed for a chart without a tile"};
      continue;
    }
    if (L.cells < 1 || L.cells > 1024 || L.directions < 1 || L.directions > 1024)
      return Error{where + "cells or directions out of range"};
    if (!(L.radius >= 1.0f && L.radius <= float(kMaxRadius) * 1.001f))
      return Error{where + "direction radius out of range"};
    if (L.page < 0 || L.page >= int(pageSizes.size()) || L.x < 0 || L.y < 0 ||
        L.x + L.tileSize() > pageSizes[L.page].first ||
        L.y + L.tileSize() > pageSizes[L.page].second)
      return Error{where + "tile outside its page"};
    for (size_t i = 0; i < emptyCells[c].size(); ++i)
      if (emptyCells[c][i] >= uint32_t(L.cells) * L.cells ||
          (i > 0 && emptyCells[c][i] <= emptyCells[c][i - 1]))
        return Error{where + "empty cells out of range or not ascending"};
    pixels += long(L.tileSize()) * L.tileSize();
    cells += long(L.cells) * L.cells;
    if (pixels > kMaxPixels || cells > kMaxCells)
      return Error{"the tiles have more than " + std::to_string(kMaxPixels) + " pixels or " +
                   std::to_string(kMaxCells) + " cells"};
  }
  // No two tiles overlap: a sweep down each page, keeping the tiles the sweep line crosses by
  // their left edges (they never overlap, so a new tile need only be checked against the tiles
  // either side of it).
  struct Event {
    int page, y, opens, chart;  // closing events first at the same y: tiles are [y, y + t)
  };
  std::vector<Event> events;
  for (size_t c = 0; c < charts.size(); ++c)
    if (charts[c].cells > 0) {
      events.push_back({charts[c].page, charts[c].y, 1, int(c)});
      events.push_back({charts[c].page, charts[c].y + charts[c].tileSize(), 0, int(c)});
    }
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return std::tie(a.page, a.y, a.opens, a.chart) < std::tie(b.page, b.y, b.opens, b.chart);
  });
  std::map<int, int> crossing;  // left edge -> right edge (exclusive), on the current page
  int page = -1;
  for (const Event& e : events) {
    if (e.page != page) {
      crossing.clear();
      page = e.page;
    }
    const int x0 = charts[size_t(e.chart)].x, x1 = x0 + charts[size_t(e.chart)].tileSize();
    if (!e.opens) {
      crossing.erase(x0);
      continue;
    }
    const auto next = crossing.lower_bound(x0);
    if ((next != crossing.end() && next->first < x1) ||
        (next != crossing.begin() && std::prev(next)->second > x0))
      return Error{"chart " + std::to_string(e.chart) + ": its tile overlaps another"};
    crossing.emplace(x0, x1);
  }
  return Status();
}

Expected<ImageRepresentation> ImageRepresentation::assemble(
    const manifold::Atlas& atlas, std::vector<ChartLayout> charts,
    std::vector<std::pair<int, int>> pageSizes, std::vector<std::vector<float>> pages,
    std::vector<std::vector<uint32_t>> emptyCells, std::vector<uint64_t> chartKeys) {
  if (pages.size() != pageSizes.size())
    return Error{"the layout's pages do not match its page sizes"};
  if (chartKeys.empty()) chartKeys.resize(charts.size());
  if (chartKeys.size() != charts.size())
    return Error{"the layout's chart keys do not match its charts"};
  if (Status s = checkLayout(atlas, charts, pageSizes, emptyCells); !s.ok()) return s.error();
  for (size_t p = 0; p < pages.size(); ++p)
    if (pages[p].size() != size_t(pageSizes[p].first) * pageSizes[p].second * 3)
      return Error{"page " + std::to_string(p) + " has the wrong size"};
  for (const auto& page : pages)
    for (float v : page)
      if (!std::isfinite(v) || v < 0.0f) return Error{"pixels must be finite and non-negative"};
  ImageRepresentation rep;
  rep.atlas_ = &atlas;
  rep.charts_ = std::move(charts);
  rep.pageSizes_ = std::move(pageSizes);
  rep.pages_ = std::move(pages);
  rep.chartKeys_ = std::move(chartKeys);
  rep.computeFrames();
  for (size_t c = 0; c < rep.charts_.size(); ++c)
    for (uint32_t e : emptyCells[c]) rep.empty_[rep.cellOffset_[c] + e] = 1;
  return rep;
}

void ImageRepresentation::computeFrames(const ImageRepresentation* previous,
                                        const std::vector<uint8_t>* kept) {
  cellOffset_.assign(charts_.size() + 1, 0);
  for (size_t c = 0; c < charts_.size(); ++c)
    cellOffset_[c + 1] = cellOffset_[c] + size_t(charts_[c].cells) * charts_[c].cells;
  frames_.assign(cellOffset_.back(), manifold::Frame());
  empty_.assign(cellOffset_.back(), 0);
  tbb::parallel_for(0, int(charts_.size()), [&](int c) {
    const int n = charts_[c].cells;
    if (n == 0) return;
    if (previous && kept && (*kept)[c]) {
      const size_t from = previous->cellOffset_[c], count = size_t(n) * n;
      std::copy_n(previous->frames_.begin() + long(from), count,
                  frames_.begin() + long(cellOffset_[c]));
      std::copy_n(previous->empty_.begin() + long(from), count,
                  empty_.begin() + long(cellOffset_[c]));
      return;
    }
    const std::vector<Cell> cells = cellsOf(*atlas_, c, n);
    for (size_t i = 0; i < cells.size(); ++i) {
      frames_[cellOffset_[c] + i] = cells[i].frame;
      if (!cells[i].valid) empty_[cellOffset_[c] + i] = 1;
    }
  });
}

const manifold::Frame& ImageRepresentation::cellFrame(int chart, int cx, int cy) const {
  return frames_[cellOffset_[chart] + size_t(cy) * charts_[chart].cells + cx];
}

bool ImageRepresentation::cellEmpty(int chart, int cx, int cy) const {
  return empty_[cellOffset_[chart] + size_t(cy) * charts_[chart].cells + cx] != 0;
}

std::vector<uint32_t> ImageRepresentation::emptyCells(int chart) const {
  std::vector<uint32_t> out;
  const size_t n2 = size_t(charts_[chart].cells) * charts_[chart].cells;
  for (size_t i = 0; i < n2; ++i)
    if (empty_[cellOffset_[chart] + i]) out.push_back(uint32_t(i));
  return out;
}

Vec3f ImageRepresentation::pixel(int chart, int px, int py) const {
  const ChartLayout& L = charts_[chart];
  const float* p = &pages_[L.page][(size_t(L.y + py) * pageSizes_[L.page].first + (L.x + px)) * 3];
  return Vec3f(p[0], p[1], p[2]);
}

long ImageRepresentation::pixelCount() const {
  long sum = 0;
  for (const ChartLayout& L : charts_) sum += long(L.tileSize()) * L.tileSize();
  return sum;
}

int ImageRepresentation::stencil(int chart, const Vec2& st, const Vec3& outgoing,
                                 StencilTap* taps) const {
  const ChartLayout& L = charts_[chart];
  if (L.cells == 0) return 0;
  const int n = L.cells, m = L.directions, t = L.tileSize();
  const Vec2 g = gridFromChart(*atlas_, chart, st) * n - Vec2(0.5, 0.5);
  const int gx = int(std::floor(g.x())), gy = int(std::floor(g.y()));
  const double fx = g.x() - gx, fy = g.y() - gy;
  const double scale = m / (2.0 * L.radius);
  int count = 0;
  double weight = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double w = ((k & 1) ? fx : 1.0 - fx) * ((k & 2) ? fy : 1.0 - fy);
    if (w <= 0.0) continue;
    const int cx = std::clamp(gx + (k & 1), 0, n - 1), cy = std::clamp(gy + (k >> 1), 0, n - 1);
    if (cellEmpty(chart, cx, cy)) continue;
    bool ok = false;
    const Vec2 uv = project(cellFrame(chart, cx, cy), outgoing, &ok);
    if (!ok) continue;
    // The four direction pixels around uv, clamped to the cell's square.
    const double px = std::clamp((uv.x() + L.radius) * scale - 0.5, 0.0, m - 1.0);
    const double py = std::clamp((uv.y() + L.radius) * scale - 0.5, 0.0, m - 1.0);
    const int i0 = std::min(int(px), std::max(m - 2, 0));
    const int j0 = std::min(int(py), std::max(m - 2, 0));
    const int i1 = std::min(i0 + 1, m - 1), j1 = std::min(j0 + 1, m - 1);
    const double ax = px - i0, ay = py - j0;
    const int x0 = cx * m, y0 = cy * m;
    taps[count++] = {(y0 + j0) * t + x0 + i0, float(w * (1 - ax) * (1 - ay))};
    taps[count++] = {(y0 + j0) * t + x0 + i1, float(w * ax * (1 - ay))};
    taps[count++] = {(y0 + j1) * t + x0 + i0, float(w * (1 - ax) * ay)};
    taps[count++] = {(y0 + j1) * t + x0 + i1, float(w * ax * ay)};
    weight += w;
  }
  if (weight <= 0.0) return 0;
  for (int i = 0; i < count; ++i) taps[i].weight = float(taps[i].weight / weight);
  return count;
}

std::optional<Vec3> ImageRepresentation::radianceInChart(int chart, const Vec2& st,
                                                         const Vec3& outgoing) const {
  StencilTap taps[kMaxStencil];
  const int count = stencil(chart, st, outgoing, taps);
  if (count == 0) return std::nullopt;
  const ChartLayout& L = charts_[chart];
  const int t = L.tileSize(), width = pageSizes_[L.page].first;
  const float* page = pages_[L.page].data();
  Vec3f sum = Vec3f::Zero();
  for (int i = 0; i < count; ++i) {
    const float* p = page + (size_t(L.y + taps[i].pixel / t) * width + L.x + taps[i].pixel % t) * 3;
    sum += taps[i].weight * Vec3f(p[0], p[1], p[2]);
  }
  return Vec3(sum.cast<double>());
}

std::optional<Vec3> ImageRepresentation::radiance(const subd::PtexCoord& p,
                                                  const Vec3& outgoing) const {
  return blendOverCharts(
      *atlas_, p, [&](int chart, const Vec2& st) { return radianceInChart(chart, st, outgoing); });
}

}  // namespace aspect::compress
