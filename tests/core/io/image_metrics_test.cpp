#include "aspect/io/image_metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace aspect::io {
namespace {

// Colours are set by their sRGB encoding, the space the metrics work in.
void setEncoded(ImageRGBA& image, int x, int y, float r, float g, float b, float alpha = 1.0f) {
  float* p = image.at(x, y);
  p[0] = srgbToLinear(r);
  p[1] = srgbToLinear(g);
  p[2] = srgbToLinear(b);
  p[3] = alpha;
}

ImageRGBA uniform(int w, int h, float encoded, float alpha = 1.0f) {
  ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) setEncoded(image, x, y, encoded, encoded, encoded, alpha);
  return image;
}

// Smooth structure with some detail, opaque.
ImageRGBA pattern(int w, int h) {
  ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float r = 0.5f + 0.4f * std::sin(0.31f * float(x)) * std::cos(0.17f * float(y));
      const float g = 0.3f + 0.6f * float(x + y) / float(w + h);
      const float b = 0.5f + 0.3f * std::sin(0.05f * float(x * y));
      setEncoded(image, x, y, r, g, b);
    }
  }
  return image;
}

// The image plus Gaussian noise of the given sigma in encoded space (alpha kept).
ImageRGBA noisy(const ImageRGBA& image, float sigma, unsigned seed) {
  ImageRGBA out = image;
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      float* p = out.at(x, y);
      for (int c = 0; c < 3; ++c)
        p[c] = srgbToLinear(std::clamp(linearToSrgb(p[c]) + noise(rng), 0.0f, 1.0f));
    }
  }
  return out;
}

// Garbage that would wreck any metric: huge, negative, NaN and random colours.
void scribble(ImageRGBA& image, int x, int y, unsigned seed) {
  std::mt19937 rng(seed + 977u * unsigned(x) + 31u * unsigned(y));
  std::uniform_real_distribution<float> u(-2.0f, 50.0f);
  float* p = image.at(x, y);
  p[0] = u(rng);
  p[1] = (x + y) % 3 == 0 ? std::numeric_limits<float>::quiet_NaN() : u(rng);
  p[2] = u(rng);
}

// SSIM of identical windows is 1 up to rounding (the compiler may fuse the products differently in
// the numerator and the denominator).
constexpr double kRounding = 1e-12;

ImageComparison compare(const ImageRGBA& a, const ImageRGBA& b, const CompareOptions& o = {}) {
  Expected<ImageComparison> r = compareImages(a, b, o);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : ImageComparison{};
}

// A direct 2-D masked SSIM, written independently of the separable one under test: for every
// counted pixel, Gaussian-weighted statistics over the counted pixels of its 11 x 11 window.
double referenceSsim(const ImageRGBA& a, const ImageRGBA& b, const std::vector<bool>& counted) {
  auto luma = [](const ImageRGBA& im, int x, int y) {
    const float* p = im.at(x, y);
    double l = 0;
    const double weights[3] = {0.2126, 0.7152, 0.0722};
    for (int c = 0; c < 3; ++c)
      l += weights[c] * std::clamp(double(linearToSrgb(std::clamp(p[c], 0.0f, 1.0f))), 0.0, 1.0);
    return l;
  };
  const int w = a.width, h = a.height;
  double sum = 0;
  int n = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!counted[size_t(y) * w + x]) continue;
      double sw = 0, sa = 0, sb = 0;
      for (int dy = -5; dy <= 5; ++dy) {
        for (int dx = -5; dx <= 5; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h || !counted[size_t(v) * w + u]) continue;
          const double k = std::exp(-(dx * dx + dy * dy) / 4.5);
          sw += k;
          sa += k * luma(a, u, v);
          sb += k * luma(b, u, v);
        }
      }
      const double ma = sa / sw, mb = sb / sw;
      double va = 0, vb = 0, cab = 0;
      for (int dy = -5; dy <= 5; ++dy) {
        for (int dx = -5; dx <= 5; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h || !counted[size_t(v) * w + u]) continue;
          const double k = std::exp(-(dx * dx + dy * dy) / 4.5) / sw;
          const double da = luma(a, u, v) - ma, db = luma(b, u, v) - mb;
          va += k * da * da;
          vb += k * db * db;
          cab += k * da * db;
        }
      }
      const double c1 = 1e-4, c2 = 9e-4;
      sum += (2 * ma * mb + c1) * (2 * cab + c2) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
      ++n;
    }
  }
  return sum / n;
}

