// aspect bench compress: the seed's representations side by side (section 7, Tables 1 and 2). The
// image representation stored as JPEG, PNG and EXR, and the 4D wavelets (Haar and the smooth CDF
// 5/3) at several steps, each with its size in bytes and its PSNR beside LWR's own on the same
// views: the fish's nine imported views against the drawings and the views between them against
// LWR; the sphere's novel views against the ground truth, per material; the torus from inside its
// hole. And what a query costs
// in each beside LWR.

#include <unistd.h>
#include <chrono>
#include <cstdio>

#include "aspect/compress/fitted_representation.h"
#include "aspect/compress/image_representation.h"
#include "aspect/compress/image_representation_file.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/io/image_metrics.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "aspect/scene/synthetic_experiment.h"
#include "bench.h"
#include "bench_fish.h"
#include "cli_support.h"

namespace aspect::cli {
namespace {

namespace fs = std::filesystem;
using compress::ImageRepresentation;

// A scratch folder, removed with everything in it at the end of the run.
struct ScratchFolder {
  fs::path path = fs::temp_directory_path() / ("aspect-bench-compress-" + std::to_string(getpid()));
  ScratchFolder() { fs::create_directories(path); }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// The representation as a project stores it (layout and pages) and as a reader gets it back.
std::pair<uintmax_t, ImageRepresentation> storeAndRead(const ImageRepresentation& rep,
                                                       compress::PixelFormat format,
                                                       const fs::path& folder) {
  compress::StoreOptions stored;
  stored.format = format;
  stored.jpegQuality = 90;
  const fs::path layout =
      folder / (std::string("stored-") + compress::extensionOf(format) + ".json");
  orBadInput(compress::writeImageRepresentation(rep, layout, stored));
  const uintmax_t bytes = orBadInput(compress::readImageRepresentationInfo(layout)).bytes;
  return {bytes, orBadInput(compress::readImageRepresentation(layout, rep.atlas()))};
}

render::RadianceFunction radianceOf(const ImageRepresentation& rep) {
  return [&rep](const subd::PtexCoord& p, const Vec3& d) { return rep.radiance(p, d); };
}

// The mean PSNR over views (identical pictures count as 100 dB: JSON has no infinity).
double meanPsnr(const std::vector<io::ImageRGBA>& pictures,
                const std::vector<io::ImageRGBA>& references) {
  double sum = 0.0;
  io::CompareOptions compare;
  compare.silhouetteMargin = 2;
  for (size_t v = 0; v < pictures.size(); ++v)
    sum += std::min(orBadInput(io::compareImages(pictures[v], references[v], compare)).psnr, 100.0);
  return pictures.empty() ? 0.0 : sum / double(pictures.size());
}

double rounded(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

// The wavelets and steps measured; the first step's figures also go under the plain names.
struct WaveletSetting {
  compress::Wavelet wavelet;
  const char* name;  // in the figures' names
};
constexpr WaveletSetting kWavelets[] = {{compress::Wavelet::Haar, "haar"},
                                        {compress::Wavelet::Cdf53, "smooth"}};
std::vector<double> waveletSteps(bool quick) {
  const double standard = compress::WaveletOptions{}.step;
  if (quick) return {standard};
  return {standard, 0.004, 0.064};
}
std::string stepName(double step) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", step);
  return text;
}

// The seed's networks and mixture (sections 7.3 and 7.4), at their default sizes.
constexpr compress::FittedModel kFittedModels[] = {compress::FittedModel::Network5,
                                                   compress::FittedModel::Network4,
                                                   compress::FittedModel::Mixture};

// Trains `model` on the store and adds its size, training time and fit to the figures under
// `prefix` (e.g. "fish_network5"); the --quick run trains for fewer epochs.
compress::FittedRepresentation fittedFigures(const samples::SampleStore& store,
                                             compress::FittedModel model, bool quick,
                                             const std::string& prefix, const std::string& suffix,
                                             nlohmann::json& figures) {
  compress::FitOptions options;
  options.model = model;
  if (quick) options.epochs = 8;
  compress::FitStats stats;
  auto fitted = compress::FittedRepresentation::fit(store, options, {}, &stats);
  if (!fitted) throw BadInput{"training cancelled"};
  figures[prefix + "_bytes" + suffix] = stats.bytes;
  figures[prefix + "_train_seconds" + suffix] = stats.seconds;
  figures[prefix + "_sample_rms" + suffix] = rounded(stats.rmsAfter);
  figures[prefix + "_sample_rms_of_the_mean" + suffix] = rounded(stats.rmsBefore);
  return std::move(*fitted);
}

// A step coarse enough for Haar's blocks to show, for the pictures.
constexpr double kPictureStep = 0.25;

compress::WaveletRepresentation waveletOf(const ImageRepresentation& image,
                                          compress::Wavelet wavelet, double step,
                                          compress::WaveletStats* stats) {
  compress::WaveletOptions options;
  options.wavelet = wavelet;
  options.step = step;
  auto w = orBadInput(compress::WaveletRepresentation::compress(image, options, {}, stats));
  return w;
}

// The fish: its nine drawings, at one sample per direction.
void benchFish(const CompressBenchOptions& options, nlohmann::json& figures) {
  LoadedSurface s = loadSurface(options.fishMesh);
  const raycast::RayScene scene =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.limit)));
  samples::SampleStore store(*s.atlas);
  FishViews fish = captureFishViews(s, scene, options.fishViews, store);
  std::vector<camera::Camera> between = fishBetweenCameras(options.fishViews);
  if (options.quick) {
    fish.cameras.erase(fish.cameras.begin() + 3, fish.cameras.end());
    fish.drawings.erase(fish.drawings.begin() + 3, fish.drawings.end());
    between.erase(between.begin() + 2, between.end());
  }
  const reconstruct::Reconstructor lwr(store);
  const render::ReconstructionRenderOptions ro;  // one sample per direction
  auto renderAll = [&](const std::vector<camera::Camera>& cameras,
                       const render::RadianceFunction& radiance) {
    std::vector<io::ImageRGBA> pictures;
    for (const camera::Camera& cam : cameras)
      pictures.push_back(*render::renderRadiance(radiance, scene, cam, ro));
    return pictures;
  };
  const render::RadianceFunction byLwr = [&](const subd::PtexCoord& p, const Vec3& d) {
    return lwr.radiance(p, d, ro.reconstruct);
  };
  const std::vector<io::ImageRGBA> lwrBetween = renderAll(between, byLwr);
  figures["fish_samples"] = store.sampleCount();
  figures["fish_lwr_psnr_db"] = rounded(meanPsnr(renderAll(fish.cameras, byLwr), fish.drawings));
  // Both quality figures of one representation: imported views against the drawings, views
  // between them against LWR.
  auto quality = [&](const std::string& name, const ImageRepresentation& rep) {
    figures[name + "_psnr_db"] =
        rounded(meanPsnr(renderAll(fish.cameras, radianceOf(rep)), fish.drawings));
    figures[name + "_psnr_db_between"] =
        rounded(meanPsnr(renderAll(between, radianceOf(rep)), lwrBetween));
  };

