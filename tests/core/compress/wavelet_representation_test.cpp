#include "aspect/compress/wavelet_representation.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <fstream>

#include "aspect/capture/snapshot.h"
#include "aspect/io/image_io.h"
#include "aspect/util/memory.h"
#include "test_scene.h"

namespace aspect::compress {
namespace {

// Smooth colour and hatching in image space, different in every view.
io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(11.0 * u + seed + 5.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(9.0 * v * (1 + 0.1 * seed)));
      p[2] = float(0.5 + 0.3 * std::sin(0.6 * (x + 2 * y) + seed));
      p[3] = 1.0f;
    }
  return image;
}

// A bake of three patterned views of the cube, at n and m that are not powers of two (lifting
// takes any length).
struct Baked {
  test::SurfaceScene s{"cube.obj"};
  samples::SampleStore store{*s.atlas};
  std::optional<ImageRepresentation> image;
  explicit Baked(int cells = 5, int directions = 7) {
    for (int i = 0; i < 3; ++i) {
      auto captured = capture::captureSnapshot(
          *s.atlas, *s.scene, test::orbitCamera(s, -50 + 50 * i, 25, 80, 60),
          patternImage(80, 60, i), samples::SourceId(i + 1), "view");
      EXPECT_TRUE(captured.ok());
      EXPECT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
    }
    const reconstruct::Reconstructor lwr(store);
    BakeOptions options;
    options.layout.fixedCells = cells;
    options.layout.fixedDirections = directions;
    image = ImageRepresentation::bake(lwr, options);
  }
};

// The RMS difference of two representations' pixels, sRGB-encoded, and the largest.
std::pair<double, double> pixelError(const ImageRepresentation& a, const ImageRepresentation& b) {
  double sum = 0.0, largest = 0.0;
  long count = 0;
  for (int c = 0; c < a.chartCount(); ++c) {
    const ChartLayout& L = a.chart(c);
    EXPECT_EQ(L.cells, b.chart(c).cells);
    for (int cy = 0; cy < L.cells; ++cy)
      for (int cx = 0; cx < L.cells; ++cx) {
        if (a.cellEmpty(c, cx, cy)) continue;
        for (int j = 0; j < L.directions; ++j)
          for (int i = 0; i < L.directions; ++i) {
            const int px = cx * L.directions + i, py = cy * L.directions + j;
            for (int ch = 0; ch < 3; ++ch) {
              const double e = io::linearToSrgb(a.pixel(c, px, py)[ch]) -
                               io::linearToSrgb(b.pixel(c, px, py)[ch]);
              sum += e * e;
              largest = std::max(largest, std::abs(e));
              ++count;
            }
          }
      }
  }
  return {std::sqrt(sum / std::max(count, 1L)), largest};
}

TEST(WaveletRepresentation, BothWaveletsInvertExactlyWhenNothingIsDropped) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  for (Wavelet wavelet : {Wavelet::Haar, Wavelet::Cdf53}) {
    WaveletOptions options;
    options.wavelet = wavelet;
    options.step = 1e-6;
    WaveletStats stats;
    const auto w = WaveletRepresentation::compress(*baked.image, options, {}, &stats);
    ASSERT_TRUE(w);
    EXPECT_EQ(stats.coefficients, baked.image->pixelCount() * 3);
    const auto [rms, largest] = pixelError(*baked.image, w->decode());
    EXPECT_LT(largest, 1e-4) << waveletName(wavelet);
  }
}

TEST(WaveletRepresentation, ALargerStepKeepsFewerCoefficientsAndErrsLessThanAStep) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  for (Wavelet wavelet : {Wavelet::Haar, Wavelet::Cdf53}) {
    long previousKept = std::numeric_limits<long>::max();
    size_t previousBytes = std::numeric_limits<size_t>::max();
    for (double step : {0.001, 0.004, 0.016, 0.064}) {
      WaveletOptions options;
      options.wavelet = wavelet;
      options.step = step;
      WaveletStats stats;
      const auto w = WaveletRepresentation::compress(*baked.image, options, {}, &stats);
      ASSERT_TRUE(w);
      EXPECT_LT(stats.kept, previousKept) << waveletName(wavelet) << " step " << step;
      EXPECT_LT(stats.bytes, previousBytes);
      EXPECT_EQ(stats.bytes, w->serialize().size());
      previousKept = stats.kept;
      previousBytes = stats.bytes;
      // Dropping and rounding coefficients of a (nearly) orthonormal transform costs about what
      // it drops: at most a step per pixel, in the RMS.
      const auto [rms, largest] = pixelError(*baked.image, w->decode());
      EXPECT_LT(rms, step) << waveletName(wavelet) << " step " << step;
      EXPECT_GT(rms, 0.0);
    }
  }
}

