// aspect new / add-view / render / bake: projects, the renderers and the baked image
// representation (DESIGN.md section 5).

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "aspect/asset/gltf_import.h"
#include "aspect/camera/preset_views.h"
#include "aspect/capture/snapshot.h"
#include "aspect/compress/fitted_representation.h"
#include "aspect/compress/image_representation.h"
#include "aspect/compress/representation_cache.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/drawable/eye_slice.h"
#include "aspect/gpu/asset_renderer.h"
#include "aspect/gpu/headless_context.h"
#include "aspect/gpu/surface_renderer.h"
#include "aspect/io/image_io.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "aspect/shaders/shader_sources.h"
#include "camera_args.h"
#include "cli_support.h"
#include "image_args.h"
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

std::string presetNameList() {
  std::string list;
  for (const std::string& name : camera::presetViewNames())
    list += (list.empty() ? "" : ", ") + name;
  return list;
}

std::vector<camera::PresetView> presetViewsOf(const ProjectSession& s, int width, int height) {
  auto views = camera::presetViews(s.scene->tessellation().vertices(),
                                   s.scene->tessellation().frame(), width, height);
  if (views.size() != camera::presetViewNames().size())
    throw BadInput{s.project.meshPath().string() + ": the surface cannot be framed by the presets"};
  return views;
}

camera::Camera presetCamera(const ProjectSession& s, const std::string& name, int width,
                            int height) {
  for (camera::PresetView& view : presetViewsOf(s, width, height))
    if (view.name == name) return view.camera;
  throw BadInput{"add-view: --preset " + name + ": not a preset (" + presetNameList() + ")"};
}

// --preset all: the nine views, camera only, by their own names.
void addPresetViews(ProjectSession& s, const std::string& projectName, int width, int height,
                    bool replace) {
  const std::vector<camera::PresetView> views = presetViewsOf(s, width, height);
  for (const camera::PresetView& preset : views) {
    if (s.project.findView(preset.name) && !replace)
      throw BadInput{projectName + ": a view named \"" + preset.name +
                     "\" exists (use --replace to replace it)"};
  }
  for (const camera::PresetView& preset : views) {
    if (s.project.findView(preset.name)) s.project.removeView(preset.name);
    orBadInput(s.project.addView(preset.name, preset.camera));
  }
  s.save();
  std::printf("%s: %zu preset views (camera only, %dx%d)\n", projectName.c_str(), views.size(),
              width, height);
}