  ScratchFolder scratch;
  for (double budget :
       options.quick ? std::vector<double>{0.0} : std::vector<double>{0.0, 8.0, 2.0}) {
    compress::BakeOptions bake;
    if (budget > 0) bake.layout.maxPixelsPerSample = budget;
    const auto start = std::chrono::steady_clock::now();
    const auto image = ImageRepresentation::bake(lwr, bake);
    if (!image) throw BadInput{"bake cancelled"};
    const std::string suffix = budget > 0 ? "_budget" + stepName(budget) : "";
    figures["fish_image_bake_seconds" + suffix] = secondsSince(start);
    figures["fish_image_pixels" + suffix] = image->pixelCount();
    figures["fish_image_float_bytes" + suffix] = image->floatBytes();
    const auto [jpegBytes, jpeg] = storeAndRead(*image, compress::PixelFormat::Jpeg, scratch.path);
    figures["fish_image_jpeg90_bytes" + suffix] = jpegBytes;
    quality("fish_image_jpeg90" + std::string(suffix), jpeg);
    if (budget > 0) continue;

    // The default layout: every stored form and every wavelet.
    figures["paper_table2_fish_float_bytes"] = kPaperFishFloats * sizeof(float);
    figures["fish_size_target_bytes"] = kPaperFishFloats * sizeof(float) / 20;
    quality("fish_image", *image);
    // (--quick leaves them out: PNG and EXR pages of the fish's 25 million pixels take most of a
    // minute to write)
    using Stored = std::pair<compress::PixelFormat, const char*>;
    const std::vector<Stored> formats = {{compress::PixelFormat::Png, "png"},
                                         {compress::PixelFormat::Exr, "exr"}};
    for (const auto& [format, name] : options.quick ? std::vector<Stored>{} : formats) {
      const auto [bytes, stored] = storeAndRead(*image, format, scratch.path);
      figures[std::string("fish_image_") + name + "_bytes"] = bytes;
      quality(std::string("fish_image_") + name, stored);
    }
    const std::vector<double> steps = waveletSteps(options.quick);
    for (const WaveletSetting& w : kWavelets)
      for (size_t i = 0; i < steps.size(); ++i) {
        compress::WaveletStats stats;
        const auto wavelet = waveletOf(*image, w.wavelet, steps[i], &stats);
        const auto decodeStart = std::chrono::steady_clock::now();
        const ImageRepresentation decoded = wavelet.decode();
        const double decodeSeconds = secondsSince(decodeStart);
        // Every step under its own name; the default step's also under the plain one.
        for (const std::string& stepSuffix : {"_step" + stepName(steps[i]), std::string()}) {
          if (stepSuffix.empty() && i > 0) continue;
          const std::string name = std::string("fish_wavelet_") + w.name + stepSuffix;
          figures[name + "_bytes"] = stats.bytes;
          figures[name + "_kept_fraction"] =
              rounded(double(stats.kept) / double(stats.coefficients));
          figures[name + "_compress_seconds"] = stats.seconds;
          figures[name + "_decode_seconds"] = decodeSeconds;
          quality(name, decoded);
        }
      }

    for (compress::FittedModel model : kFittedModels) {
      const std::string name = std::string("fish_") + compress::fittedModelName(model);
      const auto fitted = fittedFigures(store, model, options.quick, name, "", figures);
      const render::RadianceFunction byModel = [&](const subd::PtexCoord& p, const Vec3& d) {
        return fitted.radiance(p, d);
      };
      figures[name + "_psnr_db"] =
          rounded(meanPsnr(renderAll(fish.cameras, byModel), fish.drawings));
      figures[name + "_psnr_db_between"] =
          rounded(meanPsnr(renderAll(between, byModel), lwrBetween));
    }

    // Table 1: a query's cost, LWR against the image lookup (a wavelet is decoded into the image
    // grid once, then looked up as the image is; the decode is timed above).
    const auto queries = betweenQueries(scene, options.fishViews, options.quick ? 5000 : 100000);
    const double minSeconds = options.quick ? 0.05 : 0.5;
    reconstruct::ReconstructOptions k4;
    k4.samplesPerDirection = 4;
    k4.directionBins = 4;
    const double imageRate =
        queryRate(queries, 2, minSeconds, [&](auto& p, auto& d) { return image->radiance(p, d); });
    const double lwr1 = queryRate(queries, 2, minSeconds, [&](auto& p, auto& d) {
      return lwr.radiance(p, d, ro.reconstruct);
    });
    const double lwr4 =
        queryRate(queries, 2, minSeconds, [&](auto& p, auto& d) { return lwr.radiance(p, d, k4); });
    figures["fish_image_lookups_per_second_2_threads"] = imageRate;
    figures["fish_lwr_vs_image_time_per_query"] = imageRate / lwr1;
    figures["fish_lwr_k4_vs_image_time_per_query"] = imageRate / lwr4;
  }
}

