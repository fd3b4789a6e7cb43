#pragma once
// The wavelet representation of the emitted-light function (seed section 7.1): each chart's evenly
// resampled function, a 4D array over (s, t, u, v), transformed by a separable 4D wavelet, its
// negligible coefficients dropped and the rest quantized.
//
// The even resampling is the image representation's grid (n x n chart cells, each an m x m square
// of directions in the cell's own local frame, filled from the samples and by LWR: section 5), so
// the wavelet is built from a bake and decodes back into one, which looks values up as the image
// representation does. The seed measured a 4D Haar wavelet and saw its block artifacts (Figure 14);
// its proposed fix (section 9), a smooth wavelet, is the CDF 5/3 (LeGall) wavelet here. Both are
// written as lifting steps, normalized so that a coefficient's size is its share of the squared
// error (nearly so for CDF 5/3, exactly for Haar), which makes one quantizer step right for every
// subband. Lifting takes any length, so n and m need not be powers of two; ends are extended
// symmetrically. Written here because no packaged library does a 4D transform.
//
// Values are transformed sRGB-encoded, the way pictures are compared and pages stored, so a step
// costs as much in the darks as in the lights.
//
// Stored form (serialize/parse): "ASPW", the version and the size of the rest, then the rest
// deflated (zlib): the wavelet, the step (a little-endian float), chart and page counts; page
// sizes; per chart its layout (ChartLayout), its empty cells and its kept coefficients as gaps
// between their indices and quantized values, each a variable-length integer.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "aspect/compress/image_representation.h"
#include "aspect/util/expected.h"
#include "aspect/util/progress.h"

namespace aspect::compress {

enum class Wavelet { Haar, Cdf53 };
const char* waveletName(Wavelet wavelet);  // "haar", "cdf53"

struct WaveletOptions {
  Wavelet wavelet = Wavelet::Cdf53;
  // The quantizer step, in sRGB units (0 to 1): coefficients are rounded to multiples of it, and
  // those smaller than one step (the negligible ones) are dropped.
  double step = 0.016;
};

struct WaveletStats {
  long coefficients = 0;  // in all charts, each colour channel counted
  long kept = 0;          // of them, not dropped
  size_t bytes = 0;       // the stored form
  double seconds = 0.0;   // the transform, and the stored form's deflate to measure `bytes`
};

class WaveletRepresentation {
 public:
  // The transform of every chart of `image`, in parallel. Fails if `progress` cancelled
  // ("cancelled") or the layout is past checkLayout's bounds. The step is held to [1e-6, 1].
  static Expected<WaveletRepresentation> compress(const ImageRepresentation& image,
                                                  const WaveletOptions& options = {},
                                                  const ProgressCallback& progress = {},
                                                  WaveletStats* stats = nullptr);

  // The image representation the kept coefficients give back (the inverse transform).
  ImageRepresentation decode() const;

  // The same pixels without an atlas, for a reader that has only the stored form and the
  // number of charts it must have (an exported asset's: asset/gltf_import.h): the layout, each
  // chart's empty cells and the pages (RGB, linear, row-major, top row first), checked as
  // parse() checks them, and refused before anything is decoded when the pages are more or
  // larger than `limits` or would not fit in memory.
  struct PageLimits {
    int pages = 2048;
    int width = ImageRepresentation::kMaxPageSide, height = ImageRepresentation::kMaxPageSide;
  };
  struct Pages {
    std::vector<ChartLayout> charts;
    std::vector<std::pair<int, int>> pageSizes;
    std::vector<std::vector<uint32_t>> emptyCells;
    std::vector<std::vector<float>> pages;
  };
  static Expected<Pages> decodePages(std::string_view bytes, int chartCount,
                                     const std::string& name, const PageLimits& limits);
  static Expected<Pages> decodePages(std::string_view bytes, int chartCount,
                                     const std::string& name) {
    return decodePages(bytes, chartCount, name, PageLimits());
  }

  std::string serialize() const;
  // The stored form, checked against the atlas it must be over (the same as its bake's); errors
  // name `name`. The atlas must outlive the result.
  static Expected<WaveletRepresentation> parse(std::string_view bytes, const manifold::Atlas& atlas,
                                               const std::string& name);

  Wavelet wavelet() const { return wavelet_; }
  double step() const { return step_; }
  long keptCount() const;
  long coefficientCount() const;

 private:
  struct ChartCoefficients {
    // Indices into the chart's 4D array (cy, cx, j, i, the last fastest) times 3 channels,
    // ascending, and their values in steps.
    std::vector<uint32_t> index;
    std::vector<int32_t> value;
  };
  WaveletRepresentation() = default;
  static Expected<WaveletRepresentation> parseForCharts(std::string_view bytes, int chartCount,
                                                        const std::string& name);
  std::vector<std::vector<float>> decodePixels() const;

  const manifold::Atlas* atlas_ = nullptr;
  Wavelet wavelet_ = Wavelet::Cdf53;
  double step_ = 0.0;
  std::vector<ChartLayout> charts_;
  std::vector<std::pair<int, int>> pageSizes_;
  std::vector<std::vector<uint32_t>> emptyCells_;
  std::vector<ChartCoefficients> coefficients_;
};

}  // namespace aspect::compress