TEST(ImageMetrics, IdenticalImagesArePerfect) {
  const ImageRGBA a = pattern(64, 48);
  const ImageComparison r = compare(a, a);
  EXPECT_EQ(r.pixels, 64 * 48);
  EXPECT_EQ(r.rmse, 0.0);
  EXPECT_TRUE(std::isinf(r.psnr) && r.psnr > 0) << r.psnr;
  EXPECT_NEAR(r.ssim, 1.0, kRounding);
}

TEST(ImageMetrics, ConstantOffsetGivesTheExactPsnr) {
  // 0.25 against 0.5 on every channel: rmse 0.25, PSNR 20 log10(4).
  const ImageComparison all = compare(uniform(40, 30, 0.25f), uniform(40, 30, 0.5f));
  EXPECT_NEAR(all.rmse, 0.25, 1e-6);
  EXPECT_NEAR(all.psnr, 20.0 * std::log10(4.0), 1e-4);
  // An offset of 0.1 on red only: rmse 0.1 / sqrt(3).
  ImageRGBA a(16, 16), b(16, 16);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      setEncoded(a, x, y, 0.4f, 0.7f, 0.2f);
      setEncoded(b, x, y, 0.5f, 0.7f, 0.2f);
    }
  }
  const ImageComparison red = compare(a, b);
  EXPECT_NEAR(red.rmse, 0.1 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(red.psnr, 20.0 + 10.0 * std::log10(3.0), 1e-4);
}

TEST(ImageMetrics, ColoursAreComparedAsDisplayed) {
  // Linear values above 1 display as white, below 0 as black: no difference shows.
  ImageRGBA a = uniform(8, 8, 1.0f), b = uniform(8, 8, 1.0f);
  ImageRGBA c = uniform(8, 8, 0.0f), d = uniform(8, 8, 0.0f);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      for (int ch = 0; ch < 3; ++ch) {
        b.at(x, y)[ch] = 7.5f;
        d.at(x, y)[ch] = -3.0f;
      }
    }
  }
  EXPECT_EQ(compare(a, b).rmse, 0.0);
  EXPECT_EQ(compare(c, d).rmse, 0.0);
  // Black against white is the largest error there is.
  EXPECT_NEAR(compare(a, c).psnr, 0.0, 1e-5);
}

TEST(ImageMetrics, UncoveredPixelsAreIgnored) {
  const int w = 50, h = 40;
  ImageRGBA a = pattern(w, h), b = pattern(w, h);
  // The left half is uncovered in a, a band is uncovered in b only; garbage under both.
  long expected = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool aCovered = x >= 20;
      const bool bCovered = y < 10 || y >= 15;
      if (!aCovered) {
        a.at(x, y)[3] = 0.0f;
        scribble(a, x, y, 1);
        scribble(b, x, y, 2);
      }
      if (!bCovered) {
        b.at(x, y)[3] = 0.2f;
        scribble(b, x, y, 3);
      }
      expected += aCovered && bCovered;
    }
  }
  const ImageComparison r = compare(a, b);
  EXPECT_EQ(r.pixels, expected);
  EXPECT_TRUE(std::isinf(r.psnr)) << r.psnr;
  // SSIM windows reach across the silhouette, yet see only covered pixels.
  EXPECT_NEAR(r.ssim, 1.0, kRounding);
  // The threshold decides: at 0.1, b's band (alpha 0.2) counts, and its garbage shows.
  CompareOptions low;
  low.coverageThreshold = 0.1f;
  const ImageComparison lowered = compare(a, b, low);
  EXPECT_EQ(lowered.pixels, 30L * h);
  EXPECT_LT(lowered.psnr, 30.0);
  EXPECT_LT(lowered.ssim, 0.9);
}