void addAddView(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "add-view",
      "Add a view (a camera, and optionally the image seen from it, captured as samples)");
  struct Args {
    std::string project, name, camera, preset, image, mask;
    int width = camera::kPresetWidth, height = camera::kPresetHeight;
    float alphaThreshold = 0.5f;
    bool replace = false;
    double wait = kDefaultLockWaitSeconds;
    CameraFitArgs fit;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  auto* nameOption =
      cmd->add_option("--name", args->name,
                      "View name: letters, digits, '_', '.', '-' (a preset's own name by default)");
  auto* cameraOption = cmd->add_option("--camera", args->camera, "Camera JSON (see README)");
  auto* presetOption =
      cmd->add_option("--preset", args->preset,
                      "One of the report's nine views of the fish, aimed at the model and framed "
                      "to fit (" +
                          presetNameList() + "), or 'all' for the nine")
          ->excludes(cameraOption);
  cmd->add_option("--width", args->width, "A preset's image width in pixels (default 1024)")
      ->check(CLI::Range(1, camera::kMaxImageSize))
      ->needs(presetOption);
  cmd->add_option("--height", args->height, "A preset's image height in pixels (default 768)")
      ->check(CLI::Range(1, camera::kMaxImageSize))
      ->needs(presetOption);
  auto* imageOption = cmd->add_option(
      "--image", args->image,
      "Image seen from the camera (PNG, JPEG, TIFF, OpenEXR, Radiance HDR, BMP or PNM; its size "
      "must match the camera's). Its alpha, if any, limits the pixels that count");
  cmd->add_option("--mask", args->mask, "Image whose first channel limits the pixels that count")
      ->needs(imageOption);
  cmd->add_option("--alpha-threshold", args->alphaThreshold,
                  "Alpha (and mask) at or above which a pixel counts")
      ->check(unitInterval())
      ->needs(imageOption);
  cmd->add_flag("--replace", args->replace, "Replace a view of the same name");
  addCameraFitOptions(*cmd, args->fit);
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args, nameOption] {
    if (args->camera.empty() && args->preset.empty())
      throw BadInput{"add-view: give the view's camera (--camera C.json) or a preset (--preset)"};
    if (args->preset == "all" &&
        (nameOption->count() > 0 || !args->image.empty() || args->fit.given()))
      throw BadInput{
          "add-view: --preset all adds nine views by their own names, without images or fitting"};
    const auto& names = camera::presetViewNames();
    if (!args->preset.empty() && args->preset != "all" &&
        std::find(names.begin(), names.end(), args->preset) == names.end())
      throw BadInput{"add-view: --preset " + args->preset + ": not a preset (" + presetNameList() +
                     ", or all)"};
    if (args->preset.empty() && nameOption->count() == 0)
      throw BadInput{"add-view: give the view a name (--name)"};
    ProjectSession s = ProjectSession::openForWriting(args->project, "add-view", args->wait);
    if (args->preset == "all")
      return addPresetViews(s, args->project, args->width, args->height, args->replace);
    if (nameOption->count() == 0) args->name = args->preset;
    const camera::Camera cam = fittedCamera(
        args->preset.empty() ? orBadInput(camera::Camera::load(args->camera))
                             : presetCamera(s, args->preset, args->width, args->height),
        args->fit);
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

// The image representation drawn by OpenGL through a headless EGL context: the per-eye slice
// or the full 4D shader.
io::ImageRGBA renderOnGpu(const ProjectSession& s, const compress::ImageRepresentation& rep,
                          const camera::Camera& cam, gpu::Shading shading, int supersampling) {
  auto context = orBadInput(gpu::HeadlessContext::create());
  const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(
      *s.surface.atlas, [&](int c) { return rep.chart(c).cells > 0; });
  auto renderer = orBadInput(gpu::SurfaceRenderer::create(mesh));
  if (shading == gpu::Shading::Full) {
    orBadInput(renderer->uploadRepresentation(rep));
  } else {
    drawable::EyeSlice slice(rep);
    renderer->uploadSlice(slice, slice.update(drawable::Eye::of(cam), 0.0));
  }
  std::printf("OpenGL: %s\n", context->description().c_str());
  return orBadInput(renderer->render(cam, shading, supersampling));
}

// An exported asset drawn by OpenGL through a headless EGL context, as its viewers draw it.
void renderAsset(const std::string& assetPath, const std::string& cameraPath,
                 const std::string& output, gpu::AssetLook look, int width, int height,
                 int supersampling) {
  refuseProjectOutput(output);
  const camera::Camera cam =
      resizedCamera(orBadInput(camera::Camera::load(cameraPath)), width, height);
  asset::ImportedAsset imported = orBadInput(asset::importGltf(assetPath));
  // An asset's shader is code that a damaged or hostile file could make hang the GL: the asset
  // is drawn with this Aspect's own copy of the reference shader, and a difference is named.
  const std::string vertex(shaders::shaderSource("asset.vert"));
  const std::string fragment(shaders::shaderSource("asset.frag"));
  if (imported.vertexShader != vertex || imported.fragmentShader != fragment)
    std::printf("%s: its shader is not this Aspect's; drawn with this Aspect's\n",
                assetPath.c_str());
  imported.vertexShader = vertex;
  imported.fragmentShader = fragment;
  const auto start = std::chrono::steady_clock::now();
  auto context = orBadInput(gpu::HeadlessContext::create());
  auto renderer = orBadInput(gpu::AssetRenderer::create(imported));
  const io::ImageRGBA picture = orBadInput(renderer->render(cam, look, supersampling));
  long hits = 0;
  for (size_t i = 0; i < size_t(picture.width) * picture.height; ++i)
    hits += picture.pixels[i * 4 + 3] > 0.0f;
  if (hits == 0) throw BadInput{cameraPath + ": the camera does not see the asset"};
  orBadInput(io::writeImage(picture, output));
  std::printf("%s: %dx%d, %s of %s, OpenGL (%s), %ld of %d pixels hit, %.2f s\n", output.c_str(),
              cam.width(), cam.height(),
              look == gpu::AssetLook::BaseColour ? "base colour" : "view-dependent",
              assetPath.c_str(), context->description().c_str(), hits, cam.width() * cam.height(),
              secondsSince(start));
}

void addRender(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render", "Render the project from a camera: every pixel ray cast and reconstructed");
  struct Args {
    std::string project, camera, output, method = "lwr", shader = "slice", asset,
                                         look = "view-dependent", wavelet = "cdf53";
    double waveletStep = compress::WaveletOptions{}.step;
    compress::FitOptions fit;
    int networkInputs = 5;
    ReconstructArgs reconstruct;
    LayoutArgs layout;
    int width = 0, height = 0, supersampling = 1;
    bool gpu = false;
  };
  auto args = std::make_shared<Args>();
  auto* projectOption = cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)");
  cmd->add_option("--camera", args->camera, "Camera JSON (see README)")->required();
  cmd->add_option("-o,--output", args->output,
                  "Output image (.png, .jpg, .exr); RGBA, alpha = surface coverage")
      ->required();
  auto* assetOption = cmd->add_option(
      "--asset", args->asset,
      "Draw an exported asset (aspect export) with OpenGL (headless EGL) instead of a project: "
      "through its own shader, or as a plain glTF viewer shows it (--look base-colour)");
  assetOption->excludes(projectOption);
  cmd->add_option("--look", args->look,
                  "--asset: view-dependent (the asset's shader) or base-colour (its fallback "
                  "texture alone)")
      ->check(CLI::IsMember({"view-dependent", "base-colour"}))
      ->capture_default_str();
  addReconstructOptions(*cmd, args->reconstruct);
  auto* method =
      cmd->add_option("--method", args->method,
                      "Reconstruction: lwr (the regression at every pixel), image (the seed's "
                      "image representation, baked from LWR, or the project's bake when it is "
                      "fresh, and interpolated from sixteen pixels) or wavelet (the image "
                      "representation through a 4D wavelet, its small coefficients dropped), "
                      "network (one hidden layer per chart, trained on the samples) or mixture "
                      "(Gaussians per chart, fitted to the samples)")
          ->check(CLI::IsMember({"lwr", "image", "wavelet", "network", "mixture"}))
          ->capture_default_str();
  cmd->add_option("--wavelet", args->wavelet,
                  "--method wavelet: cdf53 (smooth, CDF 5/3) or haar (the seed's, blocky)")
      ->check(CLI::IsMember({"cdf53", "haar"}))
      ->capture_default_str();
  cmd->add_option("--wavelet-step", args->waveletStep,
                  "--method wavelet: the quantizer step in sRGB units; coefficients under it are "
                  "dropped (larger: smaller and coarser)")
      ->check(CLI::Range(1e-5, 1.0))
      ->capture_default_str();
  cmd->add_option("--network-inputs", args->networkInputs,
                  "--method network: 5 (grid point and world direction) or 4 (grid point and the "
                  "direction in the chart's centre frame)")
      ->check(CLI::IsMember({4, 5}))
      ->capture_default_str();
  cmd->add_option("--hidden-units", args->fit.hiddenUnits, "--method network: hidden units")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--gaussians", args->fit.gaussians, "--method mixture: Gaussians per chart")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--epochs", args->fit.epochs,
                  "--method network or mixture: training passes over each chart's samples")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--seed", args->fit.seed, "--method network or mixture: the random seed")
      ->capture_default_str();
  addLayoutOptions(*cmd, args->layout);
  cmd->add_flag("--gpu", args->gpu,
                "Draw the image representation with OpenGL (headless EGL) instead of ray casting "
                "on the CPU; implies --method image");
  cmd->add_option("--shader", args->shader,
                  "--gpu: slice (each chart's texture of the colour toward the eye, one tap a "
                  "pixel: the editor's preview) or full (the 4D lookup per pixel, the reference "
                  "shader of GPUs and the export)")
      ->check(CLI::IsMember({"slice", "full"}))
      ->capture_default_str();
  cmd->add_option("--width", args->width, "Image width (overrides the camera's, scaling it)")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--height", args->height, "Image height")
      ->check(CLI::Range(1, camera::kMaxImageSize));
  cmd->add_option("--supersampling", args->supersampling,
                  "Rays (or GPU samples) per pixel along each axis (1 reproduces imported views "
                  "pixel for pixel)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->callback([args, method, assetOption] {
    if (assetOption->count() > 0)
      return renderAsset(
          args->asset, args->camera, args->output,
          args->look == "base-colour" ? gpu::AssetLook::BaseColour : gpu::AssetLook::ViewDependent,
          args->width, args->height, args->supersampling);
    if (args->project.empty())
      throw BadInput{"render: give a project (or an exported asset with --asset)"};
    if (args->gpu && method->count() > 0 && args->method != "image")
      throw BadInput{"--gpu draws the image representation; it cannot be used with --method " +
                     args->method};
    const bool image = args->gpu || args->method == "image" || args->method == "wavelet";
    refuseProjectOutput(args->output);
    ProjectSession s = ProjectSession::open(args->project);
    const camera::Camera cam =
        resizedCamera(orBadInput(camera::Camera::load(args->camera)), args->width, args->height);
    if (s.store->sampleCount() == 0)
      throw BadInput{args->project +
                     ": the project has no samples yet (add a view with an image first)"};
    render::ReconstructionRenderOptions options;
    options.reconstruct = reconstructOptions(args->reconstruct, s.project.settings());
    options.supersampling = args->supersampling;
    const reconstruct::Reconstructor reconstructor(*s.store);
    std::optional<compress::ImageRepresentation> representation;
    std::optional<compress::FittedRepresentation> fitted;
    if (args->method == "network" || args->method == "mixture") {
      compress::FitOptions fo = args->fit;
      fo.model = args->method == "mixture"  ? compress::FittedModel::Mixture
                 : args->networkInputs == 4 ? compress::FittedModel::Network4
                                            : compress::FittedModel::Network5;
      compress::FitStats fs;
      fitted = compress::FittedRepresentation::fit(*s.store, fo, printProgress("training"), &fs);
      if (!fitted) throw BadInput{"cancelled"};
      std::printf(
          "%s: %d charts, %ld samples, %.2f MB of parameters, RMS %.4f (their mean: %.4f), "
          "%.1f s\n",
          compress::fittedModelName(fo.model), fs.charts, fs.samples, double(fs.bytes) / 1e6,
          fs.rmsAfter, fs.rmsBefore, fs.seconds);
    }
    if (image)
      representation =
          representationFor(s, reconstructor, bakeOptions(options.reconstruct, args->layout));
    if (args->method == "wavelet") {
      compress::WaveletOptions wo;
      wo.wavelet = args->wavelet == "haar" ? compress::Wavelet::Haar : compress::Wavelet::Cdf53;
      wo.step = args->waveletStep;
      compress::WaveletStats ws;
      const auto wavelet = compress::WaveletRepresentation::compress(*representation, wo,
                                                                     printProgress("wavelet"), &ws);
      if (!wavelet) throw BadInput{args->project + ": " + wavelet.error().message};
      std::printf(
          "wavelet representation: %s, step %g, %ld of %ld coefficients kept (%.1f%%), %.2f MB "
          "(the image's pixels as floats: %.2f MB), %.2f s\n",
          compress::waveletName(wo.wavelet), wo.step, ws.kept, ws.coefficients,
          100.0 * double(ws.kept) / double(std::max(ws.coefficients, 1L)), double(ws.bytes) / 1e6,
          double(representation->floatBytes()) / 1e6, ws.seconds);
      representation = wavelet->decode();
    }
    const auto start = std::chrono::steady_clock::now();
    io::ImageRGBA picture;
    long hits = 0, rays = 0, holes = -1;
    if (args->gpu) {
      picture = renderOnGpu(s, *representation, cam,
                            args->shader == "full" ? gpu::Shading::Full : gpu::Shading::Slice,
                            args->supersampling);
      rays = long(picture.width) * picture.height;
      for (int i = 0; i < rays; ++i) hits += picture.pixels[size_t(i) * 4 + 3] > 0.0f;
    } else {
      render::ReconstructionRenderStats stats;
      auto rendered =
          fitted ? render::renderRadiance([&](const subd::PtexCoord& p,
                                              const Vec3& d) { return fitted->radiance(p, d); },
                                          *s.scene, cam, options, {}, &stats)
          : representation
              ? render::renderRadiance(
                    [&](const subd::PtexCoord& p, const Vec3& d) {
                      return representation->radiance(p, d);
                    },
                    *s.scene, cam, options, {}, &stats)
              : render::renderReconstruction(reconstructor, *s.scene, cam, options, {}, &stats);
      if (!rendered) throw BadInput{"cancelled"};
      picture = std::move(*rendered);
      hits = stats.hits;
      rays = stats.rays;
      holes = stats.holes;
    }
    const double seconds = secondsSince(start);
    if (hits == 0) throw BadInput{args->camera + ": the camera does not see the surface"};
    orBadInput(io::writeImage(picture, args->output));
    const std::string holesText =
        holes >= 0 ? ", " + std::to_string(holes) + " without samples" : std::string();
    std::printf(
        "%s: %dx%d, samples per direction %d%s, %s%ld of %ld %s hit%s, %.2f s\n",
        args->output.c_str(), cam.width(), cam.height(), options.reconstruct.samplesPerDirection,
        options.reconstruct.yiq ? ", YIQ" : "",
        args->gpu ? (args->shader == "full" ? "OpenGL full shader, " : "OpenGL slice, ") : "", hits,
        rays, args->gpu ? "pixels" : "rays", holesText.c_str(), seconds);
  });
}

