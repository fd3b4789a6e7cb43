#pragma once
// The image representation of the emitted-light function (seed section 7.2): per chart, an n x n
// grid of cells over the chart's domain, each cell an m x m square of directions in the local
// stereographic frame at the cell's centre (section 4.2). Looking a value up interpolates sixteen
// pixels, four cells by four directions, and the charts' answers are blended by their weights,
// like the reconstruction it is baked from; it costs a few memory reads instead of a regression.
//
// Layout. A chart's pixels form one tile of (n m) x (n m) pixels, cell (cx, cy) the m x m block at
// (cx m, cy m), direction pixel (i, j) of a cell at (u, v) = -r + (i + 1/2, j + 1/2) 2r / m, the
// seed's Figure 9. r is 1 where the cell's samples stay in the outward hemisphere of its centre and
// grows to take in the samples of neighbouring points that lean past it (curved charts), so every
// direction a lookup asks for lies in the square. Tiles are packed into pages (atlas images).
//   * The grid covers the chart's domain box, except an edge chart's diamond, which is turned by
//     45 degrees and scaled onto the square (the seed's "affine projection") so no cell is wasted.
//   * n follows the spatial density of the chart's samples (about one cell per pixel of the views
//     that saw it) and m the spread of their directions, each between bounds; a pixel budget
//     relative to the chart's own number of samples caps its tile.
//
// Filling (bake). Every sample is projected into its cell's square; a pixel that receives samples
// holds their mean. The other pixels take the reconstruction (LWR at the given samples per
// direction) at the cell's centre toward the pixel's direction. A cell where the reconstruction
// has nothing (no samples near it: unseen surface) is marked empty and lookups skip it, so unseen
// surface stays unseen instead of being extrapolated.
//
// Thread-safe for concurrent lookups.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "aspect/manifold/atlas.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/util/expected.h"
#include "aspect/util/progress.h"

namespace aspect::compress {

struct ImageLayoutOptions {
  int minCells = 4, maxCells = 32;           // n, cells along each axis of a chart
  int minDirections = 6, maxDirections = 8;  // m, direction pixels along each axis of a cell
  // Cells per pixel of the views, along each axis: 1 matches the samples' own spacing.
  double cellsPerSampleSpacing = 1.0;
  // A chart's tile is kept at or below this many pixels per sample of the chart (minCells aside).
  double maxPixelsPerSample = 64.0;
  // When > 0, every chart with samples uses exactly this n (or m), bounds and budget aside.
  int fixedCells = 0, fixedDirections = 0;
  int pageSize = 4096;  // pages are this wide, and at most this tall
};

struct ChartLayout {
  int cells = 0;               // n; 0 when the chart has no samples (no tile)
  int directions = 0;          // m
  float radius = 1.0f;         // the direction square is [-radius, radius]^2 in (u, v)
  int page = 0, x = 0, y = 0;  // the tile's top-left pixel in its page
  int tileSize() const { return cells * directions; }
};

// Where a chart's domain point lies on its cell grid: [0, 1]^2 over the grid.
Vec2 gridFromChart(const manifold::Atlas& atlas, int chart, const Vec2& st);
Vec2 chartFromGrid(const manifold::Atlas& atlas, int chart, const Vec2& g);

// Raised whenever the bake or the reconstruction it calls gives different pixels for the same
// input, so that older caches (and each chart's key, ImageRepresentation::chartKey) read as stale.
inline constexpr int kBakeVersion = 4;

struct BakeOptions {
  ImageLayoutOptions layout;
  reconstruct::ReconstructOptions reconstruct;  // the fill's samples per direction, YIQ, ...
  // After filling, the pixels are refined by least squares so that lookups at the samples give
  // the samples' colours (mean and LWR values bind the rest, with this stiffness per pixel);
  // without it a lookup averages and interpolates twice and blurs what the views drew.
  bool fitSamples = true;
  double fitStiffness = 0.05;
  int fitIterations = 40;
};

struct BakeStats {
  long pixels = 0;           // in all tiles
  long projectedPixels = 0;  // filled from the samples that landed in them
  long reconstructedPixels = 0;
  long emptyCells = 0;
  // RMS over the samples of (lookup - sample colour), before and after the fit.
  double rmsBeforeFit = 0.0, rmsAfterFit = 0.0;
  double seconds = 0.0;
  // Charts baked, and charts whose tile was kept from the previous bake (update() only); the
  // pixel counts above are of the charts baked.
  int bakedCharts = 0, keptCharts = 0;
};

// The options as text, every field: part of each chart's key and of a project's cache key.
std::string bakeOptionsText(const BakeOptions& options);

class ImageRepresentation {
 public:
  // Bakes the store's samples (the reconstructor must be over the same store). nullopt if
  // `progress` cancelled.
  static std::optional<ImageRepresentation> bake(const reconstruct::Reconstructor& reconstructor,
                                                 const BakeOptions& options = {},
                                                 const ProgressCallback& progress = {},
                                                 BakeStats* stats = nullptr);
  // The bake of the reconstructor's store, keeping from `previous` (a bake over the same atlas)
  // every chart whose key and layout are unchanged and baking the others: the same pixels as
  // bake() gives, bit for bit, at the cost of the charts whose samples changed. A chart's tile
  // depends on nothing outside the chart (its samples, its layout, the reconstruction there, the
  // fit over its own pixels), so the unit kept or baked again is the chart.
  static std::optional<ImageRepresentation> update(const ImageRepresentation& previous,
                                                   const reconstruct::Reconstructor& reconstructor,
                                                   const BakeOptions& options = {},
                                                   const ProgressCallback& progress = {},
                                                   BakeStats* stats = nullptr);
  // An representation from stored parts (see image_representation_file.h): layouts, page sizes,
  // pixels (RGB, linear), each chart's empty cells and, optionally (empty: unknown), each
  // chart's key. Checks that they fit the atlas and each other; the atlas must outlive the
  // result.
  static Expected<ImageRepresentation> assemble(const manifold::Atlas& atlas,
                                                std::vector<ChartLayout> charts,
                                                std::vector<std::pair<int, int>> pageSizes,
                                                std::vector<std::vector<float>> pages,
                                                std::vector<std::vector<uint32_t>> emptyCells,
                                                std::vector<uint64_t> chartKeys = {});