// One synthetic experiment: LWR from one of its stores against the ground truth at `cameras`, and
// every representation baked or fitted from the same store beside it, as figures named
// PREFIX_<representation>_..._SUFFIX.
struct ExperimentRun {
  std::string prefix, suffix;  // "sphere", "_plastic"
  scene::CaptureStyle style = scene::CaptureStyle::Snapshot;
  reconstruct::ReconstructOptions lwr;
  fs::path picture;  // empty: none
};

void measureExperiment(scene::SyntheticExperiment& experiment,
                       const std::vector<camera::Camera>& cameras, const ExperimentRun& run,
                       bool quick, const fs::path& scratch, nlohmann::json& figures,
                       nlohmann::json& pictures) {
  const std::string& m = run.suffix;
  std::vector<io::ImageRGBA> truths, byLwr;
  for (const camera::Camera& cam : cameras) {
    truths.push_back(experiment.truth(cam));
    byLwr.push_back(experiment.renderAspect(cam, run.style, run.lwr));
  }
  auto score = [&](const std::vector<io::ImageRGBA>& rendered) {
    double sum = 0.0;
    for (size_t v = 0; v < rendered.size(); ++v)
      sum += std::min(orBadInput(scene::compareToTruth(truths[v], rendered[v])).psnr, 100.0);
    return rounded(sum / double(std::max<size_t>(rendered.size(), 1)));
  };
  auto renderAll = [&](const render::RadianceFunction& radiance) {
    std::vector<io::ImageRGBA> out;
    for (const camera::Camera& cam : cameras)
      out.push_back(experiment.renderRadiance(cam, radiance));
    return out;
  };
  figures[run.prefix + "_lwr_psnr_db" + m] = score(byLwr);
  const samples::SampleStore& store = experiment.store(run.style);
  const reconstruct::Reconstructor reconstructor(store);
  compress::BakeOptions bake;
  bake.reconstruct = run.lwr;
  const auto image = ImageRepresentation::bake(reconstructor, bake);
  if (!image) throw BadInput{"bake cancelled"};
  const std::vector<io::ImageRGBA> byImage = renderAll(radianceOf(*image));
  figures[run.prefix + "_image_psnr_db" + m] = score(byImage);
  figures[run.prefix + "_image_float_bytes" + m] = image->floatBytes();
  const auto [jpegBytes, jpeg] = storeAndRead(*image, compress::PixelFormat::Jpeg, scratch);
  figures[run.prefix + "_image_jpeg90_bytes" + m] = jpegBytes;
  figures[run.prefix + "_image_jpeg90_psnr_db" + m] = score(renderAll(radianceOf(jpeg)));
  std::vector<io::ImageRGBA> coarse;  // at kPictureStep, per wavelet
  for (const WaveletSetting& w : kWavelets) {
    const std::vector<double> steps = waveletSteps(quick);
    for (size_t i = 0; i < steps.size(); ++i) {
      compress::WaveletStats stats;
      const auto decoded = waveletOf(*image, w.wavelet, steps[i], &stats).decode();
      const std::vector<io::ImageRGBA> rendered = renderAll(radianceOf(decoded));
      const std::string name = run.prefix + "_wavelet_" + w.name;
      for (const std::string& suffix : {std::string("_step") + stepName(steps[i]), std::string()}) {
        if (suffix.empty() && i > 0) continue;  // the plain names are the default step's
        figures[name + "_psnr_db" + m + suffix] = score(rendered);
        figures[name + "_bytes" + m + suffix] = stats.bytes;
      }
    }
    if (!run.picture.empty())
      coarse.push_back(experiment.renderRadiance(
          cameras[0], radianceOf(waveletOf(*image, w.wavelet, kPictureStep, nullptr).decode())));
  }
  for (compress::FittedModel model : kFittedModels) {
    const std::string name = run.prefix + "_" + compress::fittedModelName(model);
    const auto fitted = fittedFigures(store, model, quick, name, m, figures);
    figures[name + "_psnr_db" + m] = score(
        renderAll([&](const subd::PtexCoord& p, const Vec3& d) { return fitted.radiance(p, d); }));
  }
  if (!run.picture.empty()) {
    // Truth, LWR, the image and the two wavelets at a coarse step, for the first camera.
    orBadInput(io::writeImage(
        pictureSheet({&truths[0], &byLwr[0], &byImage[0], &coarse[0], &coarse[1]}, 5),
        run.picture));
    pictures.push_back(run.picture.string());
  }
}