// The seed's proposed fix for Haar's blocks (section 9): on a smooth function the smooth wavelet
// keeps fewer bytes for the same error (its prediction is exact for linear pieces, where Haar's
// steps are not). The function: a bake's layout with pixels smooth in all four coordinates.
TEST(WaveletRepresentation, OnASmoothFunctionTheSmoothWaveletBeatsHaar) {
  Baked baked(16, 8);
  ASSERT_TRUE(baked.image);
  const ImageRepresentation& layout = *baked.image;
  std::vector<ChartLayout> charts;
  std::vector<std::pair<int, int>> sizes;
  std::vector<std::vector<float>> pages;
  std::vector<std::vector<uint32_t>> empty;
  for (int p = 0; p < layout.pageCount(); ++p) {
    sizes.push_back({layout.pageWidth(p), layout.pageHeight(p)});
    pages.emplace_back(size_t(layout.pageWidth(p)) * layout.pageHeight(p) * 3, 0.0f);
  }
  for (int c = 0; c < layout.chartCount(); ++c) {
    const ChartLayout& L = layout.chart(c);
    charts.push_back(L);
    empty.push_back(layout.emptyCells(c));
    const int n = L.cells, m = L.directions;
    for (int py = 0; py < L.tileSize(); ++py)
      for (int px = 0; px < L.tileSize(); ++px) {
        const double s = double(px / m) / n, t = double(py / m) / n;
        const double u = double(px % m) / m, v = double(py % m) / m;
        float* out =
            &pages[size_t(L.page)]
                  [(size_t(L.y + py) * sizes[size_t(L.page)].first + size_t(L.x + px)) * 3];
        out[0] = float(io::srgbToLinear(float(0.5 + 0.3 * std::sin(2.0 * s + u + c))));
        out[1] = float(io::srgbToLinear(float(0.4 + 0.2 * s * t + 0.2 * v)));
        out[2] = float(io::srgbToLinear(float(0.3 + 0.1 * std::cos(3.0 * t - 2.0 * u * v))));
      }
  }
  auto smooth = ImageRepresentation::assemble(*baked.s.atlas, charts, sizes, pages, empty);
  ASSERT_TRUE(smooth.ok()) << smooth.error().message;
  for (double step : {0.002, 0.01}) {
    WaveletOptions haar, cdf;
    haar.wavelet = Wavelet::Haar;
    cdf.wavelet = Wavelet::Cdf53;
    haar.step = cdf.step = step;
    WaveletStats haarStats, cdfStats;
    const auto h = WaveletRepresentation::compress(*smooth, haar, {}, &haarStats);
    const auto d = WaveletRepresentation::compress(*smooth, cdf, {}, &cdfStats);
    ASSERT_TRUE(h && d);
    EXPECT_LT(double(cdfStats.bytes), 0.8 * double(haarStats.bytes)) << "step " << step;
    EXPECT_LT(pixelError(*smooth, d->decode()).first, pixelError(*smooth, h->decode()).first)
        << "step " << step;
  }
}

TEST(WaveletRepresentation, TheStoredFormReadsBackToTheSamePixels) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  WaveletOptions options;
  options.wavelet = Wavelet::Haar;
  options.step = 0.01;
  const auto w = WaveletRepresentation::compress(*baked.image, options);
  ASSERT_TRUE(w);
  const std::string bytes = w->serialize();
  auto back = WaveletRepresentation::parse(bytes, *baked.s.atlas, "cube.wavelet");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->wavelet(), Wavelet::Haar);
  EXPECT_EQ(back->keptCount(), w->keptCount());
  EXPECT_EQ(back->serialize(), bytes);
  const ImageRepresentation a = w->decode(), b = back->decode();
  for (int p = 0; p < a.pageCount(); ++p) EXPECT_EQ(a.page(p), b.page(p));
}