  // What assemble() checks of a layout without its pixels: the charts match the atlas, tiles lie
  // in their pages (each at most kMaxPageSide on a side) without overlapping, empty cells are in
  // range and ascending, and the pixels and cells in all stay within the bounds below (so that a
  // small file cannot ask for gigabytes: the fish's default bake has 25 million pixels and 0.7
  // million cells).
  static constexpr int kMaxPageSide = 65536;
  static constexpr long kMaxPixels = 1L << 27, kMaxPagePixels = 1L << 28, kMaxCells = 1L << 24;
  static Status checkLayout(const manifold::Atlas& atlas, const std::vector<ChartLayout>& charts,
                            const std::vector<std::pair<int, int>>& pageSizes,
                            const std::vector<std::vector<uint32_t>>& emptyCells);
  // The same for a reader without the atlas, which knows only how many charts there must be.
  static Status checkLayout(int chartCount, const std::vector<ChartLayout>& charts,
                            const std::vector<std::pair<int, int>>& pageSizes,
                            const std::vector<std::vector<uint32_t>>& emptyCells);

  // The colour of surface point `p` toward `outgoing` (unit, surface to eye), blended over the
  // charts there; nullopt where no chart has data.
  std::optional<Vec3> radiance(const subd::PtexCoord& p, const Vec3& outgoing) const;
  // The same in one chart at domain point st: the sixteen-pixel interpolation.
  std::optional<Vec3> radianceInChart(int chart, const Vec2& st, const Vec3& outgoing) const;

  // The pixels a lookup in one chart reads and their weights (summing to 1): up to sixteen, four
  // cells by four directions, each pixel as py * tileSize + px of the chart's tile. 0 when the
  // chart has no data there.
  struct StencilTap {
    int pixel;
    float weight;
  };
  static constexpr int kMaxStencil = 16;
  int stencil(int chart, const Vec2& st, const Vec3& outgoing, StencilTap* taps) const;

  const manifold::Atlas& atlas() const { return *atlas_; }
  int chartCount() const { return int(charts_.size()); }
  const ChartLayout& chart(int c) const { return charts_[c]; }
  // What the chart's tile was baked from: its samples (their bytes), their sources' weights, the
  // bake options and kBakeVersion, hashed; 0 when unknown (never matches).
  uint64_t chartKey(int c) const { return chartKeys_[c]; }
  // A cell's frame (at its centre) and whether it is empty.
  const manifold::Frame& cellFrame(int chart, int cx, int cy) const;
  bool cellEmpty(int chart, int cx, int cy) const;
  // The chart's empty cells, as cy * n + cx, ascending.
  std::vector<uint32_t> emptyCells(int chart) const;
  // Pixel (px, py) of a chart's tile, linear RGB.
  Vec3f pixel(int chart, int px, int py) const;

  int pageCount() const { return int(pages_.size()); }
  int pageWidth(int page) const { return pageSizes_[page].first; }
  int pageHeight(int page) const { return pageSizes_[page].second; }
  // RGB floats, row-major, top row first; pixels outside every tile are 0.
  const std::vector<float>& page(int page) const { return pages_[page]; }
  long pixelCount() const;
  // Bytes of pixels as float RGB, the seed's Table 2 unit.
  size_t floatBytes() const { return size_t(pixelCount()) * 3 * sizeof(float); }

 private:
  ImageRepresentation() = default;
  static std::optional<ImageRepresentation> bakeFrom(
      const ImageRepresentation* previous, const reconstruct::Reconstructor& reconstructor,
      const BakeOptions& options, const ProgressCallback& progress, BakeStats* stats);
  // Every cell's frame and validity; a chart marked in `kept` copies frames and empty flags
  // from `previous` instead.
  void computeFrames(const ImageRepresentation* previous = nullptr,
                     const std::vector<uint8_t>* kept = nullptr);
  static std::pair<std::pair<double, double>, std::pair<double, double>> fitTile(
      ImageRepresentation& rep, int chart, const samples::SampleStore& store,
      const BakeOptions& options);

  const manifold::Atlas* atlas_ = nullptr;
  std::vector<ChartLayout> charts_;
  std::vector<uint64_t> chartKeys_;  // per chart
  std::vector<std::pair<int, int>> pageSizes_;
  std::vector<std::vector<float>> pages_;
  std::vector<size_t> cellOffset_;       // per chart: its first cell in frames_ and empty_
  std::vector<manifold::Frame> frames_;  // per cell
  std::vector<uint8_t> empty_;           // per cell
};

}  // namespace aspect::compress