TEST(ImageMetrics, MarginExcludesPixelsNearTheSilhouette) {
  // A covered 20 x 20 square inside a 40 x 40 picture; b differs in the square's outer two rings.
  const int w = 40, h = 40, lo = 10, hi = 30;
  ImageRGBA a = pattern(w, h), b = pattern(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool inside = x >= lo && x < hi && y >= lo && y < hi;
      if (!inside) {
        a.at(x, y)[3] = b.at(x, y)[3] = 0.0f;
        continue;
      }
      const int ring = std::min({x - lo, hi - 1 - x, y - lo, hi - 1 - y});
      if (ring < 2) setEncoded(b, x, y, 1.0f, 0.0f, 1.0f);
    }
  }
  EXPECT_EQ(compare(a, b).pixels, 400);
  EXPECT_LT(compare(a, b).psnr, 20.0);
  CompareOptions one;
  one.silhouetteMargin = 1;
  EXPECT_EQ(compare(a, b, one).pixels, 18 * 18);
  EXPECT_LT(compare(a, b, one).psnr, 20.0);  // the second ring is still in
  CompareOptions two;
  two.silhouetteMargin = 2;
  const ImageComparison r = compare(a, b, two);
  EXPECT_EQ(r.pixels, 16 * 16);
  EXPECT_TRUE(std::isinf(r.psnr)) << r.psnr;
  EXPECT_NEAR(r.ssim, 1.0, kRounding);
}

TEST(ImageMetrics, MarginIsASquareAndTheBorderIsNoSilhouette) {
  ImageRGBA a = pattern(20, 20);
  CompareOptions o;
  o.silhouetteMargin = 2;
  EXPECT_EQ(compare(a, a, o).pixels, 400);  // fully covered: the border excludes nothing
  // One uncovered pixel in the middle removes a 5 x 5 square (itself included).
  ImageRGBA b = a;
  b.at(10, 10)[3] = 0.0f;
  EXPECT_EQ(compare(a, b, o).pixels, 400 - 25);
  // Near a corner, the square is clipped by the image: [0, 3] x [0, 3].
  ImageRGBA c = a;
  c.at(1, 1)[3] = 0.0f;
  EXPECT_EQ(compare(c, a, o).pixels, 400 - 16);
  // A margin larger than the picture leaves nothing, and says so.
  o.silhouetteMargin = 1000;
  Expected<ImageComparison> none = compareImages(a, b, o);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no pixels to compare"), std::string::npos);
}

TEST(ImageMetrics, MaskSelectsByItsFirstChannel) {
  const int w = 30, h = 20;
  ImageRGBA a = pattern(w, h), b = pattern(w, h);
  ImageRGBA mask(w, h);
  long expected = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool in = (x / 5 + y / 5) % 2 == 0;  // a checkerboard
      float* m = mask.at(x, y);
      m[0] = in ? 0.5f : 0.49f;
      m[1] = m[2] = m[3] = in ? 0.0f : 1.0f;  // other channels do not matter
      if (!in) scribble(b, x, y, 4);
      expected += in;
    }
  }
  CompareOptions o;
  o.mask = &mask;
  const ImageComparison r = compare(a, b, o);
  EXPECT_EQ(r.pixels, expected);
  EXPECT_TRUE(std::isinf(r.psnr)) << r.psnr;
  EXPECT_NEAR(r.ssim, 1.0, kRounding);
  EXPECT_LT(compare(a, b).psnr, 20.0);  // without the mask the garbage counts
}

TEST(ImageMetrics, SsimOfUniformImagesIsTheLuminanceTerm) {
  // No structure: variances vanish and SSIM is (2 mu_a mu_b + C1) / (mu_a^2 + mu_b^2 + C1).
  const double ma = 0.3, mb = 0.6, c1 = 1e-4;
  const ImageComparison r = compare(uniform(24, 24, float(ma)), uniform(24, 24, float(mb)));
  EXPECT_NEAR(r.ssim, (2 * ma * mb + c1) / (ma * ma + mb * mb + c1), 1e-6);
  // A single pixel too: its window holds only itself.
  const ImageComparison one = compare(uniform(1, 1, float(ma)), uniform(1, 1, float(mb)));
  EXPECT_NEAR(one.ssim, r.ssim, 1e-6);
  EXPECT_EQ(one.pixels, 1);
}

TEST(ImageMetrics, SsimFallsWithNoise) {
  const ImageRGBA a = pattern(80, 60);
  double previousSsim = 1.0, previousPsnr = std::numeric_limits<double>::infinity();
  for (float sigma : {0.01f, 0.03f, 0.1f, 0.3f}) {
    const ImageComparison r = compare(a, noisy(a, sigma, 7));
    EXPECT_LT(r.ssim, previousSsim) << sigma;
    EXPECT_LT(r.psnr, previousPsnr) << sigma;
    EXPECT_GT(r.ssim, -1.0);
    previousSsim = r.ssim;
    previousPsnr = r.psnr;
  }
  EXPECT_LT(previousSsim, 0.5);
}

