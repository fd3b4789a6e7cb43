// aspect synth: ground truth from the built-in synthetic scene (the object in the room of the
// report's Figure 11), as a linear high-dynamic-range image.

#include <chrono>
#include <cstdio>

#include "aspect/raycast/ray_scene.h"
#include "aspect/scene/synthetic_scene.h"
#include "cli_support.h"

namespace aspect::cli {

void addSynthCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Ground truth: the mesh's limit surface in a material, ray traced in the synthetic room");
  struct Args {
    std::string mesh, material, camera, output;
    int width = 0, height = 0, supersampling = 1;
    bool room = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--mesh", args->mesh, "Control mesh (OBJ)")->required();
  cmd->add_option("--material", args->material, "plastic, metal or textured")
      ->required()
      ->check(CLI::IsMember({"plastic", "metal", "textured"}));
  cmd->add_option("--camera", args->camera, "Camera JSON (see README)")->required();
  cmd->add_option("-o,--output", args->output,
                  "Output image: .exr keeps the high dynamic range (linear, half float); "
                  ".png/.jpg are sRGB, clipped at 1")
      ->required();
  cmd->add_option("--width", args->width, "Image width (overrides the camera's, scaling it)")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--height", args->height, "Image height")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--supersampling", args->supersampling,
                  "Rays per pixel along each axis (1: one ray through each pixel centre, as "
                  "snapshot capture reads it)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_flag("--room", args->room,
                "Draw the room too (alpha 1); without it only the object, alpha = coverage");
  cmd->callback([args] {
    refuseProjectOutput(args->output);
    const auto start = std::chrono::steady_clock::now();
    const scene::Material material = orBadInput(scene::materialByName(args->material));
    const camera::Camera cam =
        resizedCamera(orBadInput(camera::Camera::load(args->camera)), args->width, args->height);
    const LoadedSurface surface = loadSurface(args->mesh);
    const raycast::RayScene object =
        orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*surface.limit)));
    const scene::SyntheticScene synthetic =
        orBadInput(scene::SyntheticScene::create(*surface.limit, object, material));
    scene::SynthRenderOptions options;
    options.supersampling = args->supersampling;
    options.drawRoom = args->room;
    scene::SynthRenderStats stats;
    auto image = synthetic.render(cam, options, {}, &stats);
    if (!image) throw BadInput{"cancelled"};
    if (stats.objectHits == 0 && !args->room)
      throw BadInput{args->camera + ": the camera does not see the object"};
    orBadInput(io::writeImage(*image, args->output));
    std::printf("%s: %dx%d, %s, %ld of %ld rays hit the object, %.2f s\n", args->output.c_str(),
                cam.width(), cam.height(), material.name.c_str(), stats.objectHits, stats.rays,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
}

}  // namespace aspect::cli