void addBake(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bake",
      "Bake the image representation (seed section 7.2) and keep it in the project, so render "
      "--method image, the editor and export use it until the samples or settings change");
  struct Args {
    std::string project, format = "exr";
    ReconstructArgs reconstruct;
    LayoutArgs layout;
    int quality = 90;
    bool force = false;
    double wait = kDefaultLockWaitSeconds;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("PROJECT", args->project, "Project manifest (NAME.aspect)")->required();
  addReconstructOptions(*cmd, args->reconstruct);
  addLayoutOptions(*cmd, args->layout);
  cmd->add_option("--format", args->format,
                  "Pages as exr (half float, lossless for viewing), png (8-bit sRGB) or jpeg")
      ->check(CLI::IsMember({"exr", "png", "jpeg", "jpg"}))
      ->capture_default_str();
  cmd->add_option("--quality", args->quality, "JPEG quality, 1 to 100")->capture_default_str();
  cmd->add_flag("--force", args->force, "Bake again even when the project's bake is fresh");
  addLockWaitOption(*cmd, args->wait);
  cmd->callback([args] {
    if (args->quality < 1 || args->quality > 100)
      throw BadInput{"--quality " + std::to_string(args->quality) + ": must be 1 to 100"};
    compress::StoreOptions store;
    store.format = orBadInput(compress::parsePixelFormat(args->format));
    store.jpegQuality = args->quality;
    ProjectSession s = ProjectSession::openForWriting(args->project, "bake", args->wait);
    if (s.store->sampleCount() == 0)
      throw BadInput{args->project +
                     ": the project has no samples yet (add a view with an image first)"};
    const compress::BakeOptions options =
        bakeOptions(reconstructOptions(args->reconstruct, s.project.settings()), args->layout);
    store.key = compress::bakeKey(s.project, options);
    const std::filesystem::path layout = compress::cachedLayoutPath(s.manifestPath);
    compress::tidyCache(s.manifestPath);                    // what a killed bake left
    std::optional<compress::ImageRepresentation> previous;  // a stale bake to keep charts from
    if (!args->force) {
      compress::CacheLookup cached =
          compress::lookUpCachedRepresentation(s.manifestPath, store.key, *s.surface.atlas);
      if (cached.representation && cached.info.format == store.format &&
          (store.format != compress::PixelFormat::Jpeg ||
           cached.info.quality == store.jpegQuality)) {
        std::printf("%s: up to date (%.1f MB; --force bakes again)\n", layout.string().c_str(),
                    double(cached.info.bytes) / 1e6);
        return;
      }
      if (cached.stale && cached.info.format == store.format) previous = std::move(cached.stale);
      if (cached.reason != "none" && !cached.representation)
        std::printf("%s: baking again: %s%s\n", layout.string().c_str(), cached.reason.c_str(),
                    previous ? "; the charts whose samples did not change are kept" : "");
    }
    const reconstruct::Reconstructor reconstructor(*s.store);
    compress::BakeStats stats;
    auto rep = previous ? compress::ImageRepresentation::update(*previous, reconstructor, options,
                                                                printProgress("baking"), &stats)
                        : compress::ImageRepresentation::bake(reconstructor, options,
                                                              printProgress("baking"), &stats);
    if (!rep) throw BadInput{"cancelled"};
    orBadInput(compress::storeCachedRepresentation(*rep, s.manifestPath, store));
    const auto info = orBadInput(compress::readImageRepresentationInfo(layout));
    std::printf(
        "%s: %ld pixels (%ld from samples, %ld reconstructed, %ld empty cells), %d pages, "
        "%.1f MB as %s (%.1f MB as floats), baked in %.2f s (%d charts baked, %d kept from the "
        "previous bake)\n",
        layout.string().c_str(), stats.pixels, stats.projectedPixels, stats.reconstructedPixels,
        stats.emptyCells, rep->pageCount(), double(info.bytes) / 1e6,
        compress::extensionOf(store.format), double(rep->floatBytes()) / 1e6, stats.seconds,
        stats.bakedCharts, stats.keptCharts);
  });
}

}  // namespace

void addProjectCommands(CLI::App& app) {
  addNew(app);
  addAddView(app);
  addRender(app);
  addBake(app);
}

}  // namespace aspect::cli
