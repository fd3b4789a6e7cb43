#include "image_args.h"

#include <cstdio>
#include <memory>
#include <mutex>

#include <unistd.h>

#include "aspect/compress/representation_cache.h"
#include "aspect/workspace/workspace.h"

namespace aspect::cli {
namespace {

std::string budgetText(double pixelsPerSample) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", pixelsPerSample);
  return text;
}

}  // namespace

void addReconstructOptions(CLI::App& cmd, ReconstructArgs& args) {
  cmd.add_option("-k,--samples-per-direction", args.k,
                 "Samples per direction: 1 switches crisply between views, 4 to 6 blend them "
                 "(default: the project's setting)")
      ->check(CLI::Range(1, 64));
  args.binsOption = cmd.add_option("--direction-bins", args.bins,
                                   "Direction bins gathered per query (at least k; the report "
                                   "uses 3 to 5; default 3, or k if larger)")
                        ->check(CLI::Range(1, 16));
  cmd.add_flag("--yiq", args.yiq,
               "Intensity from samples pointing the right way, colour from the samples closest "
               "on the surface");
  cmd.add_option("--fit", args.fit, "Local model: constant (weighted mean) or linear")
      ->check(CLI::IsMember({"constant", "linear"}))
      ->capture_default_str();
}

reconstruct::ReconstructOptions reconstructOptions(const ReconstructArgs& args,
                                                   const project::Settings& settings) {
  reconstruct::ReconstructOptions options = workspace::reconstructOptions(settings);
  const int k = args.k > 0 ? args.k : settings.samplesPerDirection;
  const bool binsGiven = args.binsOption && args.binsOption->count() > 0;
  if (binsGiven && args.bins < k)
    throw BadInput{"--direction-bins " + std::to_string(args.bins) +
                   " is less than the samples per direction, " + std::to_string(k) +
                   "; it must be at least k"};
  options.samplesPerDirection = k;
  options.directionBins = binsGiven ? args.bins : std::max(3, k);
  options.yiq = args.yiq || settings.yiq;
  options.fit =
      args.fit == "linear" ? reconstruct::FitModel::Linear : reconstruct::FitModel::Constant;
  return options;
}

void addLayoutOptions(CLI::App& cmd, LayoutArgs& args) {
  cmd.add_option("--cells", args.cells,
                 "image: cells along each axis of every chart (default: from the samples)")
      ->check(CLI::Range(1, 256));
  cmd.add_option("--directions", args.directions,
                 "image: direction pixels along each axis of a cell (default: from the samples)")
      ->check(CLI::Range(1, 64));
  cmd.add_option("--pixels-per-sample", args.pixelsPerSample,
                 "image: the pixel budget, per sample of each chart (default " +
                     budgetText(compress::ImageLayoutOptions{}.maxPixelsPerSample) + ")")
      ->check(CLI::Range(0.25, 1024.0));
}

compress::BakeOptions bakeOptions(const reconstruct::ReconstructOptions& reconstruct,
                                  const LayoutArgs& layout) {
  compress::BakeOptions options;
  options.reconstruct = reconstruct;
  options.layout.fixedCells = layout.cells;
  options.layout.fixedDirections = layout.directions;
  if (layout.pixelsPerSample > 0) options.layout.maxPixelsPerSample = layout.pixelsPerSample;
  return options;
}

ProgressCallback printProgress(std::string name) {
  // A terminal sees one line rewritten at every percent; a log, a line every ten.
  const bool terminal = isatty(fileno(stderr));
  auto last = std::make_shared<int>(-1);
  return [name = std::move(name), last, terminal](double fraction) {
    const int percent = int(fraction * 100.0);
    const int step = terminal ? percent : percent / 10 * 10;
    if (step != *last) {
      *last = step;
      if (terminal)
        std::fprintf(stderr, "\r%s: %d%%%s", name.c_str(), step, step >= 100 ? "\n" : "");
      else
        std::fprintf(stderr, "%s: %d%%\n", name.c_str(), step);
      std::fflush(stderr);
    }
    return true;
  };
}

compress::ImageRepresentation representationFor(const ProjectSession& session,
                                                const reconstruct::Reconstructor& reconstructor,
                                                const compress::BakeOptions& options) {
  const std::string key = compress::bakeKey(session.project, options);
  compress::CacheLookup cached =
      compress::lookUpCachedRepresentation(session.manifestPath, key, *session.surface.atlas);
  if (cached.representation) {
    std::printf("image representation: the project's bake (%s, %.1f MB)\n",
                compress::extensionOf(cached.info.format), double(cached.info.bytes) / 1e6);
    return std::move(*cached.representation);
  }
  if (cached.reason != "none")
    std::printf("image representation: the project's bake is not used: %s\n",
                cached.reason.c_str());
  compress::BakeStats stats;
  auto rep = cached.stale
                 ? compress::ImageRepresentation::update(*cached.stale, reconstructor, options,
                                                         printProgress("baking"), &stats)
                 : compress::ImageRepresentation::bake(reconstructor, options,
                                                       printProgress("baking"), &stats);
  if (!rep) throw BadInput{"cancelled"};
  std::printf(
      "image representation: baked %ld pixels (%ld from samples, %ld reconstructed, %ld empty "
      "cells) in %.2f s (%d charts baked, %d kept from the project's stale bake); `aspect bake` "
      "keeps it in the project\n",
      stats.pixels, stats.projectedPixels, stats.reconstructedPixels, stats.emptyCells,
      stats.seconds, stats.bakedCharts, stats.keptCharts);
  return std::move(*rep);
}

}  // namespace aspect::cli
