#pragma once
// Image comparison for quality figures: PSNR and SSIM over the pixels both images cover.

#include "aspect/io/image_io.h"

namespace aspect::io {

struct CompareOptions {
  // A pixel counts when both images' alpha is at least this (coverage) ...
  float coverageThreshold = 0.5f;
  // ... and, if given, the mask's first channel is at least 0.5 (same size as the images) ...
  const ImageRGBA* mask = nullptr;
  // ... and no pixel within this many pixels (a square neighbourhood) is uncovered (below the
  // coverage threshold in either image): excludes silhouettes, where coverage antialiasing mixes in
  // the background. The image border is not a silhouette. Must not be negative.
  int silhouetteMargin = 0;
};

struct ImageComparison {
  long pixels = 0;    // pixels compared
  double rmse = 0.0;  // over sRGB-encoded RGB in [0, 1]
  double psnr = 0.0;  // dB, peak 1; +infinity when the images are identical there
  double ssim = 0.0;  // mean SSIM of sRGB luma (11 x 11 Gaussian window, sigma 1.5)
};

// Refuses images of different sizes, a mask of another size, a negative margin, and comparisons
// with no pixels. Colours are compared sRGB-encoded and clamped to [0, 1], as a viewer displays
// them (NaN as 0). SSIM follows Wang et al. 2004 (C1 = 0.01^2, C2 = 0.03^2) on Rec. 709 luma of
// the encoded values; each window's statistics use only the counted pixels in it, with the
// Gaussian weights renormalised over them (so the background and the image border never enter),
// and the mean is over the counted pixels.
Expected<ImageComparison> compareImages(const ImageRGBA& a, const ImageRGBA& b,
                                        const CompareOptions& options = {});

}  // namespace aspect::io
