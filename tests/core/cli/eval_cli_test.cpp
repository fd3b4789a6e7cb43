// aspect eval as a user meets it: images written to disk, the figures printed, bad input refused
// with exit status 2 and one line on stderr.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "aspect/io/image_io.h"
#include "cli_run.h"

namespace {

namespace fs = std::filesystem;
using aspect::io::ImageRGBA;

using aspect::test::CliRun;

CliRun run(const std::string& args) {
  return aspect::test::runCli(args, aspect::test::cliErrFile("eval"));
}

long lines(const std::string& s) {
  return std::count(s.begin(), s.end(), '\n');
}

// An opaque 32 x 24 square of 8-bit grey 128 inside a transparent 48 x 40 picture, so that PNG
// quantisation changes nothing; `offset` adds that many 8-bit steps to an 8 x 8 block of it.
ImageRGBA picture(int offset, int w = 48, int h = 40) {
  ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool covered = x >= 8 && x < 40 && y >= 8 && y < 32;
      const bool block = x >= 16 && x < 24 && y >= 16 && y < 24;
      float* p = image.at(x, y);
      const float level = aspect::io::srgbToLinear(float(128 + (block ? offset : 0)) / 255.0f);
      // Garbage under alpha 0 (8-bit files keep it): only coverage must keep it out.
      const float background = float((x * 37 + y * 11) % 255) / 255.0f;
      for (int c = 0; c < 3; ++c) p[c] = covered ? level : background;
      p[3] = covered ? 1.0f : 0.0f;
    }
  }
  return image;
}

struct EvalCli : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("aspect_eval_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string png(const std::string& name, const ImageRGBA& image) {
    const fs::path path = dir / name;
    const aspect::Status s = aspect::io::writeImage(image, path);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return path.string();
  }
};

TEST_F(EvalCli, PrintsPsnrAndSsimOverCoveredPixels) {
  const std::string a = png("a.png", picture(0));
  const std::string b = png("b.png", picture(20));
  // 64 of 768 covered pixels differ by 20/255 on every channel.
  const double rmse = 20.0 / 255.0 * std::sqrt(64.0 / 768.0);

  CliRun json = run("eval " + a + " " + b + " --json");
  ASSERT_EQ(json.status, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["pixels"], 768);
  EXPECT_NEAR(j["rmse"].get<double>(), rmse, 1e-5);
  EXPECT_NEAR(j["psnr"].get<double>(), -20.0 * std::log10(rmse), 1e-3);
  EXPECT_GT(j["ssim"].get<double>(), 0.0);
  EXPECT_LT(j["ssim"].get<double>(), 1.0);

  CliRun text = run("eval " + a + " " + b);
  ASSERT_EQ(text.status, 0) << text.err;
  char expected[128];
  std::snprintf(expected, sizeof expected, "PSNR %.2f dB, SSIM %.4f over 768 pixels\n",
                j["psnr"].get<double>(), j["ssim"].get<double>());
  EXPECT_EQ(text.out, expected);
  EXPECT_TRUE(text.err.empty()) << text.err;
}

TEST_F(EvalCli, IdenticalImagesReportInfinitePsnr) {
  const std::string a = png("a.png", picture(0));
  const std::string b = png("b.png", picture(0));
  CliRun json = run("eval " + a + " " + b + " --json");
  ASSERT_EQ(json.status, 0) << json.err;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["psnr"], "inf");
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_NEAR(j["ssim"].get<double>(), 1.0, 1e-12);
  CliRun text = run("eval " + a + " " + b);
  EXPECT_EQ(text.out, "PSNR inf dB, SSIM 1.0000 over 768 pixels\n");
  CliRun help = run("eval --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("\"inf\""), std::string::npos) << help.out;
}

