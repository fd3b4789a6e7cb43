#pragma once
// Every image in and out goes through OpenImageIO. In memory, images are linear-light float RGBA;
// 8-bit files (PNG, JPEG) are sRGB and converted once, here, at the edge.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "aspect/util/expected.h"

namespace aspect::io {

struct ImageRGBA {
  int width = 0, height = 0;
  // Linear RGBA, row-major, top row first; alpha straight (not premultiplied).
  std::vector<float> pixels;

  ImageRGBA() = default;
  ImageRGBA(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h) * 4, 0.0f) {}
  float* at(int x, int y) { return pixels.data() + (size_t(y) * width + x) * 4; }
  const float* at(int x, int y) const { return pixels.data() + (size_t(y) * width + x) * 4; }
};

struct WriteOptions {
  int jpegQuality = 90;  // 1 to 100
  // JPEG halves the chroma resolution (4:2:0) unless told not to (4:4:4), for images whose
  // neighbouring pixels are unrelated (atlases of small tiles).
  bool jpegSubsampleChroma = true;
};

// Writes by extension: .png/.jpg/.jpeg/.tif 8-bit sRGB (JPEG drops alpha), .exr half float linear
// (zip). Written to a temporary and renamed, so a failure leaves nothing behind.
// 8-bit files keep alpha straight (colour under alpha 0 survives); EXR stores colour premultiplied,
// as OpenEXR defines, and readImage divides it out again (colour under alpha 0 reads as 0).
Status writeImage(const ImageRGBA& image, const std::filesystem::path& path,
                  const WriteOptions& options = {});

// The bytes of a PNG or JPEG file (`extension` ".png", ".jpg" or ".jpeg") of the image, as
// writeImage would write them, made in memory (assets that embed their images).
Expected<std::string> encodeImage(const ImageRGBA& image, std::string_view extension,
                                  const WriteOptions& options = {});
// readImage of a file's bytes held in memory (an asset's embedded image); errors name `name`.
Expected<ImageRGBA> decodeImage(std::string_view bytes, const std::string& name);
// Reads PNG, JPEG, TIFF, OpenEXR, Radiance HDR, BMP and PNM files through OpenImageIO, recognised
// by their content whatever the extension; other files are refused. 8-bit and 16-bit integer data
// is taken as sRGB and decoded to linear; float data is taken as linear. Grey becomes RGB; missing
// alpha becomes 1. Errors name the file and the reason (no such file, not an image, truncated).
Expected<ImageRGBA> readImage(const std::filesystem::path& path);

// sRGB transfer functions (exact piecewise curve).
float srgbToLinear(float v);
float linearToSrgb(float v);

}  // namespace aspect::io
