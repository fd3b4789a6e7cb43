#include "aspect/compress/wavelet_representation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>

#include <zlib.h>

#include "aspect/io/image_io.h"
#include "aspect/util/check.h"
#include "aspect/util/memory.h"

namespace aspect::compress {
namespace {

constexpr char kMagic[4] = {'A', 'S', 'P', 'W'};
constexpr uint32_t kVersion = 1;
const float kSqrt2 = std::sqrt(2.0f);

// One lifting level along a line of `length` (> 1) values `stride` apart: the low-pass half
// first, then the high-pass half.
void forwardLine(float* data, int length, int stride, Wavelet wavelet, std::vector<float>& x,
                 std::vector<float>& d) {
  x.resize(size_t(length));
  for (int k = 0; k < length; ++k) x[size_t(k)] = data[size_t(k) * stride];
  const int highs = length / 2, lows = length - highs;
  d.resize(size_t(highs));
  auto high = [&](int k) { return d[size_t(std::clamp(k, 0, highs - 1))]; };
  if (wavelet == Wavelet::Haar) {
    for (int k = 0; k < highs; ++k) d[k] = x[2 * k + 1] - x[2 * k];
    for (int k = 0; k < lows; ++k) x[k] = x[2 * k] + (k < highs ? 0.5f * d[k] : 0.0f);
  } else {
    // CDF 5/3: predict each odd value from its even neighbours, then update the evens so the
    // low-pass half keeps the mean; ends mirrored (x[L] = x[L - 2], d[-1] = d[0]).
    for (int k = 0; k < highs; ++k) {
      const float right = 2 * k + 2 < length ? x[2 * k + 2] : x[2 * k];
      d[k] = x[2 * k + 1] - 0.5f * (x[2 * k] + right);
    }
    for (int k = 0; k < lows; ++k) x[k] = x[2 * k] + 0.25f * (high(k - 1) + high(k));
  }
  for (int k = 0; k < lows; ++k) data[size_t(k) * stride] = x[k] * kSqrt2;
  for (int k = 0; k < highs; ++k) data[size_t(lows + k) * stride] = d[k] / kSqrt2;
}

void inverseLine(float* data, int length, int stride, Wavelet wavelet, std::vector<float>& x,
                 std::vector<float>& d) {
  const int highs = length / 2, lows = length - highs;
  x.resize(size_t(length));
  d.resize(size_t(highs));
  for (int k = 0; k < highs; ++k) d[k] = data[size_t(lows + k) * stride] * kSqrt2;
  auto high = [&](int k) { return d[size_t(std::clamp(k, 0, highs - 1))]; };
  if (wavelet == Wavelet::Haar) {
    for (int k = 0; k < lows; ++k) {
      const float s = data[size_t(k) * stride] / kSqrt2;
      x[2 * k] = s - (k < highs ? 0.5f * d[k] : 0.0f);
    }
    for (int k = 0; k < highs; ++k) x[2 * k + 1] = x[2 * k] + d[k];
  } else {
    for (int k = 0; k < lows; ++k)
      x[2 * k] = data[size_t(k) * stride] / kSqrt2 - 0.25f * (high(k - 1) + high(k));
    for (int k = 0; k < highs; ++k) {
      const float right = 2 * k + 2 < length ? x[2 * k + 2] : x[2 * k];
      x[2 * k + 1] = d[k] + 0.5f * (x[2 * k] + right);
    }
  }
  for (int k = 0; k < length; ++k) data[size_t(k) * stride] = x[size_t(k)];
}

// A chart's 4D array: axes (cy, cx, j, i), the last fastest.
struct Shape {
  std::array<int, 4> size;
  std::array<size_t, 4> stride;
  explicit Shape(const ChartLayout& L) {
    size = {L.cells, L.cells, L.directions, L.directions};
    stride = {size_t(L.cells) * L.directions * L.directions, size_t(L.directions) * L.directions,
              size_t(L.directions), 1};
  }
  size_t count() const { return stride[0] * size_t(size[0]); }
};

// Applies `line` to every line along `axis` in the box [0, box) of the array.
template <class Line>
void forEachLine(const Shape& shape, const std::array<int, 4>& box, int axis, const Line& line) {
  std::array<int, 4> extent = box;
  extent[size_t(axis)] = 1;
  for (int a = 0; a < extent[0]; ++a)
    for (int b = 0; b < extent[1]; ++b)
      for (int c = 0; c < extent[2]; ++c)
        for (int e = 0; e < extent[3]; ++e)
          line(a * shape.stride[0] + b * shape.stride[1] + c * shape.stride[2] +
               e * shape.stride[3]);
}

// The boxes of the multi-level transform: each level transforms every axis longer than 1 over the
// low-pass box of the level before, until the box is one value.
std::vector<std::array<int, 4>> levelBoxes(const Shape& shape) {
  std::vector<std::array<int, 4>> boxes;
  std::array<int, 4> box = shape.size;
  while (std::any_of(box.begin(), box.end(), [](int s) { return s > 1; })) {
    boxes.push_back(box);
    for (int& s : box) s = (s + 1) / 2;
  }
  return boxes;
}

void transform(std::vector<float>& data, const Shape& shape, Wavelet wavelet, bool inverse) {
  std::vector<float> x, d;
  const auto boxes = levelBoxes(shape);
  auto level = [&](const std::array<int, 4>& box) {
    for (int step = 0; step < 4; ++step) {
      const int axis = inverse ? 3 - step : step;
      const int length = box[size_t(axis)];
      if (length <= 1) continue;
      const int stride = int(shape.stride[size_t(axis)]);
      forEachLine(shape, box, axis, [&](size_t start) {
        (inverse ? inverseLine : forwardLine)(data.data() + start, length, stride, wavelet, x, d);
      });
    }
  };
  if (inverse)
    for (auto it = boxes.rbegin(); it != boxes.rend(); ++it) level(*it);
  else
    for (const auto& box : boxes) level(box);
}

// The norms of an axis's 1D synthesis functions, exactly, at the axis's own length (short axes
// are mostly ends, where mirroring changes them): norms[l][p] is the norm of what a unit
// coefficient at p after levels 0 to l (l = the level count: after all of them) becomes when
// those levels are inverted. `lengths` are the axis's box lengths, level by level.
std::vector<std::vector<double>> axisNorms(Wavelet wavelet, const std::vector<int>& lengths,
                                           int length) {
  const int levels = int(lengths.size());
  std::vector<std::vector<double>> norms(size_t(levels) + 1);
  std::vector<float> line(static_cast<size_t>(length)), x, d;
  for (int l = 0; l <= levels; ++l) {
    const int positions = l < levels ? lengths[size_t(l)] : 1;
    norms[size_t(l)].assign(size_t(positions), 1.0);
    for (int p = 0; p < positions; ++p) {
      std::fill(line.begin(), line.end(), 0.0f);
      line[size_t(p)] = 1.0f;
      for (int t = std::min(l, levels - 1); t >= 0; --t)
        if (lengths[size_t(t)] > 1) inverseLine(line.data(), lengths[size_t(t)], 1, wavelet, x, d);
      double sum = 0.0;
      for (float v : line) sum += double(v) * v;
      norms[size_t(l)][size_t(p)] = std::sqrt(sum);
    }
  }
  return norms;
}

// Each coefficient's synthesis norm. The transform is separable, so the function a coefficient
// stands for is a product of 1D functions: one of the detail of level l (the first level where
// it lies in some axis's high half) is, along every axis, the inverse of levels l to 0 of a unit
// at its position. A coefficient's size times its norm is its share of the squared error, so
// quantizing that spends one step alike in every subband.
std::vector<float> coefficientWeights(const Shape& shape, Wavelet wavelet) {
  const auto boxes = levelBoxes(shape);
  const int levels = int(boxes.size());
  std::array<std::vector<int>, 4> highAt;  // per axis and position: its level, or `levels`
  std::array<std::vector<std::vector<double>>, 4> norms;
  for (size_t a = 0; a < 4; ++a) {
    highAt[a].assign(size_t(shape.size[a]), levels);
    std::vector<int> lengths;
    for (int t = 0; t < levels; ++t) {
      const int length = boxes[size_t(t)][a];
      lengths.push_back(length);
      if (length <= 1) continue;
      for (int p = (length + 1) / 2; p < length; ++p) highAt[a][size_t(p)] = t;
    }
    // The two cell axes are alike, and so are the two direction axes.
    norms[a] = a % 2 == 1 ? norms[a - 1] : axisNorms(wavelet, lengths, shape.size[a]);
  }
  std::vector<float> weights(shape.count());
  std::array<int, 4> p{};
  for (p[0] = 0; p[0] < shape.size[0]; ++p[0])
    for (p[1] = 0; p[1] < shape.size[1]; ++p[1])
      for (p[2] = 0; p[2] < shape.size[2]; ++p[2])
        for (p[3] = 0; p[3] < shape.size[3]; ++p[3]) {
          int level = levels;
          for (size_t a = 0; a < 4; ++a) level = std::min(level, highAt[a][size_t(p[a])]);
          double w = 1.0;
          for (size_t a = 0; a < 4; ++a) w *= norms[a][size_t(level)][size_t(p[a])];
          weights[p[0] * shape.stride[0] + p[1] * shape.stride[1] + p[2] * shape.stride[2] +
                  size_t(p[3])] = float(w);
        }
  return weights;
}

// The chart's tile as three arrays (one per channel) of sRGB values in the 4D order; the pixels of
// empty cells take the mean of the others, so the edge of the unseen part costs no coefficients.
std::array<std::vector<float>, 3> tileValues(const ImageRepresentation& image, int chart) {
  const ChartLayout& L = image.chart(chart);
  const Shape shape(L);
  std::array<std::vector<float>, 3> values;
  for (auto& v : values) v.assign(shape.count(), 0.0f);
  const int n = L.cells, m = L.directions;
  Vec3 sum = Vec3::Zero();
  long seen = 0;
  std::vector<uint8_t> empty(shape.count(), 0);
  for (int cy = 0; cy < n; ++cy)
    for (int cx = 0; cx < n; ++cx) {
      const bool cellEmpty = image.cellEmpty(chart, cx, cy);
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
          const size_t at = cy * shape.stride[0] + cx * shape.stride[1] + j * shape.stride[2] + i;
          if (cellEmpty) {
            empty[at] = 1;
            continue;
          }
          const Vec3f p = image.pixel(chart, cx * m + i, cy * m + j);
          for (int c = 0; c < 3; ++c) {
            values[c][at] = io::linearToSrgb(std::max(p[c], 0.0f));
            sum[c] += values[c][at];
          }
          ++seen;
        }
    }
  if (seen > 0)
    for (size_t at = 0; at < shape.count(); ++at)
      if (empty[at])
        for (int c = 0; c < 3; ++c) values[c][at] = float(sum[c] / double(seen));
  return values;
}

// Variable-length integers (7 bits a byte, the high bit saying more follow), signed ones zigzagged.
void putVarint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(char(uint8_t(v) | 0x80));
    v >>= 7;
  }
  out.push_back(char(uint8_t(v)));
}
void putSigned(std::string& out, int64_t v) {
  putVarint(out, (uint64_t(v) << 1) ^ uint64_t(v >> 63));
}
void putFloat(std::string& out, float v) {
  char bytes[4];
  std::memcpy(bytes, &v, 4);
  out.append(bytes, 4);
}

