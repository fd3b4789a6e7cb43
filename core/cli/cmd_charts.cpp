// aspect charts MESH [--camera C.json] -o charts.png: the surface coloured by chart.

#include <cstdio>

#include "aspect/camera/camera.h"
#include "aspect/io/image_io.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/render/chart_image.h"
#include "cli_support.h"

namespace aspect::cli {

void addChartsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "charts", "Ray-cast picture of the surface coloured by chart, blended by the blend weights");
  struct Args {
    std::string mesh, camera, output;
    int width = 0, height = 0, supersampling = 2;
    bool noEdges = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("MESH", args->mesh, "Control mesh (OBJ)")->required();
  cmd->add_option("--camera", args->camera,
                  "Camera JSON (eye/target/up/fov_y_deg, K/R/t or P; see README); default: a "
                  "three-quarter view framing the surface");
  cmd->add_option("-o,--output", args->output, "Output image (.png, .jpg, .exr)")->required();
  cmd->add_option("--width", args->width, "Image width (overrides the camera's, scaling it)")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--height", args->height, "Image height")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--supersampling", args->supersampling, "Rays per pixel along each axis")
      ->check(CLI::Range(1, 8));
  cmd->add_flag("--no-edges", args->noEdges, "Do not draw the control mesh's edges");
  cmd->callback([args] {
    refuseProjectOutput(args->output);
    LoadedSurface s = loadSurface(args->mesh);
    std::optional<camera::Camera> given;
    if (!args->camera.empty()) given = orBadInput(camera::Camera::load(args->camera));
    raycast::Tessellation tessellation = orBadInput(raycast::Tessellation::create(*s.limit));
    const Bounds3 surfaceBounds = tessellation.bounds();
    raycast::RayScene scene = orBadInput(raycast::RayScene::create(std::move(tessellation)));
    camera::Camera cam = given ? *given : camera::framingCamera(surfaceBounds, 800, 600);
    if (args->width > 0 || args->height > 0) {
      // One given side keeps the camera's aspect ratio.
      const long w = args->width > 0
                         ? args->width
                         : std::lround(double(cam.width()) * args->height / cam.height());
      const long h = args->height > 0
                         ? args->height
                         : std::lround(double(cam.height()) * args->width / cam.width());
      if (w < 1 || h < 1 || w > camera::kMaxImageSize || h > camera::kMaxImageSize)
        throw BadInput{"--width/--height: the picture would be " + std::to_string(w) + "x" +
                       std::to_string(h) + " pixels; each side must be 1 to " +
                       std::to_string(camera::kMaxImageSize)};
      cam = cam.resized(int(w), int(h));
    }
    render::ChartImageOptions options;
    options.supersampling = args->supersampling;
    options.showControlEdges = !args->noEdges;
    auto image = render::renderChartImage(*s.atlas, scene, cam, options);
    if (!image) throw BadInput{"cancelled"};
    double covered = 0;
    for (size_t i = 3; i < image->pixels.size(); i += 4) covered += image->pixels[i];
    if (covered == 0)
      throw BadInput{(args->camera.empty() ? std::string("the framing camera") : args->camera) +
                     ": the camera does not see the surface"};
    orBadInput(io::writeImage(*image, args->output));
    std::printf("%s: %d charts, %dx%d, surface covers %.1f%% of the picture\n",
                args->output.c_str(), s.atlas->chartCount(), cam.width(), cam.height(),
                100.0 * covered / (double(cam.width()) * cam.height()));
  });
}

}  // namespace aspect::cli
