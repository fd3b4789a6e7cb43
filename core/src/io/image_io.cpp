#include "aspect/io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/half.h>
#include <OpenImageIO/imageio.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <unistd.h>

#include "aspect/util/atomic_file.h"
#include "aspect/util/input_file.h"
#include "aspect/util/log.h"

namespace aspect::io {
namespace fs = std::filesystem;
namespace {

// Largest pixel count read or written: 2^30 pixels of RGBA float are 16 GiB already.
constexpr int64_t kMaxPixels = int64_t(1) << 30;
// Longest side read: OpenImageIO converts a file with a type per channel through a buffer of 160
// rows whatever is asked for, so a 455-byte OpenEXR 16,777,232 pixels wide and 12 high made it
// ask for 43 GB (found by fuzzing). 65,536 is past any scan (a 600 dpi A0 sheet is 28,000).
constexpr int64_t kMaxSide = 65536;
// Images are decoded in bands of about this many channel values (16 MiB of floats).
constexpr size_t kBandValues = size_t(4) << 20;
// ... and at most this many rows: a failed strip in a narrow TIFF is only reported (the read still
// succeeds), so a 1 KB file 16 pixels wide that claimed 65,535 rows was decoded whole (19 s under
// the sanitizers) before its first band could stop it.
constexpr size_t kMaxBandRows = 1024;

enum class FileKind { Png, Jpeg, Tiff, Exr, Unknown };

std::string lowercaseExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

FileKind kindOf(const fs::path& path) {
  const std::string ext = lowercaseExtension(path);
  if (ext == ".png") return FileKind::Png;
  if (ext == ".jpg" || ext == ".jpeg") return FileKind::Jpeg;
  if (ext == ".tif" || ext == ".tiff") return FileKind::Tiff;
  if (ext == ".exr") return FileKind::Exr;
  return FileKind::Unknown;
}

// One line, no trailing blanks: OIIO stacks several messages with newlines.
std::string trimmed(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out.push_back(c);
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out.empty() ? std::string("unknown reason") : out;
}

bool soundsTruncated(const std::string& message) {
  std::string lower = message;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return lower.find("premature end") != std::string::npos ||
         lower.find("end of file") != std::string::npos ||
         lower.find("truncat") != std::string::npos;
}

// A reader's message that data could not be read ("TIFFReadRawStrip failed reading line 1").
bool soundsFailed(const std::string& message) {
  std::string lower = message;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return lower.find("failed") != std::string::npos;
}

// OIIO reports errors against the temporary name; the user only knows the real one.
std::string mentionTarget(std::string message, const fs::path& temp, const fs::path& target) {
  const std::string from = temp.string();
  const std::string to = target.string();
  for (size_t at = message.find(from); at != std::string::npos;
       at = message.find(from, at + to.size())) {
    message.replace(at, from.size(), to);
  }
  return trimmed(message);
}

// Linear values at which the 8-bit sRGB code steps up: code k is chosen for
// thresholds[k-1] <= v < thresholds[k], which is round-to-nearest in sRGB space.
const std::array<float, 255>& encodeThresholds() {
  static const std::array<float, 255> thresholds = [] {
    std::array<float, 255> t{};
    for (int k = 0; k < 255; ++k) {
      const double s = (k + 0.5) / 255.0;
      t[size_t(k)] = float(s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return thresholds;
}

uint8_t encodeSrgb8(float linear) {
  if (!(linear > 0.0f)) return 0;  // also NaN
  const auto& t = encodeThresholds();
  return uint8_t(std::upper_bound(t.begin(), t.end(), linear) - t.begin());
}

uint8_t encodeUnit8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return uint8_t(std::lround(v * 255.0f));
}

Status validate(const ImageRGBA& image, const fs::path& path) {
  if (image.width <= 0 || image.height <= 0) {
    return Error{path.string() + ": cannot write an empty image (" + std::to_string(image.width) +
                 " x " + std::to_string(image.height) + ")"};
  }
  if (int64_t(image.width) * int64_t(image.height) > kMaxPixels) {
    return Error{path.string() + ": image too large to write (" + std::to_string(image.width) +
                 " x " + std::to_string(image.height) + ")"};
  }
  if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 4) {
    return Error{path.string() + ": image has " + std::to_string(image.pixels.size()) +
                 " floats, expected " + std::to_string(image.width) + " x " +
                 std::to_string(image.height) + " x 4"};
  }
  return {};
}

// Writes to `temp` (named `target` in messages), or into `memory` when given (`temp` then only
// names the format).
Status writeWithOiio(const ImageRGBA& image, FileKind kind, const fs::path& temp,
                     const fs::path& target, const WriteOptions& options,
                     OIIO::Filesystem::IOProxy* memory = nullptr) {
  const size_t count = size_t(image.width) * size_t(image.height);
  const int channels = kind == FileKind::Jpeg ? 3 : 4;
  OIIO::ImageSpec spec;
  std::vector<uint8_t> bytes;
  std::vector<half> halves;
  const void* data = nullptr;

  if (kind == FileKind::Exr) {
    // OpenEXR stores associated (premultiplied) alpha; in memory it is straight.
    spec = OIIO::ImageSpec(image.width, image.height, 4, OIIO::TypeDesc::HALF);
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    // OpenImageIO stamps an EXR with the time it was written unless told a date; the same pixels
    // must make the same bytes (a bake's pages are named and checked by their content's hash).
    spec.attribute("DateTime", "");
    halves.resize(count * 4);
    for (size_t i = 0; i < count; ++i) {
      const float* p = image.pixels.data() + i * 4;
      const float a = p[3];
      for (int c = 0; c < 3; ++c) halves[i * 4 + size_t(c)] = half(p[c] * a);
      halves[i * 4 + 3] = half(a);
    }
    data = halves.data();
  } else {
    spec = OIIO::ImageSpec(image.width, image.height, channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (kind == FileKind::Jpeg) {
      spec.attribute("Compression", "jpeg:" + std::to_string(options.jpegQuality));
      if (!options.jpegSubsampleChroma) spec.attribute("jpeg:subsampling", "4:4:4");
    } else {
      // Our alpha is straight; without this OIIO would un-premultiply it on the way out.
      spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    bytes.resize(count * size_t(channels));
    for (size_t i = 0; i < count; ++i) {
      const float* p = image.pixels.data() + i * 4;
      uint8_t* q = bytes.data() + i * size_t(channels);
      for (int c = 0; c < 3; ++c) q[c] = encodeSrgb8(p[c]);
      if (channels == 4) q[3] = encodeUnit8(p[3]);
    }
    data = bytes.data();
  }

  auto out = OIIO::ImageOutput::create(temp.string(), memory);
  if (!out) {
    return Error{target.string() +
                 ": cannot write image: " + mentionTarget(OIIO::geterror(), temp, target)};
  }
  auto failure = [&](const char* what) -> Status {
    return Error{target.string() + ": " + what + ": " +
                 mentionTarget(out->geterror(), temp, target)};
  };
  if (!out->open(temp.string(), spec)) return failure("cannot write image");
  if (!out->write_image(kind == FileKind::Exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8,
                        data)) {
    Status failed = failure("cannot write image data");
    out->close();
    return failed;
  }
  if (!out->close()) return failure("cannot finish writing image");
  return {};
}

bool isIntegerType(OIIO::TypeDesc type) {
  switch (type.basetype) {
    case OIIO::TypeDesc::UINT8:
    case OIIO::TypeDesc::INT8:
    case OIIO::TypeDesc::UINT16:
    case OIIO::TypeDesc::INT16:
    case OIIO::TypeDesc::UINT32:
    case OIIO::TypeDesc::INT32:
    case OIIO::TypeDesc::UINT64:
    case OIIO::TypeDesc::INT64:
      return true;
    default:
      return false;
  }
}

// Decoding tables for 8-bit and 16-bit codes.
const std::vector<float>& decodeTable(int bits) {
  static const std::vector<float> table8 = [] {
    std::vector<float> t(256);
    for (size_t k = 0; k < t.size(); ++k) t[k] = srgbToLinear(float(double(k) / 255.0));
    return t;
  }();
  static const std::vector<float> table16 = [] {
    std::vector<float> t(65536);
    for (size_t k = 0; k < t.size(); ++k) t[k] = srgbToLinear(float(double(k) / 65535.0));
    return t;
  }();
  return bits == 8 ? table8 : table16;
}

// PNG compresses with deflate, which packs at most 1032 bytes into one: a file too short to hold
// the rows its header announces even so is cut short (or lies). It is refused before the rows are
// allocated, once by pngProblem below and again by OpenImageIO. Says why, or nothing.
std::optional<std::string> pngTooShort(const fs::path& path, uint64_t fileSize) {
  // Signature (8), IHDR length and type (8), width, height (4 each), bit depth, colour type.
  unsigned char head[26] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  if (in.gcount() != std::streamsize(sizeof head) || std::memcmp(head + 12, "IHDR", 4) != 0)
    return std::nullopt;  // libpng says what is wrong
  auto big32 = [&](int at) {
    return uint64_t(head[at]) << 24 | uint64_t(head[at + 1]) << 16 | uint64_t(head[at + 2]) << 8 |
           uint64_t(head[at + 3]);
  };
  const uint64_t width = big32(16), height = big32(20), depth = head[24];
  const int channelsOf[7] = {1, 0, 3, 1, 2, 0, 4};  // by colour type
  const int channels = head[25] < 7 ? channelsOf[head[25]] : 0;
  if (width == 0 || height == 0 || depth == 0 || depth > 16 || channels == 0) return std::nullopt;
  // Each row is a filter byte and its samples; an interlaced image needs more, never less.
  const uint64_t rowBytes = 1 + (width * uint64_t(channels) * depth + 7) / 8;
  if (height > (uint64_t(1) << 62) / rowBytes) return std::nullopt;  // libpng refuses it
  constexpr uint64_t kDeflateMaxRatio = 1032;
  if (height * rowBytes <= kDeflateMaxRatio * fileSize) return std::nullopt;
  return std::to_string(fileSize) + " bytes cannot hold " + std::to_string(width) + " x " +
         std::to_string(height) + " pixels, however well compressed";
}

// libjpeg reports only the first warning of a file, so a JPEG with stray bytes before one marker
// and no image data at all decodes to its full claimed size without a word: 249 bytes claiming
// 61,671 x 3,155 pixels took 9.5 GB (the image fuzzer's tests/fuzz/regressions/image/
// jpeg-claims-194-megapixels). A Huffman-coded scan spends at least one bit on every 8 x 8 block of
// every component, so a file with fewer bits than its densest component has blocks is refused
// before decoding. An arithmetic-coded JPEG can be far smaller than that and still whole, so its
// size bounds nothing: it is refused (browsers and most tools do not read it either). Says why, or
// nothing.
std::optional<std::string> jpegProblem(const fs::path& path, uint64_t fileSize) {
  std::ifstream in(path, std::ios::binary);
  std::string head(size_t(std::min<uint64_t>(fileSize, 1 << 20)), '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  auto byte = [&](size_t at) { return unsigned(static_cast<unsigned char>(head[at])); };
  size_t at = 2;  // after SOI
  while (at + 4 <= head.size()) {
    if (byte(at) != 0xFF) {  // stray bytes: libjpeg skips to the next marker, and so does this
      ++at;
      continue;
    }
    const unsigned marker = byte(at + 1);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x00) {  // not a marker: libjpeg discards it as stray bytes too
      at += 2;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    const size_t length = byte(at + 2) << 8 | byte(at + 3);
    const bool frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (!frame) {
      if (marker == 0xDA || marker == 0xD9) return std::nullopt;
      // A length below its own two bytes: libjpeg skips nothing more and reads on right after
      // them (a fuzzed APP0 of length 0 hid a frame claiming 61,671 x 3,155 pixels behind it).
      at += length < 2 ? 4 : 2 + length;
      continue;
    }
    if (marker >= 0xC9) return "arithmetic-coded JPEG; save it as a baseline JPEG or a PNG";
    // SOFn: length, precision, height, width, components, then (id, sampling, table) each.
    if (at + 10 > head.size()) return std::nullopt;
    const uint64_t height = byte(at + 5) << 8 | byte(at + 6);
    const uint64_t width = byte(at + 7) << 8 | byte(at + 8);
    const size_t components = byte(at + 9);
    if (height == 0 || width == 0 || components == 0 || at + 10 + 3 * components > head.size())
      return std::nullopt;
    unsigned maxH = 1, maxV = 1;
    for (size_t c = 0; c < components; ++c) {
      maxH = std::max(maxH, byte(at + 11 + 3 * c) >> 4);
      maxV = std::max(maxV, byte(at + 11 + 3 * c) & 15u);
    }
    // Lossless JPEG (SOF3, SOF7) codes each sample on its own rather than 8 x 8 blocks.
    const uint64_t side = marker == 0xC3 || marker == 0xC7 ? 1 : 8;
    uint64_t blocks = 0;
    for (size_t c = 0; c < components; ++c) {
      const unsigned h = std::max(1u, byte(at + 11 + 3 * c) >> 4);
      const unsigned v = std::max(1u, byte(at + 11 + 3 * c) & 15u);
      const uint64_t w = (width * h + maxH - 1) / maxH, ht = (height * v + maxV - 1) / maxV;
      blocks = std::max(blocks, ((w + side - 1) / side) * ((ht + side - 1) / side));
    }
    if (blocks <= 8 * fileSize) return std::nullopt;
    return std::to_string(fileSize) + " bytes cannot hold " + std::to_string(width) + " x " +
           std::to_string(height) + " pixels, however well compressed";
  }
  return std::nullopt;
}

// OpenImageIO 2.4's BMP reader decodes a run-length file whatever its bits per pixel: RLE8 at 32
// bits looked up palette entry -1 and read wild memory (the image fuzzer's
// tests/fuzz/regressions/image/bmp-rle8-at-32-bits). The format allows RLE8 only at 8 bits and
// RLE4 only at 4; files that say otherwise are refused. Says why, or nothing.
std::optional<std::string> bmpHeaderProblem(const fs::path& path, uint64_t fileSize) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[34] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  if (in.gcount() < std::streamsize(sizeof h)) return std::nullopt;  // OpenImageIO says truncated
  const uint32_t infoSize =
      uint32_t(h[14]) | uint32_t(h[15]) << 8 | uint32_t(h[16]) << 16 | uint32_t(h[17]) << 24;
  if (infoSize < 40) return std::nullopt;  // OS/2 headers have no compression field
  const unsigned bits = unsigned(h[28]) | unsigned(h[29]) << 8;
  const uint32_t compression =
      uint32_t(h[30]) | uint32_t(h[31]) << 8 | uint32_t(h[32]) << 16 | uint32_t(h[33]) << 24;
  if (compression == 1 && bits != 8)
    return "run-length 8-bit compression (RLE8) at " + std::to_string(bits) +
           " bits per pixel; RLE8 is for 8-bit images";
  if (compression == 2 && bits != 4)
    return "run-length 4-bit compression (RLE4) at " + std::to_string(bits) +
           " bits per pixel; RLE4 is for 4-bit images";
  // OpenImageIO decodes a run-length BMP whole as it opens it, at the size the header claims. A
  // run of two bytes gives at most 255 pixels, and every row ends with two bytes more: a file
  // claiming more than that is refused before the decoder allocates for it (a fuzzed one of 126
  // bytes claimed 236 x 16,777,228 pixels).
  if (compression == 1 || compression == 2) {
    const int32_t width = int32_t(uint32_t(h[18]) | uint32_t(h[19]) << 8 | uint32_t(h[20]) << 16 |
                                  uint32_t(h[21]) << 24);
    const int32_t height = int32_t(uint32_t(h[22]) | uint32_t(h[23]) << 8 | uint32_t(h[24]) << 16 |
                                   uint32_t(h[25]) << 24);
    const uint64_t w = uint64_t(std::abs(int64_t(width))),
                   rows = uint64_t(std::abs(int64_t(height)));
    const uint64_t runsPerRow = (w + 254) / 255 + 1;  // with the end of the row
    if (w > 0 && rows > 0 && rows > fileSize / (2 * runsPerRow) + 1)
      return std::to_string(fileSize) + " bytes of runs cannot hold " + std::to_string(w) + " x " +
             std::to_string(rows) + " pixels";
  }
  return std::nullopt;
}

// The bytes OpenEXR 3.1 reads for a value of a type of fixed size, whatever size the header gives.
constexpr std::pair<std::string_view, int64_t> kExrFixedSizes[] = {
    {"box2i", 16},
    {"box2f", 16},
    {"chromaticities", 32},
    {"compression", 1},
    {"deepImageState", 1},
    {"double", 8},
    {"envmap", 1},
    {"float", 4},
    {"int", 4},
    {"keycode", 28},
    {"lineOrder", 1},
    {"m33d", 72},
    {"m33f", 36},
    {"m44d", 128},
    {"m44f", 64},
    {"rational", 8},
    {"tiledesc", 9},
    {"timecode", 8},
    {"v2d", 16},
    {"v2f", 8},
    {"v2i", 8},
    {"v3d", 24},
    {"v3f", 12},
    {"v3i", 12},
};

// OpenEXR allocates each header attribute at the size the header gives before reading it, so a
// file of a few bytes could make it ask for 2 GB (fuzzing found many). The headers (one, or one
// per part, ended by an empty one) are walked here first: an attribute longer than what is left
// of the file is refused. The walk must stay where OpenEXR is, and OpenEXR reads a value by its
// type, not by its size: a channel list up to its empty name, a box2i as 16 bytes. A value whose
// size is not what its type takes is refused too: past it, OpenEXR took other bytes for the next
// attribute's size: the image fuzzer's files whose channel list claimed 73 bytes and held 20 or
// 154 made it allocate 1.4 or 1.8 GB for an attribute this walk never saw. Says why, or nothing.
std::optional<std::string> exrHeaderProblem(const fs::path& path, uint64_t fileSize) {
  std::ifstream in(path, std::ios::binary);
  char start[8] = {};
  if (!in.read(start, sizeof start)) return std::nullopt;  // OpenEXR says what is wrong
  const bool multipart = (uint8_t(start[5]) & 0x10) != 0;  // version flags, bit 12
  // A null-terminated name or type; nullopt at the end of the file or past 255 characters.
  auto readName = [&]() -> std::optional<std::string> {
    std::string name;
    for (char c; in.get(c);) {
      if (c == '\0') return name;
      if (name.size() == 255) return std::nullopt;
      name.push_back(c);
    }
    return std::nullopt;
  };
  for (int part = 0;; ++part) {
    for (int attributes = 0;; ++attributes) {
      auto attribute = readName();
      if (!attribute) return std::nullopt;  // cut short: OpenEXR says so
      if (attribute->empty()) {
        if (attributes == 0 && part > 0) return std::nullopt;  // the empty header ends the parts
        break;
      }
      auto type = readName();
      unsigned char bytes[4] = {};
      if (!type || !in.read(reinterpret_cast<char*>(bytes), 4)) return std::nullopt;
      const int64_t length = int32_t(uint32_t(bytes[0]) | uint32_t(bytes[1]) << 8 |
                                     uint32_t(bytes[2]) << 16 | uint32_t(bytes[3]) << 24);
      const int64_t left = int64_t(fileSize) - int64_t(in.tellg());
      const std::string named = "attribute \"" + *attribute + "\" (" + *type + ")";
      if (length < 0 || length > left)
        return "attribute \"" + *attribute + "\" claims " + std::to_string(length) +
               " bytes, the file has " + std::to_string(std::max<int64_t>(left, 0)) + " left";
      if (*type == "chlist") {
        // Channels, each a name and 16 bytes (type, linear, 3 reserved, x and y sampling), up to
        // an empty name.
        int64_t used = 0;
        for (;;) {
          auto channel = readName();
          if (!channel) return std::nullopt;  // cut short: OpenEXR says so
          used += int64_t(channel->size()) + 1;
          if (channel->empty() || used > length) break;
          used += 16;
          in.seekg(16, std::ios::cur);
        }
        if (used > length)
          return named + " claims " + std::to_string(length) +
                 " bytes, its channel list runs past them";
        if (used < length)
          return named + " claims " + std::to_string(length) +
                 " bytes, its channel list ends after " + std::to_string(used);
        continue;
      }
      for (const auto& [fixedType, size] : kExrFixedSizes)
        if (*type == fixedType && length != size)
          return named + " claims " + std::to_string(length) + " bytes, a " + *type + " takes " +
                 std::to_string(size);
      if (*type == "floatvector" && length % 4 != 0)
        return named + " claims " + std::to_string(length) + " bytes, not a whole number of floats";
      // OpenEXR 3.1 reads an ID manifest 4 bytes past its size.
      if (*type == "idmanifest") return named + " is an ID manifest, which Aspect does not read";
      in.seekg(length, std::ios::cur);
    }
    if (!multipart) return std::nullopt;
  }
}

// OpenImageIO's libpng error handler returns, and libpng then falls back to its default one,
// which prints "libpng error: ..." on stderr: a second line beside Aspect's own. libpng's
// simplified API reports errors quietly, so PNG files are decoded once by it (to one grey byte
// a pixel) before OpenImageIO reads them; a broken one is refused here, quietly.
std::optional<std::string> pngProblem(const fs::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return std::string(image.message);
  // Too large a picture is OpenImageIO's to refuse, before anything is allocated.
  if (int64_t(image.width) * int64_t(image.height) > kMaxPixels) {
    png_image_free(&image);
    return std::nullopt;
  }
  image.format = PNG_FORMAT_GRAY;
  std::vector<png_byte> grey(PNG_IMAGE_SIZE(image));
  const bool read = png_image_finish_read(&image, nullptr, grey.data(), 0, nullptr) != 0;
  const std::string message = image.message;
  png_image_free(&image);
  if (read) return std::nullopt;
  return message;
}

// The formats Aspect reads, told apart by their first bytes: never by the extension, which may
// lie, and never by letting OpenImageIO try each of its thirty readers in turn (video, camera raw,
// DICOM, ...), some of which trust the sizes in a header: fuzzing found its PSD reader allocating
// 7 GB for a file of 1.5 KB. These readers (libpng, libjpeg, libtiff, OpenEXR and OpenImageIO's
// own HDR, BMP and PNM readers) hold up under the fuzz target tests/fuzz/image_fuzz.cpp.
struct ImageFormat {
  std::string_view signature;
  const char* reader;  // OpenImageIO's name for it
  const char* label;   // the user's
};
constexpr ImageFormat kReadableFormats[] = {
    {std::string_view("\x89PNG\r\n\x1a\n", 8), "png", "PNG"},
    {std::string_view("\xFF\xD8\xFF", 3), "jpeg", "JPEG"},
    {std::string_view("II*\0", 4), "tiff", "TIFF"},
    {std::string_view("MM\0*", 4), "tiff", "TIFF"},
    {std::string_view("II+\0", 4), "tiff", "TIFF"},  // BigTIFF
    {std::string_view("MM\0+", 4), "tiff", "TIFF"},
    {std::string_view("v/1\x01", 4), "openexr", "OpenEXR"},
    {std::string_view("#?RADIANCE", 10), "hdr", "Radiance HDR"},
    {std::string_view("#?RGBE", 6), "hdr", "Radiance HDR"},
    {std::string_view("BM", 2), "bmp", "BMP"},
    {std::string_view("P1", 2), "pnm", "PNM"},
    {std::string_view("P2", 2), "pnm", "PNM"},
    {std::string_view("P3", 2), "pnm", "PNM"},
    {std::string_view("P4", 2), "pnm", "PNM"},
    {std::string_view("P5", 2), "pnm", "PNM"},
    {std::string_view("P6", 2), "pnm", "PNM"},
    {std::string_view("Pf", 2), "pnm", "PFM"},  // grey and colour float
    {std::string_view("PF", 2), "pnm", "PFM"},
};
constexpr const char* kReadableFormatNames =
    "PNG, JPEG, TIFF, OpenEXR, Radiance HDR, BMP or PNM (netpbm)";

// The format of a file by its first bytes, or nullptr.
const ImageFormat* formatOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  const std::string_view start(head, size_t(in.gcount()));
  for (const ImageFormat& f : kReadableFormats)
    if (start.starts_with(f.signature)) return &f;
  return nullptr;
}

// What is wrong with a linear RGBA pixel read from a float file, if anything.
std::optional<std::string> pixelProblem(const float* rgba) {
  auto shown = [](float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", double(v));
    return std::string(text);
  };
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(rgba[c])) return "has a non-finite colour (" + shown(rgba[c]) + ")";
    if (rgba[c] < 0.0f)
      return "has a negative colour (" + shown(rgba[c]) + "); colours must be at least 0";
  }
  if (!(rgba[3] >= 0.0f && rgba[3] <= 1.0f))
    return "has alpha " + shown(rgba[3]) + "; alpha must be in [0, 1]";
  return std::nullopt;
}

}  // namespace

float srgbToLinear(float v) {
  if (v <= 0.04045f) return v / 12.92f;
  return std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float v) {
  if (v <= 0.0031308f) return v * 12.92f;
  return 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

Status writeImage(const ImageRGBA& image, const fs::path& path, const WriteOptions& options) {
  const FileKind kind = kindOf(path);
  if (kind == FileKind::Unknown) {
    return Error{path.string() + ": unknown image format '" + path.extension().string() +
                 "' (write .png, .jpg, .jpeg, .tif, .tiff or .exr)"};
  }
  if (Status valid = validate(image, path); !valid.ok()) return valid;
  if (options.jpegQuality < 1 || options.jpegQuality > 100)
    return Error{path.string() + ": JPEG quality must be 1 to 100 (got " +
                 std::to_string(options.jpegQuality) + ")"};
  return replaceFileAtomically(path, [&](const fs::path& temp) -> Status {
    return writeWithOiio(image, kind, temp, path, options);
  });
}

Expected<std::string> encodeImage(const ImageRGBA& image, std::string_view extension,
                                  const WriteOptions& options) {
  const fs::path name = "image" + std::string(extension);
  const FileKind kind = kindOf(name);
  if (kind != FileKind::Png && kind != FileKind::Jpeg)
    return Error{"cannot encode an image as '" + std::string(extension) + "' (.png or .jpg)"};
  if (Status valid = validate(image, name); !valid.ok()) return valid.error();
  if (options.jpegQuality < 1 || options.jpegQuality > 100)
    return Error{"JPEG quality must be 1 to 100 (got " + std::to_string(options.jpegQuality) + ")"};
  OIIO::Filesystem::IOVecOutput memory;
  if (Status written = writeWithOiio(image, kind, name, name, options, &memory); !written.ok())
    return written.error();
  const std::vector<unsigned char>& bytes = memory.buffer();
  return std::string(bytes.begin(), bytes.end());
}

Expected<ImageRGBA> decodeImage(std::string_view bytes, const std::string& name) {
  // Through a temporary file, so that an embedded image meets every check readImage makes of a
  // file (the truncation and size guards read the file itself); messages name `name`.
  std::string pattern = (fs::temp_directory_path() / "aspect-image-XXXXXX").string();
  const int fd = mkstemp(pattern.data());
  if (fd < 0) return Error{name + ": cannot decode image: no temporary file"};
  const fs::path temp = pattern;
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n <= 0) break;
    written += size_t(n);
  }
  ::close(fd);
  Expected<ImageRGBA> image = written == bytes.size()
                                  ? readImage(temp)
                                  : Expected<ImageRGBA>(Error{temp.string() + ": cannot write"});
  std::error_code ec;
  fs::remove(temp, ec);
  if (image) return image;
  return Error{mentionTarget(image.error().message, temp, name)};
}

