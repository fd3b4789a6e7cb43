// aspect bench NAME: the benchmark suite, figures as JSON.

#include <cstdio>
#include <fstream>
#include <thread>

#include "aspect/util/atomic_file.h"
#include "bench.h"
#include "cli_support.h"

namespace aspect::cli {

void addBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Benchmarks; each prints its figures as JSON");
  cmd->require_subcommand(1);
  auto* geometry = cmd->add_subcommand(
      "geometry", "Limit evaluation, ray casting (raw Embree vs. to charts), atlas build");
  struct Args {
    std::string mesh = std::string(ASPECT_EXAMPLES_DIR) + "/fish.obj";
    std::string output;
    std::string scalingRow;
    bool quick = false;
  };
  auto args = std::make_shared<Args>();
  geometry->add_option("--mesh", args->mesh, "Input control mesh")->capture_default_str();
  geometry->add_option("-o,--output", args->output, "Also write the JSON to this file");
  geometry->add_flag("--quick", args->quick,
                     "Fewer repetitions, and a scaling table of 1,000 faces only (smoke test)");
  geometry->add_option("--scaling-row", args->scalingRow,
                       "Only open one generated mesh, KIND:SIZE (quads, triangles or valence), "
                       "and print its row of the scaling table");
  geometry->callback([args] {
    if (!args->output.empty()) refuseProjectOutput(args->output);
    nlohmann::json result;
    if (!args->scalingRow.empty()) {
      const size_t colon = args->scalingRow.find(':');
      int size = 0;
      try {
        size = std::stoi(args->scalingRow.substr(colon == std::string::npos ? 0 : colon + 1));
      } catch (const std::exception&) {
        throw BadInput{"--scaling-row: \"" + args->scalingRow + "\" is not KIND:SIZE"};
      }
      result = benchScalingRow(args->scalingRow.substr(0, colon), size);
    } else {
      result = benchGeometry({args->mesh, args->quick});
    }
    const std::string text = result.dump(2) + "\n";
    std::fputs(text.c_str(), stdout);
    if (!args->output.empty()) orBadInput(writeFileAtomically(args->output, text));
  });

  auto* reconstruct = cmd->add_subcommand(
      "reconstruct",
      "Capture (vs. raw Embree), binning, LWR queries (vs. a plain lookup), rendering, fidelity");
  struct ReconstructArgs {
    std::string mesh = std::string(ASPECT_EXAMPLES_DIR) + "/fish.obj";
    std::string views = std::string(ASPECT_EXAMPLES_DIR) + "/fish-views";
    std::string output;
    bool quick = false;
  };
  auto rargs = std::make_shared<ReconstructArgs>();
  reconstruct->add_option("--mesh", rargs->mesh, "Input control mesh")->capture_default_str();
  reconstruct
      ->add_option("--views", rargs->views,
                   "Folder of NAME.camera.json + NAME.png for the nine views, with between/")
      ->capture_default_str();
  reconstruct->add_option("-o,--output", rargs->output, "Also write the JSON to this file");
  reconstruct->add_flag("--quick", rargs->quick, "Fewer repetitions and queries (smoke test)");
  reconstruct->callback([rargs] {
    if (!rargs->output.empty()) refuseProjectOutput(rargs->output);
    nlohmann::json result = benchReconstruct({rargs->mesh, rargs->quick}, rargs->views);
    const std::string text = result.dump(2) + "\n";
    std::fputs(text.c_str(), stdout);
    if (!rargs->output.empty()) orBadInput(writeFileAtomically(rargs->output, text));
  });

  auto* synthetic = cmd->add_subcommand(
      "synthetic",
      "The sphere experiment: novel views against ground truth, Aspect vs. the Unstructured "
      "Lumigraph, leave-one-out, the torus from inside its hole");
  auto sargs = std::make_shared<SyntheticBenchOptions>();
  sargs->mesh = std::string(ASPECT_EXAMPLES_DIR) + "/bumpy-sphere.obj";
  sargs->experiment = std::string(ASPECT_EXAMPLES_DIR) + "/sphere-experiment";
  sargs->torusMesh = std::string(ASPECT_EXAMPLES_DIR) + "/torus.obj";
  auto soutput = std::make_shared<std::string>();
  synthetic->add_option("--mesh", sargs->mesh, "The object's control mesh")->capture_default_str();
  synthetic
      ->add_option("--experiment", sargs->experiment,
                   "Folder with snapshots/ and novel/ (NAME.camera.json) and the torus cameras")
      ->capture_default_str();
  synthetic->add_option("--torus", sargs->torusMesh, "The torus mesh (\"\" to skip it)")
      ->capture_default_str();
  synthetic->add_option("--materials", sargs->materials, "Materials to run")
      ->check(CLI::IsMember({"plastic", "metal", "textured"}))
      ->capture_default_str();
  synthetic->add_option("--pictures", sargs->pictures,
                        "Write Figure 12/13-style pictures (PNG) into this folder");
  synthetic->add_option("-o,--output", *soutput, "Also write the JSON to this file");
  synthetic->add_flag("--quick", sargs->quick,
                      "Two novel views, three leave-one-out views, sparser uniform capture");
  synthetic->callback([sargs, soutput] {
    if (!soutput->empty()) refuseProjectOutput(*soutput);
    if (!sargs->pictures.empty()) refuseProjectOutput(sargs->pictures);
    nlohmann::json result = benchSynthetic(*sargs);
    const std::string text = result.dump(2) + "\n";
    std::fputs(text.c_str(), stdout);
    if (!soutput->empty()) orBadInput(writeFileAtomically(*soutput, text));
  });