struct Reader {
  std::string_view bytes;
  size_t at = 0;
  bool failed = false;
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (at >= bytes.size()) break;
      const uint8_t b = uint8_t(bytes[at++]);
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    failed = true;
    return 0;
  }
  int64_t signedVarint() {
    const uint64_t z = varint();
    return int64_t(z >> 1) ^ -int64_t(z & 1);
  }
  // An integer in [lo, hi]; anything else fails the read.
  int64_t integer(int64_t lo, int64_t hi) {
    const uint64_t v = varint();
    if (v > uint64_t(hi) || int64_t(v) < lo) failed = true;
    return failed ? lo : int64_t(v);
  }
  float real() {
    if (at + 4 > bytes.size()) {
      failed = true;
      return 0.0f;
    }
    float v;
    std::memcpy(&v, bytes.data() + at, 4);
    at += 4;
    return v;
  }
};

}  // namespace

const char* waveletName(Wavelet wavelet) {
  return wavelet == Wavelet::Haar ? "haar" : "cdf53";
}

Expected<WaveletRepresentation> WaveletRepresentation::compress(const ImageRepresentation& image,
                                                                const WaveletOptions& options,
                                                                const ProgressCallback& progress,
                                                                WaveletStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  WaveletRepresentation w;
  w.atlas_ = &image.atlas();
  w.wavelet_ = options.wavelet;
  // A step the stored form keeps (a float in (0, 1]).
  w.step_ = float(std::clamp(std::isfinite(options.step) ? options.step : 1.0, 1e-6, 1.0));
  const int charts = image.chartCount();
  for (int c = 0; c < charts; ++c) w.charts_.push_back(image.chart(c));
  for (int p = 0; p < image.pageCount(); ++p)
    w.pageSizes_.push_back({image.pageWidth(p), image.pageHeight(p)});
  w.emptyCells_.resize(size_t(charts));
  w.coefficients_.resize(size_t(charts));
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progressMutex;
  int reported = 0;
  const float step = float(w.step_);
  // A layout the stored form cannot hold (a bake with very many cells) is refused here, not
  // when it is read back.
  if (Status s = ImageRepresentation::checkLayout(
          image.atlas(), w.charts_, w.pageSizes_,
          std::vector<std::vector<uint32_t>>(size_t(image.chartCount())));
      !s.ok())
    return Error{"the wavelet representation cannot hold this layout: " + s.error().message};
  tbb::parallel_for(0, charts, [&](int c) {
    if (cancelled.load()) return;
    const ChartLayout& L = w.charts_[size_t(c)];
    if (L.cells > 0) {
      w.emptyCells_[size_t(c)] = image.emptyCells(c);
      const Shape shape(L);
      auto values = tileValues(image, c);
      for (auto& v : values) transform(v, shape, options.wavelet, false);
      const std::vector<float> weights = coefficientWeights(shape, options.wavelet);
      ChartCoefficients& out = w.coefficients_[size_t(c)];
      // A dead-zone quantizer: |value| below one step is dropped, the rest kept in whole steps
      // (and decoded at the middle of their step).
      for (size_t at = 0; at < shape.count(); ++at)
        for (int ch = 0; ch < 3; ++ch) {
          const float v = values[size_t(ch)][at] * weights[at];
          const int32_t q = int32_t(std::min(std::fabs(v) / step, 1e9f));
          if (q == 0) continue;
          out.index.push_back(uint32_t(at * 3 + size_t(ch)));
          out.value.push_back(v < 0 ? -q : q);
        }
    }
    const int finished = ++done;
    if (progress && (finished % 64 == 0 || finished == charts)) {
      // One report at a time, never going back (ProgressCallback's contract), though the
      // charts finish on several threads.
      std::lock_guard lock(progressMutex);
      reported = std::max(reported, finished);
      if (!progress(double(reported) / charts)) cancelled = true;
    }
  });
  if (cancelled.load()) return Error{"cancelled"};
  if (stats) {
    stats->coefficients = w.coefficientCount();
    stats->kept = w.keptCount();
    stats->bytes = w.serialize().size();
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return w;
}

long WaveletRepresentation::keptCount() const {
  long sum = 0;
  for (const ChartCoefficients& c : coefficients_) sum += long(c.index.size());
  return sum;
}

long WaveletRepresentation::coefficientCount() const {
  long sum = 0;
  for (const ChartLayout& L : charts_) sum += long(Shape(L).count()) * 3;
  return sum;
}

ImageRepresentation WaveletRepresentation::decode() const {
  auto rep =
      ImageRepresentation::assemble(*atlas_, charts_, pageSizes_, decodePixels(), emptyCells_);
  // parse() and compress() checked the layout assemble checks, so this cannot fail.
  ASPECT_CHECK_MSG(rep.ok(), "a wavelet's layout must assemble: " + rep.error().message);
  return std::move(*rep);
}

Expected<WaveletRepresentation::Pages> WaveletRepresentation::decodePages(
    std::string_view bytes, int chartCount, const std::string& name, const PageLimits& limits) {
  auto w = parseForCharts(bytes, chartCount, name);
  if (!w) return w.error();
  if (w->pageSizes_.empty() || int(w->pageSizes_.size()) > limits.pages)
    return Error{name + ": it holds " + std::to_string(w->pageSizes_.size()) +
                 " pages, where 1 to " + std::to_string(limits.pages) + " are allowed"};
  for (size_t p = 0; p < w->pageSizes_.size(); ++p)
    if (w->pageSizes_[p].first > limits.width || w->pageSizes_[p].second > limits.height)
      return Error{
          name + ": page " + std::to_string(p) + " is " + std::to_string(w->pageSizes_[p].first) +
          " x " + std::to_string(w->pageSizes_[p].second) + ", larger than the " +
          std::to_string(limits.width) + " x " + std::to_string(limits.height) + " allowed"};
  // A few coefficients can stand for a large layout (a flat colour keeps one a chart), so a
  // small file may ask for gigabytes of pages: refused, with both figures, unless they fit (the
  // pages, RGB, and a reader's RGBA copy of them).
  double pagePixels = 0.0;
  for (auto [width, height] : w->pageSizes_) pagePixels += double(width) * height;
  const double need = pagePixels * (3 + 4) * sizeof(float);
  if (const size_t can = allocatableBytes(); need > double(can))
    return Error{name + ": its pages would need about " + formatBytes(need) + ", more than the " +
                 formatBytes(double(can)) +
                 " this process can allocate; refused before allocating"};
  Pages out;
  out.pages = w->decodePixels();
  out.charts = std::move(w->charts_);
  out.pageSizes = std::move(w->pageSizes_);
  out.emptyCells = std::move(w->emptyCells_);
  return out;
}

std::vector<std::vector<float>> WaveletRepresentation::decodePixels() const {
  std::vector<std::vector<float>> pages;
  for (auto [w, h] : pageSizes_) pages.emplace_back(size_t(w) * h * 3, 0.0f);
  tbb::parallel_for(0, int(charts_.size()), [&](int c) {
    const ChartLayout& L = charts_[size_t(c)];
    if (L.cells == 0) return;
    const Shape shape(L);
    std::array<std::vector<float>, 3> values;
    for (auto& v : values) v.assign(shape.count(), 0.0f);
    const ChartCoefficients& in = coefficients_[size_t(c)];
    const std::vector<float> weights = coefficientWeights(shape, wavelet_);
    for (size_t k = 0; k < in.index.size(); ++k) {
      const int32_t q = in.value[k];
      const size_t at = in.index[k] / 3;
      values[in.index[k] % 3][at] =
          float((q < 0 ? -1.0 : 1.0) * (std::abs(double(q)) + 0.5) * step_ / weights[at]);
    }
    for (auto& v : values) transform(v, shape, wavelet_, true);
    const int n = L.cells, m = L.directions, width = pageSizes_[size_t(L.page)].first;
    float* page = pages[size_t(L.page)].data();
    for (int cy = 0; cy < n; ++cy)
      for (int cx = 0; cx < n; ++cx)
        for (int j = 0; j < m; ++j)
          for (int i = 0; i < m; ++i) {
            const size_t at = cy * shape.stride[0] + cx * shape.stride[1] + j * shape.stride[2] + i;
            float* p = page + (size_t(L.y + cy * m + j) * width + L.x + cx * m + i) * 3;
            for (int ch = 0; ch < 3; ++ch) {
              const float v = values[size_t(ch)][at];
              p[ch] = std::isfinite(v) ? io::srgbToLinear(std::max(v, 0.0f)) : 0.0f;
            }
          }
  });
  return pages;
}

std::string WaveletRepresentation::serialize() const {
  std::string out;
  putVarint(out, wavelet_ == Wavelet::Haar ? 0 : 1);
  putFloat(out, float(step_));
  putVarint(out, charts_.size());
  putVarint(out, pageSizes_.size());
  for (auto [w, h] : pageSizes_) {
    putVarint(out, uint64_t(w));
    putVarint(out, uint64_t(h));
  }
  for (size_t c = 0; c < charts_.size(); ++c) {
    const ChartLayout& L = charts_[c];
    putVarint(out, uint64_t(L.cells));
    if (L.cells == 0) continue;
    putVarint(out, uint64_t(L.directions));
    putFloat(out, L.radius);
    putVarint(out, uint64_t(L.page));
    putVarint(out, uint64_t(L.x));
    putVarint(out, uint64_t(L.y));
    putVarint(out, emptyCells_[c].size());
    int64_t previous = -1;
    for (uint32_t e : emptyCells_[c]) {
      putVarint(out, uint64_t(int64_t(e) - previous - 1));
      previous = e;
    }
    const ChartCoefficients& k = coefficients_[c];
    putVarint(out, k.index.size());
    previous = -1;
    for (size_t i = 0; i < k.index.size(); ++i) {
      putVarint(out, uint64_t(int64_t(k.index[i]) - previous - 1));
      putSigned(out, k.value[i]);
      previous = k.index[i];
    }
  }
  // The varints deflated (zlib): the gaps and small values repeat, which a varint alone does not
  // exploit.
  std::string stored(kMagic, 4);
  putVarint(stored, kVersion);
  putVarint(stored, out.size());
  uLongf size = compressBound(uLong(out.size()));
  std::string deflated(size, '\0');
  const int status = compress2(reinterpret_cast<Bytef*>(deflated.data()), &size,
                               reinterpret_cast<const Bytef*>(out.data()), uLong(out.size()), 9);
  ASPECT_CHECK_MSG(status == Z_OK, "zlib could not deflate a wavelet representation");
  deflated.resize(size);
  return stored + deflated;
}

Expected<WaveletRepresentation> WaveletRepresentation::parse(std::string_view bytes,
                                                             const manifold::Atlas& atlas,
                                                             const std::string& name) {
  auto w = parseForCharts(bytes, atlas.chartCount(), name);
  if (w) w->atlas_ = &atlas;
  return w;
}

Expected<WaveletRepresentation> WaveletRepresentation::parseForCharts(std::string_view bytes,
                                                                      int chartCount,
                                                                      const std::string& name) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    return Error{name + ": not an Aspect wavelet representation"};
  Reader header{bytes, 4};
  auto bad = [&](const std::string& what) { return Error{name + ": " + what}; };
  if (header.varint() != kVersion || header.failed) return bad("unknown version");
  // Deflate expands at most 1032 times; a larger size, or one past 1 GiB, is refused before
  // anything is allocated for it.
  const uint64_t size = header.varint();
  const size_t deflatedSize = bytes.size() - header.at;
  if (header.failed || size > (uint64_t(1) << 30) || size > 1032 * uint64_t(deflatedSize) + 64)
    return bad("damaged or truncated");
  std::string inflated(size, '\0');
  uLongf produced = uLongf(size);
  uLong consumed = uLong(deflatedSize);
  if (uncompress2(reinterpret_cast<Bytef*>(inflated.data()), &produced,
                  reinterpret_cast<const Bytef*>(bytes.data() + header.at), &consumed) != Z_OK ||
      produced != size || consumed != deflatedSize)
    return bad("damaged, truncated or followed by other bytes");
  const std::string_view body = inflated;
  Reader r{body, 0};
  WaveletRepresentation w;
  const int64_t wavelet = r.integer(0, 1);
  w.wavelet_ = wavelet == 0 ? Wavelet::Haar : Wavelet::Cdf53;
  const float step = r.real();
  if (r.failed || !(step > 0.0f && step <= 1.0f)) return bad("bad wavelet or step");
  w.step_ = step;
  const int64_t charts = r.integer(0, int64_t(chartCount));
  const int64_t pages = r.integer(0, int64_t(body.size()));
  if (r.failed || charts != chartCount)
    return bad("it has a different number of charts from the mesh's " + std::to_string(chartCount));
  for (int64_t p = 0; p < pages && !r.failed; ++p) {
    const int width = int(r.integer(1, ImageRepresentation::kMaxPageSide));
    const int height = int(r.integer(1, ImageRepresentation::kMaxPageSide));
    w.pageSizes_.push_back({width, height});
  }
  long pagePixels = 0, pixels = 0;
  for (auto [width, height] : w.pageSizes_) pagePixels += long(width) * height;
  // Bounds on what decode() allocates (checkLayout checks them again, with the rest).
  if (r.failed || pagePixels > ImageRepresentation::kMaxPagePixels) return bad("bad page sizes");
  w.charts_.resize(size_t(charts));
  w.emptyCells_.resize(size_t(charts));
  w.coefficients_.resize(size_t(charts));
  for (int64_t c = 0; c < charts && !r.failed; ++c) {
    ChartLayout& L = w.charts_[size_t(c)];
    L.cells = int(r.integer(0, 1024));
    if (L.cells == 0) continue;
    L.directions = int(r.integer(1, 1024));
    L.radius = r.real();
    L.page = int(r.integer(0, pages > 0 ? pages - 1 : 0));
    L.x = int(r.integer(0, ImageRepresentation::kMaxPageSide));
    L.y = int(r.integer(0, ImageRepresentation::kMaxPageSide));
    pixels += long(L.tileSize()) * L.tileSize();
    if (pixels > ImageRepresentation::kMaxPixels) r.failed = true;
    if (r.failed) break;
    const int64_t cells = int64_t(L.cells) * L.cells;
    const int64_t empties = r.integer(0, cells);
    int64_t previous = -1;
    for (int64_t e = 0; e < empties && !r.failed; ++e) {
      previous += 1 + r.integer(0, cells);
      if (previous >= cells) r.failed = true;
      w.emptyCells_[size_t(c)].push_back(uint32_t(previous));
    }
    const int64_t count = int64_t(Shape(L).count()) * 3;
    // Each coefficient takes at least two bytes, so a count the rest cannot hold is refused
    // before anything is allocated for it.
    const int64_t kept = r.integer(0, std::min<int64_t>(count, int64_t(body.size() - r.at) / 2));
    ChartCoefficients& k = w.coefficients_[size_t(c)];
    previous = -1;
    for (int64_t i = 0; i < kept && !r.failed; ++i) {
      previous += 1 + r.integer(0, count);
      const int64_t value = r.signedVarint();
      if (previous >= count || value == 0 || value > (1 << 30) || value < -(1 << 30))
        r.failed = true;
      k.index.push_back(uint32_t(previous));
      k.value.push_back(int32_t(value));
    }
  }
  if (r.failed) return bad("damaged or truncated");
  if (r.at != body.size()) return bad("trailing bytes after the coefficients");
  if (Status s =
          ImageRepresentation::checkLayout(chartCount, w.charts_, w.pageSizes_, w.emptyCells_);
      !s.ok())
    return bad(s.error().message);
  return w;
}

}  // namespace aspect::compress
