// aspect eval A B [--mask M] [--margin PX] [--coverage T] [--json]: how close a rendering is to a
// reference, over the pixels both cover.

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

#include "aspect/io/image_io.h"
#include "aspect/io/image_metrics.h"
#include "cli_support.h"

namespace aspect::cli {

void addEvalCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "PSNR and SSIM of two images over the pixels both cover");
  cmd->footer(
      "Compared as displayed: sRGB-encoded, clamped to [0, 1]. Prints 'PSNR <dB> dB, SSIM <s> "
      "over <n> pixels'; with --json {\"psnr\", \"ssim\", \"rmse\", \"pixels\"}, where psnr is "
      "the string \"inf\" when the images agree exactly over those pixels (JSON has no "
      "infinity).");
  struct Args {
    std::string a, b, mask;
    int margin = 0;
    float coverage = 0.5f;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("A", args->a, "First image (e.g. the rendering)")->required();
  cmd->add_option("B", args->b, "Second image (e.g. the reference), same size")->required();
  cmd->add_option("--mask", args->mask,
                  "Only pixels whose first channel is at least 0.5 linear (8-bit 188 and up) "
                  "count; same size as the images");
  cmd->add_option("--margin", args->margin,
                  "Also skip pixels within this many pixels (square) of an uncovered one: "
                  "silhouettes mix in the background")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--coverage", args->coverage,
                  "Alpha at least this counts as covered, in both images (default 0.5)")
      ->check(unitInterval());
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args] {
    const io::ImageRGBA a = orBadInput(io::readImage(args->a));
    const io::ImageRGBA b = orBadInput(io::readImage(args->b));
    std::optional<io::ImageRGBA> mask;
    if (!args->mask.empty()) mask = orBadInput(io::readImage(args->mask));
    io::CompareOptions options;
    options.coverageThreshold = args->coverage;
    options.silhouetteMargin = args->margin;
    options.mask = mask ? &*mask : nullptr;
    Expected<io::ImageComparison> result = io::compareImages(a, b, options);
    if (!result.ok()) {
      const std::string files = args->a + ", " + args->b + (mask ? ", " + args->mask : "");
      throw BadInput{files + ": " + result.error().message};
    }
    const io::ImageComparison& r = *result;
    if (args->json) {
      // JSON has no infinity; a string keeps "identical" distinct from any finite figure.
      const nlohmann::json psnr =
          std::isinf(r.psnr) ? nlohmann::json("inf") : nlohmann::json(r.psnr);
      const nlohmann::json j = {
          {"psnr", psnr}, {"ssim", r.ssim}, {"rmse", r.rmse}, {"pixels", r.pixels}};
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("PSNR %.2f dB, SSIM %.4f over %ld pixels\n", r.psnr, r.ssim, r.pixels);
    }
  });
}

}  // namespace aspect::cli