TEST(WaveletRepresentation, DamagedOrForeignBytesAreRefusedWithTheirName) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  const auto w = WaveletRepresentation::compress(*baked.image);
  ASSERT_TRUE(w);
  const std::string bytes = w->serialize();
  auto refused = [&](std::string_view damaged, const manifold::Atlas& atlas) {
    auto r = WaveletRepresentation::parse(damaged, atlas, "cube.wavelet");
    if (r.ok()) return false;
    EXPECT_NE(r.error().message.find("cube.wavelet"), std::string::npos) << r.error().message;
    return true;
  };
  EXPECT_TRUE(refused("", *baked.s.atlas));
  EXPECT_TRUE(refused("ASPX" + bytes.substr(4), *baked.s.atlas));
  for (size_t cut : {size_t(5), bytes.size() / 2, bytes.size() - 1})
    EXPECT_TRUE(refused(std::string_view(bytes).substr(0, cut), *baked.s.atlas)) << cut;
  EXPECT_TRUE(refused(bytes + "x", *baked.s.atlas));
  // Another mesh's atlas: a different number of charts.
  test::SurfaceScene fish("fish.obj");
  EXPECT_TRUE(refused(bytes, *fish.atlas));
}

// A reader without the atlas (an exported asset's) decodes the pages decode() gives.
TEST(WaveletRepresentation, PagesDecodedWithoutTheAtlasAreDecodesOwn) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  const auto w = WaveletRepresentation::compress(*baked.image);
  ASSERT_TRUE(w);
  const std::string bytes = w->serialize();
  const int charts = baked.s.atlas->chartCount();
  auto pages = WaveletRepresentation::decodePages(bytes, charts, "cube.wavelet");
  ASSERT_TRUE(pages.ok()) << pages.error().message;
  const ImageRepresentation decoded = w->decode();
  ASSERT_EQ(int(pages->pages.size()), decoded.pageCount());
  for (int p = 0; p < decoded.pageCount(); ++p) {
    EXPECT_EQ(pages->pageSizes[size_t(p)],
              std::make_pair(decoded.pageWidth(p), decoded.pageHeight(p)));
    EXPECT_EQ(pages->pages[size_t(p)], decoded.page(p));
  }
  for (int c = 0; c < charts; ++c) {
    const ChartLayout &got = pages->charts[size_t(c)], &want = decoded.chart(c);
    EXPECT_EQ(got.cells, want.cells);
    if (want.cells == 0) continue;
    EXPECT_EQ(got.directions, want.directions);
    EXPECT_EQ(got.radius, want.radius);
    EXPECT_EQ(got.page, want.page);
    EXPECT_EQ(got.x, want.x);
    EXPECT_EQ(got.y, want.y);
    EXPECT_EQ(pages->emptyCells[size_t(c)], decoded.emptyCells(c));
  }
  auto refused = WaveletRepresentation::decodePages(bytes, charts + 1, "cube.wavelet");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("different number of charts"), std::string::npos)
      << refused.error().message;
  WaveletRepresentation::PageLimits small;
  small.width = decoded.pageWidth(0) - 1;
  refused = WaveletRepresentation::decodePages(bytes, charts, "cube.wavelet", small);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("larger than the"), std::string::npos)
      << refused.error().message;
  small = {};
  small.pages = decoded.pageCount() - 1;
  refused = WaveletRepresentation::decodePages(bytes, charts, "cube.wavelet", small);
  EXPECT_FALSE(refused.ok());
}

