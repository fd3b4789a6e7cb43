// aspect new / add-view / render: projects and the reference renderer (DESIGN.md section 5).

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "aspect/capture/snapshot.h"
#include "aspect/compress/image_representation.h"
#include "aspect/io/image_io.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "cli_support.h"
#include "project_session.h"

namespace aspect::cli {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void addNew(CLI::App& app) {
  auto* cmd = app.add_subcommand("new", "Create a project on a control mesh");
  struct Args {
    std::string mesh, output;
    bool force = false;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--mesh", args->mesh, "Control mesh (OBJ)")->required();
  cmd->add_option("-o,--output", args->output, "The project manifest to write (NAME.aspect)")
      ->required();
  cmd->add_flag("--force", args->force, "Replace an existing project");
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    refuseProjectOutput(args->output, /*manifestAllowed=*/true);
    auto refuseExisting = [&] {
      if (std::filesystem::exists(args->output) && !args->force)
        throw BadInput{args->output + ": already exists (use --force to replace it)"};
    };
    refuseExisting();
    const LoadedSurface s = loadSurface(args->mesh);  // refuse meshes that will not work
    const project::ProjectLock lock = lockForWriting(args->output, "new", args->wait);
    refuseExisting();  // again, now that no other program can be making it
    project::Project p = orBadInput(project::Project::create(args->mesh));
    orBadInput(p.save(args->output));
    std::printf("%s: new project on %s (%d faces, %d charts)\n", args->output.c_str(),
                args->mesh.c_str(), s.mesh().faceCount(), s.atlas->chartCount());
  });
}

void addAddView(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "add-view",
      "Add a view (a camera, and optionally the image seen from it, captured as samples)");
  struct Args {
    std::string project, name, camera, image, mask;
    float alphaThreshold = 0.5f;
    bool replace = false;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("--name", args->name, "View name: letters, digits, '_', '.', '-'")->required();
  cmd->add_option("--camera", args->camera, "Camera JSON (see README)")->required();
  auto* imageOption = cmd->add_option(
      "--image", args->image,
      "Image seen from the camera (any format OpenImageIO reads; its size must match "
      "the camera's). Its alpha, if any, limits the pixels that count");
  cmd->add_option("--mask", args->mask, "Image whose first channel limits the pixels that count")
      ->needs(imageOption);
  cmd->add_option("--alpha-threshold", args->alphaThreshold,
                  "Alpha (and mask) at or above which a pixel counts")
      ->check(unitInterval())
      ->needs(imageOption);
  cmd->add_flag("--replace", args->replace, "Replace a view of the same name");
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    ProjectSession s = ProjectSession::openForWriting(args->project, "add-view", args->wait);
    const camera::Camera cam = orBadInput(camera::Camera::load(args->camera));
    if (s.project.findView(args->name)) {
      if (!args->replace)
        throw BadInput{args->project + ": a view named \"" + args->name +
                       "\" exists (use --replace to replace it)"};
      s.project.removeView(args->name);
    }
    std::vector<samples::Sample> captured;
    capture::SnapshotStats stats;
    const auto start = std::chrono::steady_clock::now();
    project::View* view = orBadInput(s.project.addView(args->name, cam));
    if (!args->image.empty()) {
      const io::ImageRGBA image = orBadInput(io::readImage(args->image));
      std::optional<io::ImageRGBA> mask;
      if (!args->mask.empty()) mask = orBadInput(io::readImage(args->mask));
      capture::SnapshotOptions options;
      options.alphaThreshold = args->alphaThreshold;
      options.mask = mask ? &*mask : nullptr;
      options.maskName = args->mask;
      captured = orBadInput(capture::captureSnapshot(
          *s.surface.atlas, *s.scene, cam, image, view->source, args->image, options, {}, &stats));
      view->image = std::filesystem::absolute(args->image);
      view->samples = std::move(captured);
    }
    const double seconds = secondsSince(start);
    s.save();
    if (args->image.empty())
      std::printf("%s: view \"%s\" (camera only, %dx%d)\n", args->project.c_str(),
                  args->name.c_str(), cam.width(), cam.height());
    else
      std::printf("%s: view \"%s\": %ld samples from %ld of %ld pixels in %.2f s\n",
                  args->project.c_str(), args->name.c_str(), stats.samples, stats.hitPixels,
                  stats.pixels, seconds);
  });
}