  auto* compressCmd = cmd->add_subcommand(
      "compress",
      "The representations side by side (sizes and PSNR): the image stored as JPEG, PNG and EXR, "
      "the Haar and smooth wavelets, beside LWR, on the fish and the sphere's three materials");
  auto cargs = std::make_shared<CompressBenchOptions>();
  cargs->fishMesh = std::string(ASPECT_EXAMPLES_DIR) + "/fish.obj";
  cargs->fishViews = std::string(ASPECT_EXAMPLES_DIR) + "/fish-views";
  cargs->sphereMesh = std::string(ASPECT_EXAMPLES_DIR) + "/bumpy-sphere.obj";
  cargs->experiment = std::string(ASPECT_EXAMPLES_DIR) + "/sphere-experiment";
  cargs->torusMesh = std::string(ASPECT_EXAMPLES_DIR) + "/torus.obj";
  auto coutput = std::make_shared<std::string>();
  compressCmd->add_option("--fish", cargs->fishMesh, "The fish's control mesh")
      ->capture_default_str();
  compressCmd
      ->add_option("--fish-views", cargs->fishViews,
                   "Folder of NAME.camera.json + NAME.png for the nine views, with between/")
      ->capture_default_str();
  compressCmd->add_option("--sphere", cargs->sphereMesh, "The sphere's control mesh")
      ->capture_default_str();
  compressCmd
      ->add_option("--experiment", cargs->experiment,
                   "Folder with the sphere's snapshots/ and novel/ (NAME.camera.json)")
      ->capture_default_str();
  compressCmd->add_option("--torus", cargs->torusMesh, "The torus mesh (\"\" to skip it)")
      ->capture_default_str();
  compressCmd
      ->add_option("--materials", cargs->materials, "Sphere materials to run (none: skip it)")
      ->check(CLI::IsMember({"plastic", "metal", "textured"}))
      ->capture_default_str();
  compressCmd->add_flag(
      "--no-sphere", [cargs](int64_t) { cargs->materials.clear(); }, "Only the fish");
  compressCmd->add_option("--pictures", cargs->pictures,
                          "Write each material's truth, LWR, image and wavelets side by side "
                          "(PNG) into this folder");
  compressCmd->add_option("-o,--output", *coutput, "Also write the JSON to this file");
  compressCmd->add_flag("--quick", cargs->quick,
                        "Fewer views, one wavelet step, no budget sweep (smoke test)");
  compressCmd->callback([cargs, coutput] {
    if (!coutput->empty()) refuseProjectOutput(*coutput);
    if (!cargs->pictures.empty()) refuseProjectOutput(cargs->pictures);
    nlohmann::json result = benchCompress(*cargs);
    const std::string text = result.dump(2) + "\n";
    std::fputs(text.c_str(), stdout);
    if (!coutput->empty()) orBadInput(writeFileAtomically(*coutput, text));
  });

  auto* image = cmd->add_subcommand(
      "image",
      "The image representation on the fish: LWR vs. image lookups, bake, sizes (vs. the "
      "report's Table 2), quality at the imported views, slice refills, OpenGL frame times");
  auto iargs = std::make_shared<ImageBenchOptions>();
  iargs->mesh = std::string(ASPECT_EXAMPLES_DIR) + "/fish.obj";
  iargs->views = std::string(ASPECT_EXAMPLES_DIR) + "/fish-views";
  auto ioutput = std::make_shared<std::string>();
  image->add_option("--mesh", iargs->mesh, "Input control mesh")->capture_default_str();
  image
      ->add_option("--views", iargs->views,
                   "Folder of NAME.camera.json + NAME.png for the nine views, with between/")
      ->capture_default_str();
  image->add_option("--cells", iargs->cells, "Cells per chart axis (default: from the samples)")
      ->check(CLI::Range(1, 256));
  image
      ->add_option("--directions", iargs->directions,
                   "Direction pixels per cell axis (default: from the samples)")
      ->check(CLI::Range(1, 64));
  image
      ->add_option("--pixels-per-sample", iargs->pixelsPerSample,
                   "The layout's pixel budget per sample of each chart (default: as `aspect bake`)")
      ->check(CLI::Range(0.25, 1024.0));
  image->add_option("-o,--output", *ioutput, "Also write the JSON to this file");
  image->add_flag("--quick", iargs->quick, "Fewer repetitions and queries (smoke test)");
  image->callback([iargs, ioutput] {
    if (!ioutput->empty()) refuseProjectOutput(*ioutput);
    nlohmann::json result = benchImage(*iargs);
    const std::string text = result.dump(2) + "\n";
    std::fputs(text.c_str(), stdout);
    if (!ioutput->empty()) orBadInput(writeFileAtomically(*ioutput, text));
  });
}

}  // namespace aspect::cli