// The sphere: the report's experiment (section 8.1), its novel views against the ground truth,
// at the report's settings: four samples per direction, YIQ for all but the textured material.
void benchSphere(const CompressBenchOptions& options, nlohmann::json& figures,
                 nlohmann::json& pictures) {
  LoadedSurface s = loadSurface(options.sphereMesh);
  const raycast::RayScene object =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.limit)));
  const auto snapshots = orBadInput(scene::loadCameraFolder(options.experiment / "snapshots"));
  std::vector<camera::Camera> novel;
  for (const auto& view : orBadInput(scene::loadCameraFolder(options.experiment / "novel")))
    if (!options.quick || novel.size() < 2) novel.push_back(view.camera);
  ScratchFolder scratch;
  for (const std::string& material : options.materials) {
    scene::SyntheticExperiment experiment = orBadInput(scene::SyntheticExperiment::create(
        *s.limit, *s.atlas, object, orBadInput(scene::materialByName(material)), snapshots,
        nullptr));
    ExperimentRun run;
    run.prefix = "sphere";
    run.suffix = "_" + material;
    run.lwr.samplesPerDirection = 4;
    run.lwr.directionBins = 4;
    run.lwr.yiq = material != "textured";
    if (!options.pictures.empty())
      run.picture = options.pictures / ("wavelets-" + material + ".png");
    measureExperiment(experiment, novel, run, options.quick, scratch.path, figures, pictures);
  }
}