TEST(ImageMetrics, SsimIsSymmetricAndSeesStructureNotJustError) {
  const ImageRGBA a = pattern(60, 60);
  const ImageRGBA b = noisy(a, 0.028f, 11);
  EXPECT_NEAR(compare(a, b).ssim, compare(b, a).ssim, kRounding);
  EXPECT_DOUBLE_EQ(compare(a, b).psnr, compare(b, a).psnr);
  // A 5% darkening and noise of about the same RMSE (31 dB): SSIM minds the noise far more.
  ImageRGBA shifted = a;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      float* p = shifted.at(x, y);
      for (int c = 0; c < 3; ++c) p[c] = srgbToLinear(linearToSrgb(p[c]) * 0.95f);
    }
  }
  const ImageComparison shift = compare(a, shifted), noise = compare(a, b);
  EXPECT_NEAR(shift.psnr, noise.psnr, 1.0);
  EXPECT_GT(shift.ssim, 0.99);
  EXPECT_LT(noise.ssim, 0.9);
}

TEST(ImageMetrics, MaskedSsimMatchesADirectComputation) {
  // Random images with an irregular counted region (coverage, mask and margin together).
  const int w = 37, h = 29;
  ImageRGBA a = pattern(w, h);
  ImageRGBA b = noisy(a, 0.08f, 5);
  ImageRGBA mask(w, h);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double dx = x - 18, dy = y - 14;
      if (dx * dx + dy * dy > 13.0 * 13.0) {
        a.at(x, y)[3] = 0.0f;
        scribble(a, x, y, 8);
      }
      mask.at(x, y)[0] = u(rng) < 0.8f ? 1.0f : 0.0f;
    }
  }
  CompareOptions o;
  o.mask = &mask;
  o.silhouetteMargin = 1;
  std::vector<bool> counted(size_t(w) * h, false);
  long n = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      bool ok = mask.at(x, y)[0] >= 0.5f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (x + dx >= 0 && y + dy >= 0 && x + dx < w && y + dy < h)
            ok = ok && a.at(x + dx, y + dy)[3] >= 0.5f;
      counted[size_t(y) * w + x] = ok;
      n += ok;
    }
  }
  const ImageComparison r = compare(a, b, o);
  EXPECT_EQ(r.pixels, n);
  EXPECT_NEAR(r.ssim, referenceSsim(a, b, counted), 1e-9);
  EXPECT_LT(r.ssim, 0.95);
}

TEST(ImageMetrics, RefusesWhatCannotBeCompared) {
  Expected<ImageComparison> sizes = compareImages(ImageRGBA(640, 480), ImageRGBA(320, 240));
  ASSERT_FALSE(sizes.ok());
  EXPECT_EQ(sizes.error().message, "images differ in size: 640x480 and 320x240");

  const ImageRGBA a = pattern(16, 8);
  const ImageRGBA smallMask(8, 8);
  CompareOptions masked;
  masked.mask = &smallMask;
  Expected<ImageComparison> mask = compareImages(a, a, masked);
  ASSERT_FALSE(mask.ok());
  EXPECT_EQ(mask.error().message, "mask is 8x8, the images are 16x8");

  // All transparent: nothing to compare.
  Expected<ImageComparison> empty = compareImages(ImageRGBA(16, 8), ImageRGBA(16, 8));
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message,
            "no pixels to compare: none is covered (alpha >= 0.5) in both images");
  EXPECT_FALSE(compareImages(ImageRGBA(), ImageRGBA()).ok());
  // A mask that excludes everything.
  const ImageRGBA black(16, 8);
  masked.mask = &black;
  Expected<ImageComparison> none = compareImages(a, a, masked);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("inside the mask"), std::string::npos);

  CompareOptions negative;
  negative.silhouetteMargin = -1;
  Expected<ImageComparison> margin = compareImages(a, a, negative);
  ASSERT_FALSE(margin.ok());
  EXPECT_NE(margin.error().message.find("margin"), std::string::npos);
}

}  // namespace
}  // namespace aspect::io
