#include "aspect/io/image_io.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace aspect::io {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class ImageIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("aspect_image_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path file(const std::string& name) const { return dir_ / name; }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// Random linear colours and alpha, including the ends of the range.
ImageRGBA randomImage(int w, int h, unsigned seed, bool opaque, float maxValue = 1.0f) {
  ImageRGBA image(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, maxValue);
  std::uniform_real_distribution<float> a(0.0f, 1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      for (int c = 0; c < 3; ++c) p[c] = u(rng);
      p[3] = opaque ? 1.0f : a(rng);
    }
  }
  image.at(0, 0)[0] = 0.0f;
  image.at(0, 0)[1] = maxValue;
  image.at(0, 0)[3] = opaque ? 1.0f : 0.0f;
  return image;
}

// An image that is smooth in sRGB space, as photographs are (JPEG-friendly).
ImageRGBA gradientImage(int w, int h) {
  ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = srgbToLinear(float(x) / float(w - 1));
      p[1] = srgbToLinear(float(y) / float(h - 1));
      p[2] = srgbToLinear(0.5f + 0.4f * std::sin(float(x + y) * 0.05f));
      p[3] = 0.5f;
    }
  }
  return image;
}

// ---- minimal hand-made files, so the test needs no image library of its own -------------------

uint32_t crc32(const std::string& bytes) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xffffffffu;
}

void putBig32(std::string& s, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(char((v >> shift) & 0xff));
}

void pngChunk(std::string& png, const std::string& type, const std::string& data) {
  putBig32(png, uint32_t(data.size()));
  const std::string body = type + data;
  png += body;
  putBig32(png, crc32(body));
}

// A PNG of colour type 0 (grey) or 4 (grey + alpha), 8 or 16 bits per sample, with stored
// (uncompressed) deflate blocks.
std::string greyPng(int w, int h, bool withAlpha, const std::vector<int>& samples, int bits = 8) {
  const int channels = withAlpha ? 2 : 1;
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back('\0');  // filter: none
    for (int x = 0; x < w * channels; ++x) {
      const int v = samples[size_t(y * w * channels + x)];
      if (bits == 16) raw.push_back(char((v >> 8) & 0xff));
      raw.push_back(char(v & 0xff));
    }
  }
  std::string z = "\x78\x01";
  for (size_t at = 0; at < raw.size(); at += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    z.push_back(at + n >= raw.size() ? '\x01' : '\x00');
    z.push_back(char(n & 0xff));
    z.push_back(char(n >> 8));
    z.push_back(char(~n & 0xff));
    z.push_back(char((~n >> 8) & 0xff));
    z += raw.substr(at, n);
  }
  uint32_t s1 = 1, s2 = 0;
  for (unsigned char b : raw) {
    s1 = (s1 + b) % 65521;
    s2 = (s2 + s1) % 65521;
  }
  putBig32(z, (s2 << 16) | s1);

  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  putBig32(ihdr, uint32_t(w));
  putBig32(ihdr, uint32_t(h));
  ihdr += std::string{char(bits), withAlpha ? '\x04' : '\x00', '\0', '\0', '\0'};
  pngChunk(png, "IHDR", ihdr);
  pngChunk(png, "IDAT", z);
  pngChunk(png, "IEND", "");
  return png;
}

// Binary 8-bit netpbm P6: RGB without alpha.
std::string ppm(int w, int h, const std::vector<int>& samples) {
  std::string s = "P6\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int v : samples) s.push_back(char(v & 0xff));
  return s;
}

// ---- the sRGB curve ----------------------------------------------------------------------------

TEST(Srgb, KnownValues) {
  EXPECT_FLOAT_EQ(linearToSrgb(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
  // The linear segment and the knee.
  EXPECT_NEAR(linearToSrgb(0.001f), 0.01292f, 1e-7);
  EXPECT_NEAR(srgbToLinear(0.02f), 0.02f / 12.92f, 1e-9);
  EXPECT_NEAR(linearToSrgb(0.0031308f), 0.04045f, 2e-6);
  EXPECT_NEAR(srgbToLinear(0.04045f), 0.0031308f, 2e-7);
  // Mid grey and 18% grey.
  EXPECT_NEAR(srgbToLinear(0.5f), 0.2140411f, 2e-6);
  EXPECT_NEAR(linearToSrgb(0.5f), 0.7353570f, 2e-6);
  EXPECT_NEAR(linearToSrgb(0.18f), 0.4613561f, 2e-6);
  EXPECT_NEAR(srgbToLinear(128.0f / 255.0f), 0.2158605f, 2e-6);
}

TEST(Srgb, InverseAndMonotone) {
  float previous = -1.0f;
  for (int i = 0; i <= 10000; ++i) {
    const float v = float(i) / 10000.0f;
    const float s = linearToSrgb(v);
    EXPECT_NEAR(srgbToLinear(s), v, 2e-6f + 2e-6f * v) << v;
    EXPECT_NEAR(linearToSrgb(srgbToLinear(v)), v, 2e-6f) << v;
    EXPECT_GT(s, previous) << v;
    previous = s;
  }
}

// ---- round trips -------------------------------------------------------------------------------

void expectWithinSrgbQuantisation(const ImageRGBA& in, const ImageRGBA& out) {
  ASSERT_EQ(out.width, in.width);
  ASSERT_EQ(out.height, in.height);
  const float tol = 0.5f / 255.0f + 1e-5f;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(linearToSrgb(out.at(x, y)[c]), linearToSrgb(in.at(x, y)[c]), tol)
            << "pixel " << x << "," << y << " channel " << c;
      }
      ASSERT_NEAR(out.at(x, y)[3], in.at(x, y)[3], tol) << "alpha at " << x << "," << y;
    }
  }
}