// The torus seen from inside its hole (the abstract's example) and through it, from a uniform
// capture of the plastic material (as bench synthetic measures it).
void benchTorus(const CompressBenchOptions& options, nlohmann::json& figures,
                nlohmann::json& pictures) {
  LoadedSurface t = loadSurface(options.torusMesh);
  const raycast::RayScene object =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*t.limit)));
  const camera::Camera inside =
      orBadInput(camera::Camera::load(options.experiment / "torus-inside.camera.json"));
  const camera::Camera through =
      orBadInput(camera::Camera::load(options.experiment / "torus-through-hole.camera.json"));
  capture::UniformOptions uniform;
  uniform.pointsPerSide = options.quick ? 3 : 6;
  uniform.directionFrequency = options.quick ? 3 : 4;
  scene::SyntheticExperiment experiment = orBadInput(scene::SyntheticExperiment::create(
      *t.limit, *t.atlas, object, orBadInput(scene::materialByName("plastic")),
      {{"through-hole", through}}, &uniform));
  ExperimentRun run;
  run.prefix = "torus";
  run.suffix = "_plastic";
  run.style = scene::CaptureStyle::Uniform;
  run.lwr.samplesPerDirection = 4;
  run.lwr.directionBins = 4;
  if (!options.pictures.empty()) run.picture = options.pictures / "wavelets-torus.png";
  ScratchFolder scratch;
  measureExperiment(experiment, {inside, through}, run, options.quick, scratch.path, figures,
                    pictures);
}

}  // namespace

nlohmann::json benchCompress(const CompressBenchOptions& options) {
  if (!options.pictures.empty()) fs::create_directories(options.pictures);
  nlohmann::json figures, pictures = nlohmann::json::array();
  const auto start = std::chrono::steady_clock::now();
  benchFish(options, figures);
  figures["fish_seconds"] = secondsSince(start);
  if (!options.materials.empty()) benchSphere(options, figures, pictures);
  if (!options.torusMesh.empty()) benchTorus(options, figures, pictures);
  return {{"benchmark", "compress"},
          {"machine", machineDescription()},
          {"inputs",
           {{"fish", options.fishMesh.string()},
            {"fish_views", options.fishViews.string()},
            {"sphere", options.sphereMesh.string()},
            {"experiment", options.experiment.string()},
            {"torus", options.torusMesh.string()},
            {"materials", options.materials},
            {"wavelet_steps", waveletSteps(options.quick)},
            {"quick", options.quick}}},
          {"picture_wavelet_step", kPictureStep},
          {"pictures", pictures},
          {"figures", figures}};
}

}  // namespace aspect::cli
