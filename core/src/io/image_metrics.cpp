#include "aspect/io/image_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "aspect/util/check.h"

namespace aspect::io {
namespace {

// Wang et al. 2004: 11 x 11 Gaussian window, sigma 1.5, K1 = 0.01, K2 = 0.03 with peak L = 1.
constexpr int kRadius = 5;
constexpr int kTaps = 2 * kRadius + 1;
constexpr double kSigma = 1.5;
constexpr double kC1 = 0.01 * 0.01;
constexpr double kC2 = 0.03 * 0.03;

std::string sizeOf(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// sRGB-encoded and clamped to [0, 1], as a viewer shows it; NaN compares as 0 (black).
double displayed(float linear) {
  const float v = linear > 0.0f ? std::min(linear, 1.0f) : 0.0f;
  return std::clamp(double(linearToSrgb(v)), 0.0, 1.0);
}

// Which pixels count: covered by both, inside the mask, and clear of any uncovered pixel by the
// margin. The margin test counts uncovered pixels in the square with a summed-area table, so its
// cost does not grow with the margin.
std::vector<uint8_t> countedPixels(const ImageRGBA& a, const ImageRGBA& b,
                                   const CompareOptions& options) {
  const int w = a.width, h = a.height;
  const size_t n = size_t(w) * size_t(h);
  std::vector<uint8_t> covered(n);
  for (size_t i = 0; i < n; ++i) {
    covered[i] = a.pixels[4 * i + 3] >= options.coverageThreshold &&
                 b.pixels[4 * i + 3] >= options.coverageThreshold;
  }
  std::vector<uint8_t> counted = covered;
  if (options.mask) {
    for (size_t i = 0; i < n; ++i) counted[i] &= options.mask->pixels[4 * i] >= 0.5f;
  }
  const int64_t m = options.silhouetteMargin;
  if (m > 0) {
    // sat[(y + 1) * (w + 1) + (x + 1)] = uncovered pixels in [0, x] x [0, y].
    const size_t stride = size_t(w) + 1;
    std::vector<uint32_t> sat(stride * (size_t(h) + 1), 0);
    for (int y = 0; y < h; ++y) {
      uint32_t row = 0;
      for (int x = 0; x < w; ++x) {
        row += covered[size_t(y) * w + x] ? 0 : 1;
        sat[(y + 1) * stride + x + 1] = sat[y * stride + x + 1] + row;
      }
    }
    for (int y = 0; y < h; ++y) {
      // The image border is not a silhouette: the square is clipped to the image.
      const size_t y0 = size_t(std::max<int64_t>(0, y - m));
      const size_t y1 = size_t(std::min<int64_t>(h - 1, y + m)) + 1;
      for (int x = 0; x < w; ++x) {
        uint8_t& c = counted[size_t(y) * w + x];
        if (!c) continue;
        const size_t x0 = size_t(std::max<int64_t>(0, x - m));
        const size_t x1 = size_t(std::min<int64_t>(w - 1, x + m)) + 1;
        // Unsigned wrap-around cancels: the true count is never negative.
        const uint32_t uncovered = sat[y1 * stride + x1] - sat[y0 * stride + x1] -
                                   sat[y1 * stride + x0] + sat[y0 * stride + x0];
        if (uncovered > 0) c = 0;
      }
    }
  }
  return counted;
}

// Gaussian-weighted sums over the counted pixels of a window: weight, first and second moments.
struct Moments {
  double w = 0, a = 0, b = 0, aa = 0, bb = 0, ab = 0;
  void add(double k, const Moments& o) {
    w += k * o.w;
    a += k * o.a;
    b += k * o.b;
    aa += k * o.aa;
    bb += k * o.bb;
    ab += k * o.ab;
  }
};

// Mean SSIM over counted pixels. Uncounted pixels (and pixels beyond the border) take no part in
// the local statistics: each window's weights are renormalised over its counted pixels, so the
// background never leaks into a pixel's score. The Gaussian is separable and the mask is a factor
// of every moment, so a horizontal pass per row into a ring of kTaps rows, then a vertical pass,
// gives exactly the 2-D masked sums.
double meanSsim(const std::vector<double>& lumaA, const std::vector<double>& lumaB,
                const std::vector<uint8_t>& counted, int w, int h) {
  std::array<double, kTaps> g;
  for (int i = 0; i < kTaps; ++i) {
    const double d = i - kRadius;
    g[i] = std::exp(-d * d / (2 * kSigma * kSigma));
  }
  std::vector<Moments> ring(size_t(kTaps) * w);
  auto horizontal = [&](int y) {
    Moments* out = ring.data() + size_t(y % kTaps) * w;
    const size_t row = size_t(y) * w;
    for (int x = 0; x < w; ++x) {
      Moments s;
      for (int i = std::max(0, kRadius - x); i < kTaps && x + i - kRadius < w; ++i) {
        const size_t p = row + size_t(x + i - kRadius);
        if (!counted[p]) continue;
        const double a = lumaA[p], b = lumaB[p];
        s.add(g[i], Moments{1, a, b, a * a, b * b, a * b});
      }
      out[x] = s;
    }
  };
  for (int y = 0; y < std::min(kRadius, h); ++y) horizontal(y);
  double sum = 0;
  long count = 0;
  for (int y = 0; y < h; ++y) {
    if (y + kRadius < h) horizontal(y + kRadius);
    for (int x = 0; x < w; ++x) {
      if (!counted[size_t(y) * w + x]) continue;
      Moments s;
      for (int i = std::max(0, kRadius - y); i < kTaps && y + i - kRadius < h; ++i)
        s.add(g[i], ring[size_t((y + i - kRadius) % kTaps) * w + x]);
      // s.w >= 1: the pixel itself is counted, with weight g[kRadius]^2 = 1.
      const double muA = s.a / s.w, muB = s.b / s.w;
      // Not clamped at 0: rounding may leave them a hair negative, far below C2, and leaving
      // them alone keeps identical windows at exactly 1.
      const double varA = s.aa / s.w - muA * muA;
      const double varB = s.bb / s.w - muB * muB;
      const double cov = s.ab / s.w - muA * muB;
      sum += ((2 * muA * muB + kC1) * (2 * cov + kC2)) /
             ((muA * muA + muB * muB + kC1) * (varA + varB + kC2));
      ++count;
    }
  }
  return sum / double(count);
}

}  // namespace

Expected<ImageComparison> compareImages(const ImageRGBA& a, const ImageRGBA& b,
                                        const CompareOptions& options) {
  if (a.width != b.width || a.height != b.height) {
    return Error{"images differ in size: " + sizeOf(a.width, a.height) + " and " +
                 sizeOf(b.width, b.height)};
  }
  if (options.mask && (options.mask->width != a.width || options.mask->height != a.height)) {
    return Error{"mask is " + sizeOf(options.mask->width, options.mask->height) +
                 ", the images are " + sizeOf(a.width, a.height)};
  }
  if (options.silhouetteMargin < 0) {
    return Error{"silhouette margin must not be negative (got " +
                 std::to_string(options.silhouetteMargin) + ")"};
  }
  const int w = a.width, h = a.height;
  const size_t n = size_t(std::max(w, 0)) * size_t(std::max(h, 0));
  ASPECT_CHECK_EQ(a.pixels.size(), 4 * n);
  ASPECT_CHECK_EQ(b.pixels.size(), 4 * n);
  if (options.mask) ASPECT_CHECK_EQ(options.mask->pixels.size(), 4 * n);

  const std::vector<uint8_t> counted = countedPixels(a, b, options);
  ImageComparison result;
  for (uint8_t c : counted) result.pixels += c;
  if (result.pixels == 0) {
    char threshold[32];
    std::snprintf(threshold, sizeof threshold, "%g", double(options.coverageThreshold));
    std::string why = "no pixels to compare: none is covered (alpha >= " + std::string(threshold) +
                      ") in both images";
    if (options.mask) why += " and inside the mask";
    if (options.silhouetteMargin > 0)
      why += " and " + std::to_string(options.silhouetteMargin) + " px from every uncovered pixel";
    return Error{why};
  }

  std::vector<double> lumaA(n, 0.0), lumaB(n, 0.0);
  double squaredError = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!counted[i]) continue;
    std::array<double, 3> ca, cb;
    for (int c = 0; c < 3; ++c) {
      ca[c] = displayed(a.pixels[4 * i + c]);
      cb[c] = displayed(b.pixels[4 * i + c]);
      squaredError += (ca[c] - cb[c]) * (ca[c] - cb[c]);
    }
    // Rec. 709 weights on the encoded values (luma, not luminance), as SSIM is usually reported.
    lumaA[i] = 0.2126 * ca[0] + 0.7152 * ca[1] + 0.0722 * ca[2];
    lumaB[i] = 0.2126 * cb[0] + 0.7152 * cb[1] + 0.0722 * cb[2];
  }
  result.rmse = std::sqrt(squaredError / (3.0 * double(result.pixels)));
  result.psnr =
      result.rmse > 0 ? -20.0 * std::log10(result.rmse) : std::numeric_limits<double>::infinity();
  result.ssim = meanSsim(lumaA, lumaB, counted, w, h);
  return result;
}

}  // namespace aspect::io