namespace {

Expected<ImageRGBA> readImageUnguarded(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return Error{name + ": cannot read image: no such file"};
  if (fs::is_directory(status)) return Error{name + ": cannot read image: it is a directory"};
  // OpenImageIO would read a device or a FIFO for as long as it gives bytes.
  auto size = checkInputFile(path, kImageFileLimit);
  if (!size.ok()) return size.error();
  if (*size == 0) return Error{name + ": cannot read image: the file is empty"};

  const ImageFormat* format = formatOf(path);
  if (!format)
    return Error{name + ": cannot read image: not an image file Aspect reads (" +
                 kReadableFormatNames + ")"};
  if (std::string_view(format->reader) == "png") {
    if (auto problem = pngTooShort(path, *size))
      return Error{name + ": cannot read image data (the file is truncated): " + *problem};
    if (auto problem = pngProblem(path)) {
      // libpng's reader says "Read Error" when the file ends early.
      if (soundsTruncated(*problem) || problem->find("Read Error") != std::string::npos)
        return Error{name + ": cannot read image data (the file is truncated): " + *problem};
      return Error{name + ": cannot read image: a damaged PNG file (" + *problem + ")"};
    }
  }

  if (std::string_view(format->reader) == "jpeg") {
    if (auto problem = jpegProblem(path, *size)) {
      if (problem->find("cannot hold") != std::string::npos)
        return Error{name + ": cannot read image data (the file is truncated): " + *problem};
      return Error{name + ": cannot read image: " + *problem};
    }
  }
  if (std::string_view(format->reader) == "bmp") {
    if (auto problem = bmpHeaderProblem(path, *size))
      return Error{name + ": cannot read image: a damaged BMP file (" + *problem + ")"};
  }
  if (std::string_view(format->reader) == "openexr") {
    if (auto problem = exrHeaderProblem(path, *size))
      return Error{name + ": cannot read image: a damaged OpenEXR file (" + *problem + ")"};
  }

  // Ask for the stored alpha as it is; associated (premultiplied) files are divided below.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  // OpenImageIO 2.4 reads an 8-bit BMP whose palette is all grey as one channel, but decodes a
  // run-length (RLE8) one as three channels even so: each row wrote twice its width past the end of
  // the rows asked for, a heap overflow in the uninstrumented reader that AddressSanitizer only saw
  // later as a broken chunk header (the image fuzzer's tests/fuzz/regressions/image/
  // bmp-grey-rle8-writes-past-rows). Palettes are read as RGB, as Aspect reads grey anyway.
  config.attribute("bmp:monochrome_detect", 0);
  // Created by format name, the reader is the one chosen above and no other is tried.
  auto in = OIIO::ImageInput::create(format->reader, false, &config);
  if (!in) return Error{name + ": cannot read image: " + trimmed(OIIO::geterror())};
  OIIO::ImageSpec opened;
  if (!in->open(name, opened, config)) {
    const std::string why = trimmed(in->geterror());
    if (soundsTruncated(why))
      return Error{name + ": cannot read image: the file is truncated (" + why + ")"};
    return Error{name + ": cannot read image: a damaged or unsupported " + format->label +
                 " file (" + why + ")"};
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.deep) return Error{name + ": cannot read image: deep images are not supported"};
  if (spec.width <= 0 || spec.height <= 0 || spec.depth > 1 || spec.nchannels <= 0) {
    return Error{name + ": cannot read image: unsupported dimensions " +
                 std::to_string(spec.width) + " x " + std::to_string(spec.height) + " x " +
                 std::to_string(spec.depth) + " with " + std::to_string(spec.nchannels) +
                 " channels"};
  }
  if (int64_t(spec.width) * int64_t(spec.height) > kMaxPixels || spec.width > kMaxSide ||
      spec.height > kMaxSide) {
    return Error{name + ": cannot read image: too large (" + std::to_string(spec.width) + " x " +
                 std::to_string(spec.height) + "; at most " + std::to_string(kMaxSide) +
                 " pixels a side and 2^30 in all)"};
  }

  const int nch = spec.nchannels;
  const int alpha = spec.alpha_channel >= 0 && spec.alpha_channel < nch ? spec.alpha_channel : -1;
  // Colour channels: the first three that are not alpha, or one grey channel.
  std::array<int, 3> rgb{0, 0, 0};
  {
    int found = 0;
    for (int c = 0; c < nch && found < 3; ++c) {
      if (c != alpha) rgb[size_t(found++)] = c;
    }
    if (found == 0) {
      return Error{name + ": cannot read image: it has only an alpha channel"};
    }
    if (found < 3) rgb = {rgb[0], rgb[0], rgb[0]};  // grey (a 2-colour-channel file reads as grey)
  }
  const bool associated = alpha >= 0 && spec.get_int_attribute("oiio:UnassociatedAlpha", 0) == 0;

  const bool integer = isIntegerType(spec.format);
  const int bits = integer && spec.format.size() == 1 ? 8 : 16;
  auto readFailure = [&]() -> Error {
    return Error{
        name + ": cannot read image data (truncated or corrupt file?): " + trimmed(in->geterror())};
  };

  // The rows are read in bands and the image grows as they arrive (its capacity doubling), so a
  // file that claims more pixels than it holds fails at its first missing band, before the memory
  // for the pixels it only claims is taken: fuzzing found a BMP of 987 bytes that asked for 2.9 GB
  // at once. A band is about kBandValues channel values, and whole rows of tiles in a tiled file.
  const size_t width = size_t(spec.width);
  const size_t total = width * size_t(spec.height) * 4;
  const int tileRows = spec.tile_width > 0 ? std::max(1, spec.tile_height) : 1;
  int bandRows = int(std::clamp<size_t>(kBandValues / (width * size_t(nch)) / size_t(tileRows), 1,
                                        std::min(kMaxBandRows, size_t(spec.height)))) *
                 tileRows;
  // OpenImageIO's TIFF reader, asked for rows from one strip boundary to another, allocates whole
  // strips from RowsPerStrip x width x channels (counted in int) before it reads one: a 1 KB TIFF
  // 65,523 x 12 whose strip claimed 64,523 rows made it ask for 5.6 PB (found by fuzzing). Strips
  // taller than a band are legal (writers put the image height, or 2^32 - 1, for "one strip"), so
  // such files are read a row at a time, through libtiff's scanline reader and its bounded buffer.
  if (std::string_view(format->reader) == "tiff" && spec.tile_width <= 0) {
    const int rowsPerStrip = spec.get_int_attribute("tiff:RowsPerStrip", 0);  // 0: not told
    if (rowsPerStrip <= 0 || rowsPerStrip > bandRows) bandRows = 1;
  }
  ImageRGBA image;
  image.width = spec.width;
  image.height = spec.height;
  // Reads rows [y0, y1) of the image as `type` into `data` and makes room for them in `image`.
  // Rows are read in the file's own type (TypeDesc::UNKNOWN) and converted here: asked for any
  // type by name, even the file's, OpenImageIO converts in chunks of at least 256 rows, however
  // few rows are asked for (a fuzzed BMP of 12 rows made it allocate 2.9 GB for one). Files with
  // a type per channel (some OpenEXR) are still converted by OpenImageIO.
  std::vector<char> native;
  auto readBand = [&](int y0, int y1, OIIO::TypeDesc type, void* data) {
    const size_t values = size_t(y1 - y0) * width * size_t(nch);
    const bool readNative = spec.channelformats.empty();
    const bool convert = readNative && type != spec.format;
    if (convert) native.resize(values * spec.format.size());
    const OIIO::TypeDesc readAs = readNative ? OIIO::TypeDesc(OIIO::TypeDesc::UNKNOWN) : type;
    void* target = convert ? static_cast<void*>(native.data()) : data;
    const bool read =
        spec.tile_width > 0
            ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y0, spec.y + y1, spec.z,
                             spec.z + 1, 0, nch, readAs, target)
            : in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, nch, readAs, target);
    // libjpeg fills a truncated file's missing rows with grey and libtiff skips a strip it cannot
    // read, each only leaving a message: stop at the first band they had to make up, rather than
    // making up the whole of a claimed size.
    if (!read || (in->has_error() &&
                  (soundsTruncated(in->geterror(false)) || soundsFailed(in->geterror(false)))))
      return false;
    constexpr size_t kConvertValues = size_t(1) << 24;  // convert_pixel_values counts in int
    for (size_t at = 0; convert && at < values; at += kConvertValues)
      OIIO::convert_pixel_values(spec.format, native.data() + at * spec.format.size(), type,
                                 static_cast<char*>(data) + at * type.size(),
                                 int(std::min(kConvertValues, values - at)));
    const size_t end = size_t(y1) * width * 4;
    if (end > image.pixels.capacity())
      image.pixels.reserve(std::min(total, std::max(end, 2 * image.pixels.capacity())));
    image.pixels.resize(end);
    return true;
  };

  if (integer) {
    // Integer codes are sRGB: decode exactly through a table. Read as 8 or 16 bit codes.
    const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
    const std::vector<float>& table = decodeTable(bits);
    const float scale = bits == 8 ? 1.0f / 255.0f : 1.0f / 65535.0f;
    // Converts `count` pixels of codes to the image from pixel `first` on.
    auto convert = [&](const auto* codes, size_t first, size_t count) {
      for (size_t i = 0; i < count; ++i) {
        const auto* p = codes + i * size_t(nch);
        float* q = image.pixels.data() + (first + i) * 4;
        const float a = alpha >= 0 ? float(p[alpha]) * scale : 1.0f;
        for (int c = 0; c < 3; ++c) {
          if (associated && a > 0.0f) {
            q[c] = srgbToLinear(std::min(1.0f, float(p[rgb[size_t(c)]]) * scale / a));
          } else {
            q[c] = table[p[rgb[size_t(c)]]];
          }
        }
        q[3] = a;
      }
    };
    auto readAll = [&](auto code) {
      std::vector<decltype(code)> band;
      for (int y0 = 0; y0 < spec.height; y0 += bandRows) {
        const int y1 = std::min(spec.height, y0 + bandRows);
        band.resize(size_t(y1 - y0) * width * size_t(nch));
        if (!readBand(y0, y1, type, band.data())) return false;
        convert(band.data(), size_t(y0) * width, size_t(y1 - y0) * width);
      }
      return true;
    };
    const bool read = bits == 8 ? readAll(uint8_t()) : readAll(uint16_t());
    if (!read) return readFailure();
  } else {
    std::vector<float> band;
    for (int y0 = 0; y0 < spec.height; y0 += bandRows) {
      const int y1 = std::min(spec.height, y0 + bandRows);
      band.resize(size_t(y1 - y0) * width * size_t(nch));
      if (!readBand(y0, y1, OIIO::TypeDesc::FLOAT, band.data())) return readFailure();
      const size_t first = size_t(y0) * width;
      for (size_t i = 0; i < size_t(y1 - y0) * width; ++i) {
        const float* p = band.data() + i * size_t(nch);
        float* q = image.pixels.data() + (first + i) * 4;
        const float a = alpha >= 0 ? p[alpha] : 1.0f;
        const float unpremultiply = associated && a > 0.0f ? 1.0f / a : 1.0f;
        for (int c = 0; c < 3; ++c) q[c] = p[rgb[size_t(c)]] * unpremultiply;
        q[3] = a;
        // Light is never negative and every later step needs finite numbers: a float file is
        // refused here, naming the pixel, rather than turned into samples or figures.
        if (auto problem = pixelProblem(q)) {
          const long x = long((first + i) % width), y = long((first + i) / width);
          return Error{name + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") " +
                       *problem};
        }
      }
    }
  }
  // Some decoders (libjpeg) fill a truncated file's missing rows with grey and only leave a
  // message behind. Truncation is refused; anything else (e.g. stray bytes before a marker, common
  // in camera JPEGs) is passed on as a warning.
  if (std::string late = in->geterror(); !late.empty()) {
    late = trimmed(late);
    if (soundsTruncated(late)) {
      return Error{name + ": cannot read image data (the file is truncated): " + late};
    }
    log(LogLevel::Warning, name + ": " + late);
  }
  in->close();
  return image;
}

}  // namespace

Expected<ImageRGBA> readImage(const fs::path& path) {
  // The checks above keep every reader within what its file can hold, as far as fuzzing has found;
  // a decoder that still asks for more than there is refuses the file rather than ending Aspect.
  try {
    return readImageUnguarded(path);
  } catch (const std::bad_alloc&) {
    return Error{path.string() +
                 ": cannot read image: decoding it asks for more memory than there is (a damaged "
                 "file?)"};
  } catch (const std::exception& e) {  // e.g. std::length_error from a decoder's size arithmetic
    return Error{path.string() + ": cannot read image: the decoder failed on it (" + e.what() +
                 "; a damaged file?)"};
  }
}

}  // namespace aspect::io