TEST_F(ImageIoTest, PngRoundTripWithinEightBitQuantisation) {
  const ImageRGBA in = randomImage(37, 23, 1, /*opaque=*/false);
  ASSERT_TRUE(writeImage(in, file("a.png")).ok());
  auto out = readImage(file("a.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  expectWithinSrgbQuantisation(in, *out);
  // Straight alpha: a colour under alpha 0 survives, alpha 0 stays 0.
  EXPECT_NEAR(out->at(0, 0)[1], 1.0f, 1e-6f);
  EXPECT_EQ(out->at(0, 0)[3], 0.0f);
  // Rewriting the decoded image reproduces the same codes exactly.
  ASSERT_TRUE(writeImage(*out, file("b.png")).ok());
  auto again = readImage(file("b.png"));
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->pixels, out->pixels);
  EXPECT_EQ(entries(), (std::vector<std::string>{"a.png", "b.png"}));  // no temporaries left
}

TEST_F(ImageIoTest, PngCodesAreRoundedInSrgbSpace) {
  ImageRGBA in(4, 1);
  const float codes[4] = {0.0f, 1.0f, 128.0f, 254.6f};  // sRGB code values (x 1/255)
  for (int x = 0; x < 4; ++x) {
    for (int c = 0; c < 3; ++c) in.at(x, 0)[c] = srgbToLinear(codes[x] / 255.0f);
    in.at(x, 0)[3] = 1.0f;
  }
  ASSERT_TRUE(writeImage(in, file("codes.png")).ok());
  auto out = readImage(file("codes.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  const float expected[4] = {0.0f, 1.0f, 128.0f, 255.0f};
  for (int x = 0; x < 4; ++x) {
    EXPECT_NEAR(out->at(x, 0)[0], srgbToLinear(expected[x] / 255.0f), 1e-7f) << x;
  }
}

TEST_F(ImageIoTest, OutOfRangeValuesAreClampedInEightBitFiles) {
  ImageRGBA in(3, 1);
  const float values[3] = {-0.5f, 7.0f, std::nanf("")};
  for (int x = 0; x < 3; ++x) {
    for (int c = 0; c < 4; ++c) in.at(x, 0)[c] = values[x];
  }
  ASSERT_TRUE(writeImage(in, file("clamp.png")).ok());
  auto out = readImage(file("clamp.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->at(0, 0)[0], 0.0f);
  EXPECT_EQ(out->at(0, 0)[3], 0.0f);
  EXPECT_EQ(out->at(1, 0)[0], 1.0f);
  EXPECT_EQ(out->at(1, 0)[3], 1.0f);
  EXPECT_EQ(out->at(2, 0)[0], 0.0f);
}

TEST_F(ImageIoTest, TiffRoundTripWithinEightBitQuantisation) {
  const ImageRGBA in = randomImage(16, 9, 2, /*opaque=*/false);
  ASSERT_TRUE(writeImage(in, file("a.tif")).ok());
  auto out = readImage(file("a.tif"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  expectWithinSrgbQuantisation(in, *out);
}

TEST_F(ImageIoTest, ExrRoundTripWithinHalfPrecision) {
  ImageRGBA in = randomImage(31, 17, 3, /*opaque=*/false, /*maxValue=*/8.0f);
  for (size_t i = 3; i < in.pixels.size(); i += 4) in.pixels[i] = std::max(in.pixels[i], 0.05f);
  in.at(1, 0)[0] = 1e-3f;  // small and large values keep their relative precision
  in.at(1, 0)[1] = 1000.0f;
  in.at(1, 0)[3] = 1.0f;
  ASSERT_TRUE(writeImage(in, file("a.exr")).ok());
  auto out = readImage(file("a.exr"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_EQ(out->width, in.width);
  ASSERT_EQ(out->height, in.height);
  // Half has an 11-bit significand (relative step 2^-10); colour is stored premultiplied, so
  // allow two roundings plus the division by a rounded alpha.
  for (size_t i = 0; i < in.pixels.size(); ++i) {
    const float tol = 4.0f * std::abs(in.pixels[i]) / 1024.0f + 1e-6f;
    ASSERT_NEAR(out->pixels[i], in.pixels[i], tol) << "float " << i;
  }
  EXPECT_EQ(entries(), std::vector<std::string>{"a.exr"});
}

TEST_F(ImageIoTest, ExrKeepsOpaqueValuesExactlyAtHalfPrecision) {
  ImageRGBA in(2, 1);
  const float v[8] = {0.25f, 0.5f, 2.0f, 1.0f, 65504.0f, 0.0f, 1.5f, 1.0f};
  std::copy(v, v + 8, in.pixels.begin());
  ASSERT_TRUE(writeImage(in, file("exact.exr")).ok());
  auto out = readImage(file("exact.exr"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->pixels, in.pixels);
}

TEST_F(ImageIoTest, ExrPixelsWithZeroAlphaReadBackTransparent) {
  ImageRGBA in(1, 1);
  in.at(0, 0)[0] = 0.7f;
  in.at(0, 0)[3] = 0.0f;
  ASSERT_TRUE(writeImage(in, file("clear.exr")).ok());
  auto out = readImage(file("clear.exr"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_EQ(out->at(0, 0)[3], 0.0f);
  EXPECT_TRUE(std::isfinite(out->at(0, 0)[0]));
}

TEST_F(ImageIoTest, JpegRoundTripIsApproximateAndOpaque) {
  const ImageRGBA in = gradientImage(64, 48);
  for (const char* name : {"a.jpg", "b.JPEG"}) {
    ASSERT_TRUE(writeImage(in, file(name)).ok()) << name;
    auto out = readImage(file(name));
    ASSERT_TRUE(out.ok()) << out.error().message;
    ASSERT_EQ(out->width, 64);
    ASSERT_EQ(out->height, 48);
    double sum = 0.0, worst = 0.0;
    for (int y = 0; y < 48; ++y) {
      for (int x = 0; x < 64; ++x) {
        for (int c = 0; c < 3; ++c) {
          const double e = std::abs(linearToSrgb(out->at(x, y)[c]) - linearToSrgb(in.at(x, y)[c]));
          sum += e;
          worst = std::max(worst, e);
        }
        ASSERT_EQ(out->at(x, y)[3], 1.0f) << "JPEG has no alpha";
      }
    }
    EXPECT_LT(sum / (64 * 48 * 3), 1.5 / 255.0) << name;
    EXPECT_LT(worst, 12.0 / 255.0) << name;
  }
}

// ---- inputs without colour or alpha ------------------------------------------------------------

TEST_F(ImageIoTest, GreyPngBecomesRgbWithOpaqueAlpha) {
  const std::vector<int> samples = {0, 64, 128, 255, 10, 200};
  writeBytes(file("grey.png"), greyPng(3, 2, false, samples));
  auto out = readImage(file("grey.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_EQ(out->width, 3);
  ASSERT_EQ(out->height, 2);
  for (int i = 0; i < 6; ++i) {
    const float* p = out->at(i % 3, i / 3);
    const float expected = srgbToLinear(float(samples[size_t(i)]) / 255.0f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected, 1e-7f) << i;
    EXPECT_EQ(p[3], 1.0f);
  }
}

TEST_F(ImageIoTest, GreyAlphaPngKeepsStraightAlpha) {
  const std::vector<int> samples = {200, 255, 200, 128, 200, 0, 30, 51};
  writeBytes(file("greya.png"), greyPng(2, 2, true, samples));
  auto out = readImage(file("greya.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  for (int i = 0; i < 4; ++i) {
    const float* p = out->at(i % 2, i / 2);
    const float grey = srgbToLinear(float(samples[size_t(2 * i)]) / 255.0f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], grey, 1e-6f) << i;
    EXPECT_NEAR(p[3], float(samples[size_t(2 * i + 1)]) / 255.0f, 1e-7f) << i;
  }
}

TEST_F(ImageIoTest, RgbWithoutAlphaGetsOpaqueAlpha) {
  writeBytes(file("rgb.ppm"), ppm(2, 1, {255, 0, 128, 0, 64, 255}));
  auto out = readImage(file("rgb.ppm"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_EQ(out->width, 2);
  ASSERT_EQ(out->height, 1);
  EXPECT_NEAR(out->at(0, 0)[0], 1.0f, 1e-7f);
  EXPECT_NEAR(out->at(0, 0)[1], 0.0f, 1e-7f);
  EXPECT_NEAR(out->at(0, 0)[2], srgbToLinear(128.0f / 255.0f), 1e-7f);
  EXPECT_NEAR(out->at(1, 0)[1], srgbToLinear(64.0f / 255.0f), 1e-7f);
  EXPECT_EQ(out->at(0, 0)[3], 1.0f);
  EXPECT_EQ(out->at(1, 0)[3], 1.0f);
}

TEST_F(ImageIoTest, SixteenBitGreyIsDecodedFromSrgb) {
  writeBytes(file("grey16.png"), greyPng(3, 1, false, {0, 32768, 65535}, 16));
  auto out = readImage(file("grey16.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  EXPECT_NEAR(out->at(0, 0)[0], 0.0f, 1e-7f);
  EXPECT_NEAR(out->at(1, 0)[1], srgbToLinear(32768.0f / 65535.0f), 1e-6f);
  EXPECT_NEAR(out->at(2, 0)[2], 1.0f, 1e-6f);
  EXPECT_EQ(out->at(1, 0)[3], 1.0f);
}

// ---- refusals ----------------------------------------------------------------------------------

TEST_F(ImageIoTest, MissingFileIsRefusedByName) {
  auto out = readImage(file("nothing_here.png"));
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("nothing_here.png"), std::string::npos) << out.error().message;
  EXPECT_NE(out.error().message.find("no such file"), std::string::npos) << out.error().message;
}

TEST_F(ImageIoTest, DirectoryIsRefused) {
  auto out = readImage(dir_);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("directory"), std::string::npos) << out.error().message;
}

TEST_F(ImageIoTest, GarbageAndEmptyFilesAreRefusedByName) {
  writeBytes(file("garbage.png"), "this is certainly not a picture\n\x01\x02\x03 just text");
  writeBytes(file("garbage.exr"), std::string(300, '\x7f'));
  writeBytes(file("empty.jpg"), "");
  for (const char* name : {"garbage.png", "garbage.exr", "empty.jpg"}) {
    auto out = readImage(file(name));
    ASSERT_FALSE(out.ok()) << name;
    EXPECT_NE(out.error().message.find(name), std::string::npos) << out.error().message;
  }
}

// The reader follows the file's content, not its name, and only the formats Aspect lists are
// read: OpenImageIO's other readers are never tried (its PSD reader allocated 7 GB for the fuzz
// input tests/fuzz/regressions/image/psd-layer-asks-7gb).
TEST_F(ImageIoTest, FormatsAreKnownByContentAndOthersAreRefused) {
  writeBytes(file("grey.jpg"), greyPng(2, 1, false, {0, 255}));
  auto misnamed = readImage(file("grey.jpg"));
  ASSERT_TRUE(misnamed.ok()) << misnamed.error().message;
  EXPECT_EQ(misnamed->width, 2);
  writeBytes(file("rgb.picture"), ppm(1, 1, {255, 0, 0}));
  EXPECT_TRUE(readImage(file("rgb.picture")).ok());
  const std::string formats = "PNG, JPEG, TIFF, OpenEXR, Radiance HDR, BMP or PNM (netpbm)";
  for (const char* name : {"layers.psd", "anim.gif"}) {
    writeBytes(file(name), std::string(name[0] == 'l' ? "8BPS" : "GIF89a") + std::string(64, '\1'));
    auto out = readImage(file(name));
    ASSERT_FALSE(out.ok()) << name;
    EXPECT_EQ(out.error().message, file(name).string() +
                                       ": cannot read image: not an image file Aspect reads (" +
                                       formats + ")");
  }
  writeBytes(file("cut.exr"), "v/1\x01\x02");
  auto cut = readImage(file("cut.exr"));
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().message.rfind(file("cut.exr").string() + ": cannot read image: ", 0), 0u)
      << cut.error().message;
}

// A file that announces far more than it holds is refused before that is allocated: a PNG by
// what deflate can pack into its bytes, an OpenEXR header by the attributes' sizes, any format by
// reading the rows in bands (the fuzz input tests/fuzz/regressions/image/bmp-rows-ask-2.9gb, a
// BMP of 987 bytes that claimed 2.9 GB of rows, is refused at its first missing band).
TEST_F(ImageIoTest, FilesThatClaimMorePixelsThanTheyHoldAreRefusedEarly) {
  std::string png = greyPng(2, 2, false, {1, 2, 3, 4});
  std::string ihdr;
  putBig32(ihdr, 30000);
  putBig32(ihdr, 30000);
  ihdr += std::string{'\x08', '\x00', '\0', '\0', '\0'};
  std::string huge = "\x89PNG\r\n\x1a\n";
  pngChunk(huge, "IHDR", ihdr);
  huge += png.substr(33);  // the small image's IDAT and IEND
  writeBytes(file("huge.png"), huge);
  auto out = readImage(file("huge.png"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().message,
            file("huge.png").string() +
                ": cannot read image data (the file is truncated): " + std::to_string(huge.size()) +
                " bytes cannot hold 30000 x 30000 pixels, however well "
                "compressed");

  // 24-bit BMP rows are stored as they are: 20000 x 20000 pixels would take 1.2 GB.
  std::string bmp = "BM";
  auto put32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bmp.push_back(char((v >> (8 * i)) & 0xff));
  };
  auto put16 = [&](uint16_t v) {
    bmp.push_back(char(v & 0xff));
    bmp.push_back(char(v >> 8));
  };
  put32(1000);  // file size (as claimed)
  put32(0);
  put32(54);  // pixel data offset
  put32(40);  // BITMAPINFOHEADER
  put32(20000);
  put32(20000);
  put16(1);
  put16(24);
  put32(0);  // uncompressed
  for (int i = 0; i < 5; ++i) put32(0);
  bmp += std::string(1000, '\x40');
  writeBytes(file("huge.bmp"), bmp);
  auto cut = readImage(file("huge.bmp"));
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().message.rfind(file("huge.bmp").string() + ": cannot read image", 0), 0u)
      << cut.error().message;
  // OpenEXR allocates a header attribute at the size it claims before reading it.
  std::string exr("v/1\x01\x02\0\0\0", 8);
  exr += std::string("channels\0chlist\0", 16) + std::string("\0\0\0\x40", 4) + "abcd";
  writeBytes(file("huge.exr"), exr);
  auto attribute = readImage(file("huge.exr"));
  ASSERT_FALSE(attribute.ok());
  EXPECT_EQ(attribute.error().message,
            file("huge.exr").string() +
                ": cannot read image: a damaged OpenEXR file (attribute \"channels\" claims "
                "1073741824 bytes, the file has 4 left)");
  // Reading the whole image at once took 6.4 GB (zeroed) before the read failed.
  struct rusage usage {};
  ASSERT_EQ(::getrusage(RUSAGE_SELF, &usage), 0);
  EXPECT_LT(usage.ru_maxrss, 1L << 20) << "peak KiB";
}

// OpenImageIO converts a file with a type per channel through 160 rows at once, however few are
// asked for: the fuzzer's OpenEXR of 455 bytes, 16,777,232 pixels wide, asked for 43 GB. A side
// past 65,536 pixels is refused from the header.
TEST_F(ImageIoTest, ImagesWiderOrTallerThanTheLimitAreRefusedFromTheHeader) {
  ASSERT_TRUE(writeImage(randomImage(4, 3, 1, true, 1.0f), file("wide.exr")).ok());
  std::ifstream in(file("wide.exr"), std::ios::binary);
  std::string exr((std::istreambuf_iterator<char>(in)), {});
  const std::string window("dataWindow\0box2i\0", 17);
  const size_t at = exr.find(window);
  ASSERT_NE(at, std::string::npos);
  const int32_t xMax = 69999;  // the window's xMin, yMin, xMax, yMax follow its 4-byte size
  std::memcpy(exr.data() + at + window.size() + 4 + 8, &xMax, 4);
  writeBytes(file("wide.exr"), exr);
  auto out = readImage(file("wide.exr"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().message,
            file("wide.exr").string() +
                ": cannot read image: too large (70000 x 3; at most 65536 pixels a side and 2^30 "
                "in all)");
}

// OpenImageIO 2.4 reads an 8-bit BMP with an all-grey palette as one channel but decoded a
// run-length (RLE8) one as three: each row wrote 3 bytes a pixel into a row of 1, past the end of
// the rows read (heap corruption; the image fuzzer's
// tests/fuzz/regressions/image/bmp-grey-rle8-writes-past-rows, 16 x 12, broke the sanitizers' heap
// and made the release build abort in malloc). Such a file reads as the greys it holds.
// Run-length compression at a depth it is not for: OpenImageIO 2.4 read wild memory on the image
// fuzzer's tests/fuzz/regressions/image/bmp-rle8-at-32-bits (RLE8 at 32 bits per pixel).
// libjpeg says only its first warning: with stray bytes before a marker first, a JPEG with no
// image data for the size it claims decoded to that size without a word (the image fuzzer's
// jpeg-claims-194-megapixels took 9.5 GB).
TEST_F(ImageIoTest, JpegsThatClaimMoreBlocksThanTheyHoldBitsAreRefused) {
  ASSERT_TRUE(writeImage(gradientImage(16, 16), file("small.jpg")).ok());
  std::ifstream in(file("small.jpg"), std::ios::binary);
  const std::string small((std::istreambuf_iterator<char>(in)), {});
  const size_t sof = small.find("\xFF\xC0", 2);
  const size_t dqt = small.find("\xFF\xDB", 2);
  ASSERT_NE(sof, std::string::npos);
  ASSERT_NE(dqt, std::string::npos);
  // The same file with five stray bytes before its first table still reads (with a warning).
  std::string stray = small.substr(0, dqt) + "junk!" + small.substr(dqt);
  writeBytes(file("stray.jpg"), stray);
  auto strayRead = readImage(file("stray.jpg"));
  ASSERT_TRUE(strayRead.ok()) << strayRead.error().message;
  EXPECT_EQ(strayRead->width, 16);

  // ... but claiming 4096 x 4096 pixels (65,536 blocks of luma) in well under 8 KB, it is refused,
  // also when the stray bytes begin with 0xFF 0x00 (no marker: libjpeg skips them as well).
  std::string huge = small.substr(0, dqt) + std::string("\xFF\x00\x01\x01!", 5) + small.substr(dqt);
  const size_t hugeSof = sof + 5;
  huge[hugeSof + 5] = huge[hugeSof + 7] = '\x10';
  huge[hugeSof + 6] = huge[hugeSof + 8] = '\x00';
  writeBytes(file("huge.jpg"), huge);
  auto out = readImage(file("huge.jpg"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().message,
            file("huge.jpg").string() +
                ": cannot read image data (the file is truncated): " + std::to_string(huge.size()) +
                " bytes cannot hold 4096 x 4096 pixels, however well "
                "compressed");

  // Arithmetic coding can be far smaller than a bit a block, so its size bounds nothing.
  std::string arithmetic = small;
  arithmetic[sof + 1] = '\xC9';
  writeBytes(file("arithmetic.jpg"), arithmetic);
  auto refused = readImage(file("arithmetic.jpg"));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            file("arithmetic.jpg").string() +
                ": cannot read image: arithmetic-coded JPEG; save it as a baseline JPEG or a PNG");

  // A flat image is as small as a JPEG gets and still spends bits on every block.
  ImageRGBA flat(1024, 1024);
  for (size_t i = 0; i < flat.pixels.size(); ++i) flat.pixels[i] = i % 4 == 3 ? 1.0f : 0.25f;
  ASSERT_TRUE(writeImage(flat, file("flat.jpg")).ok());
  auto flatRead = readImage(file("flat.jpg"));
  ASSERT_TRUE(flatRead.ok()) << flatRead.error().message;
  EXPECT_EQ(flatRead->width, 1024);
}

TEST_F(ImageIoTest, RunLengthBmpsOfTheWrongDepthAreRefused) {
  for (const auto& [bits, compression, message] :
       {std::tuple{32, 1,
                   "run-length 8-bit compression (RLE8) at 32 bits per pixel; RLE8 is for "
                   "8-bit images"},
        std::tuple{8, 2,
                   "run-length 4-bit compression (RLE4) at 8 bits per pixel; RLE4 is for "
                   "4-bit images"}}) {
    std::string bmp = "BM";
    auto put32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) bmp.push_back(char((v >> (8 * i)) & 0xff));
    };
    auto put16 = [&](uint16_t v) {
      bmp.push_back(char(v & 0xff));
      bmp.push_back(char(v >> 8));
    };
    put32(200), put32(0), put32(54), put32(40), put32(1), put32(500);
    put16(1), put16(uint16_t(bits)), put32(uint32_t(compression));
    put32(0), put32(2835), put32(2835), put32(0), put32(0);
    bmp += std::string(146, '\x35');
    writeBytes(file("rle.bmp"), bmp);
    auto out = readImage(file("rle.bmp"));
    ASSERT_FALSE(out.ok());
    EXPECT_EQ(out.error().message, file("rle.bmp").string() +
                                       ": cannot read image: a damaged BMP file (" + message + ")");
  }
  auto fuzzed = readImage(ASPECT_TEST_ASSETS_DIR "/../fuzz/regressions/image/bmp-rle8-at-32-bits");
  ASSERT_FALSE(fuzzed.ok());
  EXPECT_NE(fuzzed.error().message.find("RLE8 is for 8-bit images"), std::string::npos)
      << fuzzed.error().message;
}

TEST_F(ImageIoTest, GreyPaletteRunLengthBmpReadsAsItsGreys) {
  const int w = 16, h = 12;
  std::string bmp = "BM";
  auto put32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) bmp.push_back(char((v >> (8 * i)) & 0xff));
  };
  auto put16 = [&](uint16_t v) {
    bmp.push_back(char(v & 0xff));
    bmp.push_back(char(v >> 8));
  };
  auto grey = [&](int x, int y) { return (x * 13 + y * 7) % 256; };  // row 0 at the top
  std::string rle;
  for (int row = 0; row < h; ++row) {  // bottom-up
    for (int x = 0; x < w; ++x) rle += std::string{'\x01', char(grey(x, h - 1 - row))};
    // End of line, or of the bitmap after the last row (OpenImageIO refuses a line past it).
    rle += row + 1 < h ? std::string("\0\0", 2) : std::string("\0\x01", 2);
  }
  const uint32_t offset = 14 + 40 + 256 * 4;
  put32(uint32_t(offset + rle.size()));
  put32(0);
  put32(offset);
  put32(40);
  put32(uint32_t(w));
  put32(uint32_t(h));
  put16(1);
  put16(8);
  put32(1);  // BI_RLE8
  put32(uint32_t(rle.size()));
  put32(2835);
  put32(2835);
  put32(256);
  put32(0);
  for (int i = 0; i < 256; ++i) bmp += std::string{char(i), char(i), char(i), '\0'};
  bmp += rle;
  writeBytes(file("grey-rle.bmp"), bmp);
  auto out = readImage(file("grey-rle.bmp"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  ASSERT_EQ(out->width, w);
  ASSERT_EQ(out->height, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* p = out->pixels.data() + (size_t(y) * size_t(w) + size_t(x)) * 4;
      const float expected = srgbToLinear(float(grey(x, y)) / 255.0f);
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(p[c], expected, 1e-6f) << x << ", " << y << " channel " << c;
      ASSERT_EQ(p[3], 1.0f);
    }
}

// OpenEXR reads a header value by its type, not by the size the header gives: a channel list up to
// its empty name, a box2i as 16 bytes. Where the two differ, it reads the next attribute from
// other bytes than the header check walks to, and allocates whatever size it finds there: the
// image fuzzer's tests/fuzz/regressions/image/exr-chlist-claims-73-holds-{20,154}-* made it
// allocate 1.4 and 1.8 GB. Such values are refused by name.
TEST_F(ImageIoTest, ExrValuesOfAnotherSizeThanTheirTypeTakesAreRefused) {
  auto le32 = [](uint32_t v) {
    std::string bytes(4, '\0');
    for (int i = 0; i < 4; ++i) bytes[size_t(i)] = char((v >> (8 * i)) & 0xff);
    return bytes;
  };
  const std::string start("v/1\x01\x02\0\0\0", 8);
  // A channel "R" of type HALF (name, type, linear flag, 3 reserved bytes, x and y sampling) and
  // the list's end: 19 bytes.
  const std::string channel = std::string("R\0", 2) + le32(1) + std::string(4, '\0') + le32(1) +
                              le32(1) + std::string(1, '\0');
  // Where OpenEXR goes on reading: an attribute "x" of an unknown type claiming 1.8 GB.
  const std::string hidden = std::string("x\0y\0", 4) + le32(1800000000u);
  const std::string claims73 = std::string("channels\0chlist\0", 16) + le32(73) + channel + hidden +
                               std::string(73 - channel.size() - hidden.size(), '\0');
  struct Case {
    const char* name;
    std::string bytes;
    std::string problem;
  };
  const Case cases[] = {
      {"short-list.exr", start + claims73 + std::string(1, '\0'),
       "attribute \"channels\" (chlist) claims 73 bytes, its channel list ends after 19"},
      {"long-list.exr",
       start + std::string("channels\0chlist\0", 16) + le32(10) + channel + std::string(1, '\0'),
       "attribute \"channels\" (chlist) claims 10 bytes, its channel list runs past them"},
      {"short-box.exr",
       start + std::string("dataWindow\0box2i\0", 17) + le32(12) + std::string(12, '\0') +
           std::string(1, '\0'),
       "attribute \"dataWindow\" (box2i) claims 12 bytes, a box2i takes 16"},
      {"odd-floats.exr",
       start + std::string("weights\0floatvector\0", 20) + le32(6) + std::string(6, '\0') +
           std::string(1, '\0'),
       "attribute \"weights\" (floatvector) claims 6 bytes, not a whole number of floats"},
      {"manifest.exr",
       start + std::string("ids\0idmanifest\0", 15) + le32(12) + std::string(12, '\0') +
           std::string(1, '\0'),
       "attribute \"ids\" (idmanifest) is an ID manifest, which Aspect does not read"},
  };
  for (const Case& c : cases) {
    writeBytes(file(c.name), c.bytes);
    auto out = readImage(file(c.name));
    ASSERT_FALSE(out.ok()) << c.name;
    EXPECT_EQ(
        out.error().message,
        file(c.name).string() + ": cannot read image: a damaged OpenEXR file (" + c.problem + ")");
  }
  // What Aspect writes still reads.
  ASSERT_TRUE(writeImage(randomImage(4, 3, 1, true, 1.0f), file("fine.exr")).ok());
  EXPECT_TRUE(readImage(file("fine.exr")).ok());
}

// Sets the RowsPerStrip entry of a little-endian TIFF's first directory (as a LONG when the value
// needs it; a one-value entry holds its value in place).
void setRowsPerStrip(std::string& tiff, uint32_t rows) {
  ASSERT_EQ(tiff.substr(0, 4), std::string("II*\0", 4));
  uint32_t directory = 0;
  std::memcpy(&directory, tiff.data() + 4, 4);
  uint16_t entries = 0;
  std::memcpy(&entries, tiff.data() + directory, 2);
  for (uint16_t i = 0; i < entries; ++i) {
    char* entry = tiff.data() + directory + 2 + 12 * size_t(i);
    uint16_t tag = 0;
    std::memcpy(&tag, entry, 2);
    if (tag != 278) continue;
    const uint16_t type = rows > 0xffff ? 4 : 3;  // LONG or SHORT
    std::memcpy(entry + 2, &type, 2);
    std::memset(entry + 8, 0, 4);
    if (type == 4) {
      std::memcpy(entry + 8, &rows, 4);
    } else {
      const uint16_t shortRows = uint16_t(rows);
      std::memcpy(entry + 8, &shortRows, 2);
    }
    return;
  }
  FAIL() << "no RowsPerStrip entry";
}

// A strip may claim more rows than the image has (writers put 2^32 - 1 for "one strip"). Read from
// a strip boundary, OpenImageIO's TIFF reader allocates whole strips from that claim before reading
// one: the fuzz input tests/fuzz/regressions/image/tiff-strip-asks-5.6pb (65,523 x 12, a strip of
// 64,523 rows) made it ask for 5.6 PB. Such files read as what they hold, at the image's own cost.
TEST_F(ImageIoTest, TiffStripsTallerThanTheImageReadAsTheyAre) {
  struct Case {
    int width, height;
    uint32_t rowsPerStrip;
  };
  // Written with one strip (the writer puts at least 12 rows in a strip); only the claim changes.
  for (const Case& c : {Case{300, 12, 13}, Case{300, 12, 65535}, Case{300, 12, 0xffffffffu},
                        Case{65523, 12, 64523}}) {
    SCOPED_TRACE(std::to_string(c.width) + " x " + std::to_string(c.height) + ", " +
                 std::to_string(c.rowsPerStrip) + " rows per strip");
    ASSERT_TRUE(writeImage(randomImage(c.width, c.height, 7, false), file("strip.tif")).ok());
    auto plain = readImage(file("strip.tif"));
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    std::ifstream in(file("strip.tif"), std::ios::binary);
    std::string tiff((std::istreambuf_iterator<char>(in)), {});
    in.close();
    setRowsPerStrip(tiff, c.rowsPerStrip);
    writeBytes(file("tall-strip.tif"), tiff);
    auto tall = readImage(file("tall-strip.tif"));
    ASSERT_TRUE(tall.ok()) << tall.error().message;
    EXPECT_EQ(tall->width, c.width);
    EXPECT_EQ(tall->height, c.height);
    EXPECT_TRUE(tall->pixels == plain->pixels);
  }
  struct rusage usage {};
  ASSERT_EQ(::getrusage(RUSAGE_SELF, &usage), 0);
  EXPECT_LT(usage.ru_maxrss, 1L << 20) << "peak KiB";
}

#if defined(__SANITIZE_ADDRESS__)
#define ASPECT_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ASPECT_TEST_UNDER_ASAN 1
#endif
#endif

// A decoder that runs out of memory refuses the file by name rather than ending the program. The
// process is held to 768 MiB of address space, and the image (a sparse PPM, 8192 x 8192) needs
// 1 GiB as RGBA floats.
TEST_F(ImageIoTest, AReadThatRunsOutOfMemoryIsRefusedByName) {
#ifdef ASPECT_TEST_UNDER_ASAN
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space; no limit can be set";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // the child is a fresh process, not a fork
  const fs::path ppmPath = file("big.ppm");
  {
    std::ofstream out(ppmPath, std::ios::binary);
    out << "P6\n8192 8192\n255\n";
  }
  fs::resize_file(ppmPath, fs::file_size(ppmPath) + size_t(8192) * 8192 * 3);  // zeros, sparse
  EXPECT_EXIT(
      {
        struct rlimit limit {};
        ::getrlimit(RLIMIT_AS, &limit);
        limit.rlim_cur = rlim_t(768) << 20;
        ::setrlimit(RLIMIT_AS, &limit);
        auto out = readImage(ppmPath);
        std::fprintf(stderr, "%s\n", out.ok() ? "read" : out.error().message.c_str());
        std::fflush(stderr);
        std::_Exit(out.ok() ? 1 : 0);
      },
      ::testing::ExitedWithCode(0),
      "big.ppm: cannot read image: decoding it asks for more memory than there is");
#endif
}

// OpenImageIO read /dev/zero for minutes and would wait for a FIFO's writer forever; a file past
// the limit is refused before it is decoded (a sparse file holds no data).
TEST_F(ImageIoTest, DevicesFifosAndHugeFilesAreRefusedBeforeDecoding) {
  auto zero = readImage("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message, "/dev/zero: is a device, not an image file");
  const fs::path fifo = file("pipe.png");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto pipe = readImage(fifo);
  ASSERT_FALSE(pipe.ok());
  EXPECT_EQ(pipe.error().message, fifo.string() + ": is a FIFO (pipe), not an image file");
  const fs::path huge = file("huge.exr");
  writeBytes(huge, "");
  fs::resize_file(huge, (uint64_t(4) << 30) + 1);
  auto big = readImage(huge);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().message,
            huge.string() + ": too large (4294967297 bytes); an image file may have at most 4 GiB");
}

TEST_F(ImageIoTest, TruncatedFilesAreRefused) {
  const ImageRGBA in = randomImage(64, 64, 4, /*opaque=*/false, 4.0f);
  for (const char* name : {"cut.png", "cut.exr", "cut.jpg"}) {
    ASSERT_TRUE(writeImage(in, file(name)).ok()) << name;
    fs::resize_file(file(name), fs::file_size(file(name)) / 2);
    auto out = readImage(file(name));
    ASSERT_FALSE(out.ok()) << name << " read although truncated";
    EXPECT_NE(out.error().message.find(name), std::string::npos) << out.error().message;
  }
  // Cut inside the header.
  ASSERT_TRUE(writeImage(in, file("head.png")).ok());
  fs::resize_file(file("head.png"), 40);
  auto out = readImage(file("head.png"));
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("truncated"), std::string::npos) << out.error().message;
}

// Light is never negative and later steps need finite numbers: a float file with such a pixel
// is refused, naming the file and the pixel.
TEST_F(ImageIoTest, NegativeOrNonFiniteFloatPixelsAreRefusedByName) {
  const std::vector<std::pair<float, std::string>> colours = {
      {-0.5f, ": pixel (3, 1) has a negative colour (-0.5); colours must be at least 0"},
      {std::numeric_limits<float>::infinity(), ": pixel (3, 1) has a non-finite colour (inf)"}};
  for (const auto& [value, message] : colours) {
    ImageRGBA in = randomImage(5, 4, 9, /*opaque=*/true);
    in.at(3, 1)[2] = value;
    ASSERT_TRUE(writeImage(in, file("bad.exr")).ok());
    auto out = readImage(file("bad.exr"));
    ASSERT_FALSE(out.ok()) << value;
    EXPECT_EQ(out.error().message, file("bad.exr").string() + message);
  }
  ImageRGBA nan = randomImage(5, 4, 9, /*opaque=*/true);
  nan.at(0, 2)[0] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(writeImage(nan, file("nan.exr")).ok());
  auto out = readImage(file("nan.exr"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().message.rfind(
                file("nan.exr").string() + ": pixel (0, 2) has a non-finite colour", 0),
            0u)
      << out.error().message;
  ImageRGBA overOne = randomImage(5, 4, 9, /*opaque=*/true);
  overOne.at(4, 3)[3] = 1.5f;
  ASSERT_TRUE(writeImage(overOne, file("alpha.exr")).ok());
  out = readImage(file("alpha.exr"));
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().message,
            file("alpha.exr").string() + ": pixel (4, 3) has alpha 1.5; alpha must be in [0, 1]");
}

// libpng used to print "libpng error: ..." on stderr beside Aspect's own message.
TEST_F(ImageIoTest, DamagedPngIsRefusedWithoutLibpngPrinting) {
  ASSERT_TRUE(writeImage(randomImage(40, 30, 10, false), file("good.png")).ok());
  std::ifstream in(file("good.png"), std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), {}};
  const size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (size_t i = idat + 8; i < idat + 24; ++i) bytes[i] = char(bytes[i] ^ 0x5a);
  writeBytes(file("damaged.png"), bytes);
  writeBytes(file("cut.png"), bytes.substr(0, idat + 40));
  for (const char* name : {"damaged.png", "cut.png"}) {
    ::testing::internal::CaptureStderr();
    auto out = readImage(file(name));
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(out.ok()) << name;
    EXPECT_EQ(out.error().message.rfind(file(name).string() + ": cannot read image", 0), 0u)
        << out.error().message;
    EXPECT_EQ(printed, "") << name;
  }
  // Damage to a chunk a reader may skip (its checksum) still reads, as it did before.
  const size_t text = bytes.find("IDAT") - 4;
  const std::string chunk(
      "\0\0\0\x07"
      "tEXt"
      "key\0abc"
      "\x01\x02\x03\x04",
      19);
  std::ifstream again(file("good.png"), std::ios::binary);
  std::string good{std::istreambuf_iterator<char>(again), {}};
  writeBytes(file("text.png"), good.substr(0, text) + chunk + good.substr(text));
  auto odd = readImage(file("text.png"));
  EXPECT_TRUE(odd.ok()) << odd.error().message;
}

TEST_F(ImageIoTest, UnknownExtensionIsRefusedAndWritesNothing) {
  const ImageRGBA in = randomImage(4, 4, 5, true);
  for (const char* name : {"picture.bmp", "picture", "picture.png.txt"}) {
    Status s = writeImage(in, file(name));
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_NE(s.error().message.find(name), std::string::npos) << s.error().message;
  }
  EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, FailedWriteLeavesNoFileBehind) {
  const ImageRGBA in = randomImage(4, 4, 6, true);
  Status s = writeImage(in, file("no_such_dir/out.png"));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("out.png"), std::string::npos) << s.error().message;
  EXPECT_EQ(s.error().message.find(".tmp-"), std::string::npos) << s.error().message;
  EXPECT_TRUE(entries().empty());

  ImageRGBA bad(4, 4);
  bad.pixels.resize(5);  // inconsistent with its size
  EXPECT_FALSE(writeImage(bad, file("bad.exr")).ok());
  EXPECT_FALSE(writeImage(ImageRGBA(), file("empty.png")).ok());
  EXPECT_TRUE(entries().empty());
}

TEST_F(ImageIoTest, OverwritingReplacesTheWholeFile) {
  ASSERT_TRUE(writeImage(randomImage(50, 40, 7, false), file("x.png")).ok());
  const ImageRGBA small = randomImage(3, 2, 8, false);
  ASSERT_TRUE(writeImage(small, file("x.png")).ok());
  auto out = readImage(file("x.png"));
  ASSERT_TRUE(out.ok()) << out.error().message;
  expectWithinSrgbQuantisation(small, *out);
  EXPECT_EQ(entries(), std::vector<std::string>{"x.png"});
}

}  // namespace
}  // namespace aspect::io