void addRender(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render", "Render the project from a camera: every pixel ray cast and reconstructed");
  struct Args {
    std::string project, camera, output, method = "lwr", fit = "constant";
    int k = 0, width = 0, height = 0, supersampling = 1, bins = 3, cells = 0, directions = 0;
    bool yiq = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  cmd->add_option("--camera", args->camera, "Camera JSON (see README)")->required();
  cmd->add_option("-o,--output", args->output,
                  "Output image (.png, .jpg, .exr); RGBA, alpha = surface coverage")
      ->required();
  cmd->add_option("-k,--samples-per-direction", args->k,
                  "Samples per direction: 1 switches crisply between views, 4 to 6 blend them "
                  "(default: the project's setting)")
      ->check(CLI::Range(1, 64));
  auto* bins = cmd->add_option("--direction-bins", args->bins,
                               "Direction bins gathered per query (at least k; the report uses 3 "
                               "to 5; default 3, or k if larger)")
                   ->check(CLI::Range(1, 16));
  cmd->add_flag("--yiq", args->yiq,
                "Intensity from samples pointing the right way, colour from the samples closest "
                "on the surface");
  cmd->add_option("--fit", args->fit, "Local model: constant (weighted mean) or linear")
      ->check(CLI::IsMember({"constant", "linear"}))
      ->capture_default_str();
  cmd->add_option("--method", args->method,
                  "Reconstruction: lwr (the regression at every pixel) or image (the seed's image "
                  "representation, baked from LWR and interpolated from sixteen pixels)")
      ->check(CLI::IsMember({"lwr", "image"}))
      ->capture_default_str();
  cmd->add_option("--cells", args->cells,
                  "image: cells along each axis of every chart (default: from the samples)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--directions", args->directions,
                  "image: direction pixels along each axis of a cell (default: from the samples)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--width", args->width, "Image width (overrides the camera's, scaling it)")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--height", args->height, "Image height")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--supersampling", args->supersampling,
                  "Rays per pixel along each axis (1 reproduces imported views pixel for pixel)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->callback([args, bins] {
    refuseProjectOutput(args->output);
    ProjectSession s = ProjectSession::open(args->project);
    const camera::Camera cam =
        resizedCamera(orBadInput(camera::Camera::load(args->camera)), args->width, args->height);
    if (s.store->sampleCount() == 0)
      throw BadInput{args->project +
                     ": the project has no samples yet (add a view with an image first)"};
    render::ReconstructionRenderOptions options;
    const int k = args->k > 0 ? args->k : s.project.settings().samplesPerDirection;
    if (bins->count() > 0 && args->bins < k)
      throw BadInput{"--direction-bins " + std::to_string(args->bins) +
                     " is less than the samples per direction, " + std::to_string(k) +
                     "; it must be at least k"};
    options.reconstruct.samplesPerDirection = k;
    options.reconstruct.directionBins = bins->count() > 0 ? args->bins : std::max(3, k);
    options.reconstruct.yiq = args->yiq || s.project.settings().yiq;
    options.reconstruct.fit =
        args->fit == "linear" ? reconstruct::FitModel::Linear : reconstruct::FitModel::Constant;
    options.supersampling = args->supersampling;
    const reconstruct::Reconstructor reconstructor(*s.store);
    render::ReconstructionRenderStats stats;
    std::optional<compress::ImageRepresentation> representation;
    if (args->method == "image") {
      compress::BakeOptions bake;
      bake.reconstruct = options.reconstruct;
      bake.layout.fixedCells = args->cells;
      bake.layout.fixedDirections = args->directions;
      compress::BakeStats bakeStats;
      representation = compress::ImageRepresentation::bake(reconstructor, bake, {}, &bakeStats);
      std::printf(
          "baked %ld pixels (%ld from samples, %ld reconstructed, %ld empty cells) in %.2f s\n",
          bakeStats.pixels, bakeStats.projectedPixels, bakeStats.reconstructedPixels,
          bakeStats.emptyCells, bakeStats.seconds);
    }
    const auto start = std::chrono::steady_clock::now();
    auto image =
        representation
            ? render::renderRadiance([&](const subd::PtexCoord& p,
                                         const Vec3& d) { return representation->radiance(p, d); },
                                     *s.scene, cam, options, {}, &stats)
            : render::renderReconstruction(reconstructor, *s.scene, cam, options, {}, &stats);
    if (!image) throw BadInput{"cancelled"};
    const double seconds = secondsSince(start);
    if (stats.hits == 0) throw BadInput{args->camera + ": the camera does not see the surface"};
    orBadInput(io::writeImage(*image, args->output));
    std::printf(
        "%s: %dx%d, samples per direction %d%s, %ld of %ld rays hit, %ld without samples, "
        "%.2f s\n",
        args->output.c_str(), cam.width(), cam.height(), options.reconstruct.samplesPerDirection,
        options.reconstruct.yiq ? ", YIQ" : "", stats.hits, stats.rays, stats.holes, seconds);
  });
}

}  // namespace

void addProjectCommands(CLI::App& app) {
  addNew(app);
  addAddView(app);
  addRender(app);
}

}  // namespace aspect::cli