TEST_F(EvalCli, MaskMarginAndCoverageSelectPixels) {
  const std::string a = png("a.png", picture(0));
  const std::string b = png("b.png", picture(20));
  // A margin of 2 shrinks the covered 32 x 24 square to 28 x 20.
  CliRun margin = run("eval " + a + " " + b + " --margin 2 --json");
  ASSERT_EQ(margin.status, 0) << margin.err;
  EXPECT_EQ(nlohmann::json::parse(margin.out)["pixels"], 28 * 20);
  // A mask leaving out the changed block: nothing differs.
  ImageRGBA mask(48, 40);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 48; ++x) mask.at(x, y)[0] = x < 16 ? 1.0f : 0.0f;
  const std::string m = png("mask.png", mask);
  CliRun masked = run("eval " + a + " " + b + " --mask " + m + " --json");
  ASSERT_EQ(masked.status, 0) << masked.err;
  const auto j = nlohmann::json::parse(masked.out);
  EXPECT_EQ(j["pixels"], 8 * 24);
  EXPECT_EQ(j["psnr"], "inf");
  // Coverage 0 takes in the background too (the same garbage in both).
  CliRun all = run("eval " + a + " " + b + " --coverage 0 --json");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(nlohmann::json::parse(all.out)["pixels"], 48 * 40);
}

TEST_F(EvalCli, BadInputIsRefusedWithOneLine) {
  const std::string a = png("a.png", picture(0));
  const std::string small = png("small.png", picture(0, 16, 12));
  CliRun sizes = run("eval " + a + " " + small);
  EXPECT_EQ(sizes.status, 2);
  EXPECT_EQ(lines(sizes.err), 1) << sizes.err;
  EXPECT_NE(sizes.err.find("images differ in size: 48x40 and 16x12"), std::string::npos)
      << sizes.err;
  EXPECT_TRUE(sizes.out.empty()) << sizes.out;

  const std::string missing = (dir / "missing.png").string();
  CliRun none = run("eval " + a + " " + missing);
  EXPECT_EQ(none.status, 2);
  EXPECT_EQ(lines(none.err), 1) << none.err;
  EXPECT_NE(none.err.find(missing), std::string::npos) << none.err;
  EXPECT_TRUE(none.out.empty()) << none.out;

  CliRun mask = run("eval " + a + " " + a + " --mask " + small);
  EXPECT_EQ(mask.status, 2);
  EXPECT_EQ(lines(mask.err), 1) << mask.err;
  EXPECT_NE(mask.err.find("mask is 16x12"), std::string::npos) << mask.err;

  const std::string clear = png("clear.png", ImageRGBA(48, 40));
  CliRun empty = run("eval " + a + " " + clear);
  EXPECT_EQ(empty.status, 2);
  EXPECT_NE(empty.err.find("no pixels to compare"), std::string::npos) << empty.err;

  EXPECT_EQ(run("eval " + a).status, 2);
  EXPECT_EQ(run("eval " + a + " " + a + " --coverage 2").status, 2);
  EXPECT_EQ(run("eval " + a + " " + a + " --margin -1").status, 2);
}

// NaN used to be scored as 0 and a NaN threshold let CLI11's range check through; a damaged PNG
// made libpng print a line of its own before Aspect's.
TEST_F(EvalCli, NonFiniteImagesThresholdsAndDamagedFilesAreRefusedWithOneLine) {
  const std::string a = png("a.exr", picture(0));
  ImageRGBA withNan = picture(0);
  withNan.at(20, 20)[1] = std::nanf("");
  const std::string nan = png("nan.exr", withNan);
  CliRun scored = run("eval " + nan + " " + a);
  EXPECT_EQ(scored.status, 2) << scored.out;
  EXPECT_EQ(lines(scored.err), 1) << scored.err;
  EXPECT_EQ(scored.err.rfind("aspect: " + nan + ": pixel (20, 20) has a non-finite colour", 0), 0u)
      << scored.err;

  CliRun threshold = run("eval " + a + " " + a + " --coverage nan");
  EXPECT_EQ(threshold.status, 2) << threshold.out;
  EXPECT_EQ(lines(threshold.err), 1) << threshold.err;
  EXPECT_NE(threshold.err.find("--coverage"), std::string::npos) << threshold.err;

  const std::string good = png("good.png", picture(0));
  std::ifstream in(good, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), {}};
  const size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (size_t i = idat + 8; i < idat + 24 && i < bytes.size(); ++i)
    bytes[i] = char(bytes[i] ^ 0x5a);
  const std::string damaged = (dir / "damaged.png").string();
  std::ofstream(damaged, std::ios::binary) << bytes;
  CliRun broken = run("eval " + damaged + " " + good);
  EXPECT_EQ(broken.status, 2) << broken.out;
  EXPECT_EQ(lines(broken.err), 1) << broken.err;
  EXPECT_EQ(broken.err.rfind("aspect: " + damaged + ": cannot read image", 0), 0u) << broken.err;
}

}  // namespace
