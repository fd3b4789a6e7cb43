// aspect export: the project's image representation as a glTF 2.0 asset for renderers
// (asset/gltf_export.h; README, "Exported assets").

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "aspect/asset/gltf_export.h"
#include "aspect/drawable/chart_mesh.h"
#include "image_args.h"
#include "project_session.h"

namespace aspect::cli {

void addExportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export",
      "Export the project as a glTF 2.0 asset (.glb or .gltf): the surface, a view-independent "
      "base colour for any viewer, and the view-dependent image representation with its shader");
  struct Args {
    std::string project, output, representation = "image", format = "jpeg", wavelet = "cdf53";
    int quality = 90;
    double waveletStep = compress::WaveletOptions{}.step;
    ReconstructArgs reconstruct;
    LayoutArgs layout;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("-o,--output", args->output, "The asset: OUT.glb (binary) or OUT.gltf (text)")
      ->required();
  cmd->add_option("--representation", args->representation,
                  "What the asset carries: image (the seed's image representation, the "
                  "project's bake when it is fresh, its pages as images) or wavelet (the same "
                  "pages through a 4D wavelet, its small coefficients dropped: smaller)")
      ->check(CLI::IsMember({"image", "wavelet"}))
      ->capture_default_str();
  cmd->add_option("--wavelet", args->wavelet,
                  "--representation wavelet: cdf53 (smooth, CDF 5/3) or haar (the seed's, blocky)")
      ->check(CLI::IsMember({"cdf53", "haar"}))
      ->capture_default_str();
  cmd->add_option("--wavelet-step", args->waveletStep,
                  "--representation wavelet: the quantizer step in sRGB units; coefficients under "
                  "it are dropped (larger: smaller and blurrier)")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  cmd->add_option("--format", args->format, "How the atlas pages are stored as images: jpeg or png")
      ->check(CLI::IsMember({"jpeg", "png"}))
      ->capture_default_str();
  cmd->add_option("--quality", args->quality, "JPEG quality, 1 to 100")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  addReconstructOptions(*cmd, args->reconstruct);
  addLayoutOptions(*cmd, args->layout);
  cmd->callback([args] {
    const std::filesystem::path output = args->output;
    std::string type = output.extension().string();
    for (char& c : type) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (type != ".glb" && type != ".gltf")
      throw BadInput{args->output + ": an asset is written as .glb or .gltf"};
    refuseProjectOutput(output);
    const std::filesystem::path folder =
        output.has_parent_path() ? output.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(folder))
      throw BadInput{args->output + ": the folder " + folder.string() + " does not exist"};
    ProjectSession s = ProjectSession::open(args->project);
    if (s.store->sampleCount() == 0)
      throw BadInput{args->project +
                     ": the project has no samples to export (add a view with an image first)"};
    const reconstruct::Reconstructor reconstructor(*s.store);
    const compress::ImageRepresentation rep = representationFor(
        s, reconstructor,
        bakeOptions(reconstructOptions(args->reconstruct, s.project.settings()), args->layout));
    // Every chart is drawn: the fallback texture takes each triangle's face chart, data or not.
    const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(*s.surface.atlas);
    asset::ExportOptions options;
    const bool wavelet = args->representation == "wavelet";
    options.representation =
        wavelet ? asset::AssetRepresentation::Wavelet : asset::AssetRepresentation::Image;
    options.wavelet.wavelet =
        args->wavelet == "haar" ? compress::Wavelet::Haar : compress::Wavelet::Cdf53;
    options.wavelet.step = args->waveletStep;
    options.format = args->format == "png" ? asset::PageFormat::Png : asset::PageFormat::Jpeg;
    options.quality = args->quality;
    options.generator = std::string("Aspect ") + ASPECT_VERSION;
    std::string storedAs = args->format;
    if (wavelet) {
      char text[64];
      std::snprintf(text, sizeof text, "a %s wavelet, step %g", args->wavelet.c_str(),
                    args->waveletStep);
      storedAs = text;
    }
    asset::ExportStats stats;
    orBadInput(asset::exportGltf(rep, mesh, output, options, printProgress("export"), &stats));
    std::printf(
        "%s: %.2f MB: %d triangles, %d pages as %s (%.2f MB), base colour %dx%d (%.2f MB), "
        "%d charts, %ld cells\n",
        args->output.c_str(), stats.fileBytes / 1e6, stats.triangles, stats.pages, storedAs.c_str(),
        stats.pageBytes / 1e6, stats.fallbackWidth, stats.fallbackHeight, stats.fallbackBytes / 1e6,
        stats.charts, stats.cells);
  });
}

}  // namespace aspect::cli