// A stored form of a few hundred bytes may describe gigabytes of pages (no coefficients kept):
// refused before allocating when they would not fit.
TEST(WaveletRepresentation, PagesThatWouldNotFitAreRefusedBeforeAllocating) {
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_AS, &saved), 0);
  if (saved.rlim_cur != RLIM_INFINITY) GTEST_SKIP() << "already limited";
  // One 8192 x 8192 tile (1024 cells of 8 x 8 directions) on a 16384 x 16384 page: 7.5 GB for
  // the pages and a reader's copy.
  constexpr int kCharts = 3;
  std::string body;
  auto varintTo = [](std::string& out, uint64_t v) {
    for (; v >= 0x80; v >>= 7) out.push_back(char(uint8_t(v) | 0x80));
    out.push_back(char(v));
  };
  auto varint = [&](uint64_t v) { varintTo(body, v); };
  auto real = [&](float v) { body.append(reinterpret_cast<const char*>(&v), 4); };
  varint(1);
  real(0.016f);
  varint(kCharts);
  varint(1);
  varint(16384);
  varint(16384);
  varint(1024), varint(8), real(1.0f), varint(0), varint(0), varint(0), varint(0), varint(0);
  for (int c = 1; c < kCharts; ++c) varint(0);
  uLongf size = compressBound(uLong(body.size()));
  std::string deflated(size, '\0');
  ASSERT_EQ(compress2(reinterpret_cast<Bytef*>(deflated.data()), &size,
                      reinterpret_cast<const Bytef*>(body.data()), uLong(body.size()), 9),
            Z_OK);
  deflated.resize(size);
  std::string stored = "ASPW";
  varintTo(stored, 1);
  varintTo(stored, body.size());
  stored += deflated;
  ASSERT_LT(stored.size(), 100u);

  rlimit tight = saved;
  std::ifstream statm("/proc/self/statm");
  size_t mappedPages = 0;
  statm >> mappedPages;
  tight.rlim_cur = rlim_t(mappedPages * size_t(::sysconf(_SC_PAGESIZE)) + (size_t(1) << 30));
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &tight), 0);
  auto refused = WaveletRepresentation::decodePages(stored, kCharts, "huge.wavelet");
  ASSERT_EQ(::setrlimit(RLIMIT_AS, &saved), 0);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("huge.wavelet: its pages would need about 7.5 GB"),
            std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("refused before allocating"), std::string::npos);
}

// What a stored form (a wavelet's, a layout file's) may ask of assemble(): tiles that overlap
// (a decode writes them in parallel) and more pixels than the bounds are refused by name.
TEST(WaveletRepresentation, LayoutsWithOverlappingOrTooManyTilesAreRefused) {
  Baked baked;
  ASSERT_TRUE(baked.image);
  const ImageRepresentation& image = *baked.image;
  std::vector<ChartLayout> charts;
  std::vector<std::pair<int, int>> sizes;
  std::vector<std::vector<uint32_t>> empty(size_t(image.chartCount()));
  for (int c = 0; c < image.chartCount(); ++c) charts.push_back(image.chart(c));
  for (int p = 0; p < image.pageCount(); ++p)
    sizes.push_back({image.pageWidth(p), image.pageHeight(p)});
  ASSERT_TRUE(ImageRepresentation::checkLayout(*baked.s.atlas, charts, sizes, empty).ok());
  std::vector<int> tiled;
  for (int c = 0; c < image.chartCount(); ++c)
    if (charts[size_t(c)].cells > 0) tiled.push_back(c);
  ASSERT_GE(tiled.size(), 2u);
  std::vector<ChartLayout> overlapping = charts;
  ChartLayout& moved = overlapping[size_t(tiled[1])];
  moved.page = charts[size_t(tiled[0])].page;
  moved.x = charts[size_t(tiled[0])].x;
  moved.y = charts[size_t(tiled[0])].y;
  const Status s = ImageRepresentation::checkLayout(*baked.s.atlas, overlapping, sizes, empty);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("overlaps"), std::string::npos) << s.error().message;
  // One tile as big as a page may be: past the pixel bound.
  std::vector<ChartLayout> huge = charts;
  huge[size_t(tiled[0])] = {1024, 16, 1.0f, 0, 0, 0};
  const std::vector<std::pair<int, int>> bigPage = {{16384, 16384}};
  for (ChartLayout& L : huge)
    if (&L != &huge[size_t(tiled[0])]) L = ChartLayout();
  const Status big = ImageRepresentation::checkLayout(*baked.s.atlas, huge, bigPage, empty);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("pixels"), std::string::npos) << big.error().message;
}

}  // namespace
}  // namespace aspect::compress
