// aspect bench image: the image representation and the fast path on the fish and its nine
// drawings, each figure beside its baseline in the same run: LWR queries against image lookups,
// the bake, the stored sizes against the report's Table 2, quality at the imported views, the
// per-eye slice's refill, the OpenGL frame times (slice and full shader), and incremental updates
// (one view, brush dabs) against the bake from scratch.

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <random>

#include "aspect/capture/snapshot.h"
#include "aspect/compress/image_representation.h"
#include "aspect/compress/image_representation_file.h"
#include "aspect/drawable/chart_mesh.h"
#include "aspect/drawable/eye_slice.h"
#include "aspect/gpu/headless_context.h"
#include "aspect/gpu/surface_renderer.h"
#include "aspect/io/image_metrics.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "bench.h"
#include "bench_fish.h"
#include "cli_support.h"

namespace aspect::cli {
namespace {

camera::Camera orbitCamera(const Bounds3& b, double azimuthDegrees, int width, int height) {
  const double a = azimuthDegrees * kPi / 180, e = 20 * kPi / 180;
  const Vec3 dir(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  return orBadInput(camera::Camera::lookAt(b.center() + 1.1 * b.diagonal() * dir, b.center(),
                                           Vec3::UnitY(), 40.0, width, height));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

nlohmann::json benchImage(const ImageBenchOptions& options) {
  const double minSeconds = options.quick ? 0.05 : 0.5;
  LoadedSurface s = loadSurface(options.mesh);
  raycast::RayScene scene =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.limit)));
  nlohmann::json figures;

  samples::SampleStore store(*s.atlas);
  const FishViews fish = captureFishViews(s, scene, options.views, store);
  const std::vector<camera::Camera>& cams = fish.cameras;
  const std::vector<io::ImageRGBA>& drawings = fish.drawings;
  figures["samples"] = store.sampleCount();
  const reconstruct::Reconstructor lwr(store);

  // The bake (what `aspect bake` does), at one sample per direction.
  compress::BakeOptions bake;
  bake.layout.fixedCells = options.cells;
  bake.layout.fixedDirections = options.directions;
  if (options.pixelsPerSample > 0) bake.layout.maxPixelsPerSample = options.pixelsPerSample;
  compress::BakeStats bakeStats;
  auto start = std::chrono::steady_clock::now();
  const auto rep = compress::ImageRepresentation::bake(lwr, bake, {}, &bakeStats);
  if (!rep) throw BadInput{"bake cancelled"};
  figures["bake_seconds"] = secondsSince(start);
  figures["image_pixels"] = rep->pixelCount();
  figures["image_pixels_per_sample"] = double(rep->pixelCount()) / double(store.sampleCount());
  // How far lookups at the samples are from the samples' colours, before and after the fit.
  figures["bake_rms_before_fit"] = bakeStats.rmsBeforeFit;
  figures["bake_rms_after_fit"] = bakeStats.rmsAfterFit;
  figures["fish_image_float_bytes"] = rep->floatBytes();
  figures["paper_table2_fish_float_bytes"] = kPaperFishFloats * sizeof(float);
  {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("aspect-bench-image-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    for (auto [format, name] : {std::pair{compress::PixelFormat::Jpeg, "fish_image_jpeg90_bytes"},
                                std::pair{compress::PixelFormat::Exr, "fish_image_exr_bytes"}}) {
      compress::StoreOptions stored;
      stored.format = format;
      stored.jpegQuality = 90;
      orBadInput(compress::writeImageRepresentation(*rep, dir / "fish.json", stored));
      figures[name] = orBadInput(compress::readImageRepresentationInfo(dir / "fish.json")).bytes;
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }

  // Query rates: LWR (k = 1, the bake's, and k = 4) against the image lookup, same queries.
  const std::vector<SurfaceQuery> queries =
      betweenQueries(scene, options.views, options.quick ? 5000 : 100000);
  reconstruct::ReconstructOptions k1, k4;
  k4.samplesPerDirection = 4;
  k4.directionBins = 4;
  for (int threads : {1, 2}) {
    const std::string suffix = threads == 1 ? "_1_thread" : "_2_threads";
    const double image = queryRate(queries, threads, minSeconds,
                                   [&](auto& p, auto& d) { return rep->radiance(p, d); });
    const double lwr1 = queryRate(queries, threads, minSeconds,
                                  [&](auto& p, auto& d) { return lwr.radiance(p, d, k1); });
    const double lwr4 = queryRate(queries, threads, minSeconds,
                                  [&](auto& p, auto& d) { return lwr.radiance(p, d, k4); });
    figures["image_lookups_per_second" + suffix] = image;
    figures["lwr_queries_per_second_k1" + suffix] = lwr1;
    figures["lwr_queries_per_second_k4" + suffix] = lwr4;
    if (threads == 2) {
      // The report's Table 1 puts LWR at 83 to 870 times the image lookup.
      figures["lwr_vs_image_time_per_query"] = image / lwr1;
      figures["lwr_k4_vs_image_time_per_query"] = image / lwr4;
    }
  }

  // Quality at the imported views, one sample per direction, against the drawings.
  std::vector<double> imagePsnr, lwrPsnr;
  for (size_t v = 0; v < cams.size(); ++v) {
    render::ReconstructionRenderOptions ro;
    auto byImage = render::renderRadiance(
        [&](const subd::PtexCoord& p, const Vec3& d) { return rep->radiance(p, d); }, scene,
        cams[v], ro);
    auto byLwr = render::renderReconstruction(lwr, scene, cams[v], ro);
    io::CompareOptions compare;
    compare.silhouetteMargin = 2;
    imagePsnr.push_back(orBadInput(io::compareImages(*byImage, drawings[v], compare)).psnr);
    lwrPsnr.push_back(orBadInput(io::compareImages(*byLwr, drawings[v], compare)).psnr);
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / double(v.size());
  };
  // Identical pictures have an infinite PSNR, which JSON cannot hold: 100 dB stands for it.
  for (std::vector<double>* v : {&imagePsnr, &lwrPsnr})
    for (double& x : *v) x = std::min(x, 100.0);
  figures["fish_image_psnr_db"] = mean(imagePsnr);
  figures["fish_image_psnr_db_worst_view"] = *std::min_element(imagePsnr.begin(), imagePsnr.end());
  figures["fish_lwr_psnr_db"] = mean(lwrPsnr);
  figures["fish_lwr_psnr_db_worst_view"] = *std::min_element(lwrPsnr.begin(), lwrPsnr.end());

  // The per-eye slice: built once, refilled as the eye orbits in 10-degree steps.
  const Bounds3 bounds = scene.tessellation().bounds();
  start = std::chrono::steady_clock::now();
  drawable::EyeSlice slice(*rep);
  figures["slice_build_seconds"] = secondsSince(start);
  figures["slice_texels"] = slice.texelCount();
  std::vector<double> refill, refilledCharts;
  start = std::chrono::steady_clock::now();
  slice.update(drawable::Eye::of(orbitCamera(bounds, 0, 1280, 800)), 0.5);
  figures["slice_first_fill_ms"] = 1e3 * secondsSince(start);
  for (int step = 1; step <= (options.quick ? 4 : 36); ++step) {
    start = std::chrono::steady_clock::now();
    const auto charts =
        slice.update(drawable::Eye::of(orbitCamera(bounds, 10.0 * step, 1280, 800)), 0.5);
    refill.push_back(1e3 * secondsSince(start));
    refilledCharts.push_back(double(charts.size()));
  }
  figures["slice_refill_ms"] = median(refill);
  figures["slice_refill_ms_worst"] = *std::max_element(refill.begin(), refill.end());
  figures["slice_refill_charts"] = median(refilledCharts);

  // OpenGL frames (llvmpipe here): the slice against the full shader, at several sizes.
  auto context = gpu::HeadlessContext::create();
  if (!context) {
    figures["gpu_error"] = context.error().message;
  } else {
    figures["gpu_renderer"] = (*context)->description();
    const drawable::ChartMesh mesh = drawable::ChartMesh::buildForDisplay(
        *s.atlas, [&](int c) { return rep->chart(c).cells > 0; });
    figures["gpu_triangles"] = mesh.triangleCount();
    auto renderer = orBadInput(gpu::SurfaceRenderer::create(mesh));
    orBadInput(renderer->uploadRepresentation(*rep));
    renderer->uploadSlice(slice, {});
    const std::pair<int, int> sizes[] = {{640, 400}, {960, 600}, {1280, 800}, {1920, 1200}};
    for (const auto& [mode, name] :
         {std::pair{gpu::Shading::Slice, "slice"}, std::pair{gpu::Shading::Full, "full"}}) {
      const gpu::Shading shading =
          mode;  // a lambda below uses it (clang 14 cannot capture a binding)
      std::string largest = "none";
      for (auto [w, h] : sizes) {
        const camera::Camera cam = orbitCamera(bounds, 0, w, h);
        const double seconds = secondsPerRun(
            [&] {
              renderer->drawOffscreen(cam, shading);
              renderer->finish();
            },
            minSeconds);
        const std::string size = std::to_string(w) + "x" + std::to_string(h);
        figures["gpu_frame_ms_" + size + "_" + name] = 1e3 * seconds;
        if (w == 1280)
          figures[std::string("gpu_frame_ms_1280x800") +
                  (shading == gpu::Shading::Full ? "_full" : "")] = 1e3 * seconds;
        if (seconds <= 1.0 / 30) largest = size;
      }
      figures[std::string("gpu_largest_size_at_30_fps_") + name] = largest;
    }
    // What the editor draws while the camera moves: the coarser mesh at half the size.
    const drawable::ChartMesh navigation = drawable::ChartMesh::buildForDisplay(
        *s.atlas, [&](int c) { return rep->chart(c).cells > 0; },
        drawable::kNavigationRelativeTolerance, drawable::kNavigationMinSegmentsPerEdge);
    figures["gpu_navigation_triangles"] = navigation.triangleCount();
    auto coarse = orBadInput(gpu::SurfaceRenderer::create(navigation));
    coarse->uploadSlice(slice, {});
    const camera::Camera half = orbitCamera(bounds, 0, 640, 400);
    figures["gpu_frame_ms_640x400_navigation"] =
        1e3 * secondsPerRun(
                  [&] {
                    coarse->drawOffscreen(half, gpu::Shading::Slice);
                    coarse->finish();
                  },
                  minSeconds);
  }

  // Incremental updates, what the editor runs after each edit, each checked against the bake
  // from scratch (bake_seconds is the baseline): the last view removed and added back, then
  // brush dabs, discs 64 pixels across painted from the nine views in turn (the capture of a
  // dab's pixels is timed apart from the update it feeds: rebinning and baking the charts).
  {
    auto sameBake = [](const compress::ImageRepresentation& a,
                       const compress::ImageRepresentation& b) {
      if (a.pageCount() != b.pageCount() || a.chartCount() != b.chartCount()) return false;
      for (int c = 0; c < a.chartCount(); ++c)
        if (a.chartKey(c) != b.chartKey(c) || a.emptyCells(c) != b.emptyCells(c)) return false;
      for (int p = 0; p < a.pageCount(); ++p)
        if (a.page(p) != b.page(p)) return false;
      return true;
    };
    const samples::SourceId last = samples::SourceId(cams.size());
    const auto lastSamples = orBadInput(
        capture::captureSnapshot(*s.atlas, scene, cams.back(), drawings.back(), last, "last"));
    store.removeSource(last);
    compress::BakeStats stats;
    const auto without = compress::ImageRepresentation::update(*rep, lwr, bake, {}, &stats);
    if (!without) throw BadInput{"update cancelled"};
    start = std::chrono::steady_clock::now();
    store.setSource(last, lastSamples);
    auto current = compress::ImageRepresentation::update(*without, lwr, bake, {}, &stats);
    if (!current) throw BadInput{"update cancelled"};
    figures["rebake_one_view_seconds"] = secondsSince(start);
    figures["rebake_one_view_charts_baked"] = stats.bakedCharts;
    figures["rebake_one_view_charts_kept"] = stats.keptCharts;
    figures["rebake_one_view_identical_to_bake"] = sameBake(*current, *rep);

    std::vector<double> update, capture, baked;
    const int dabs = options.quick ? 3 : 18;
    for (int d = 0; d < dabs; ++d) {
      const size_t v = size_t(d) % cams.size();
      const io::ImageRGBA& drawing = drawings[v];
      io::ImageRGBA dab(drawing.width, drawing.height);
      // A disc around a pixel that sees the surface, a different one each turn.
      std::vector<std::pair<int, int>> seen;
      for (int y = 32; y < drawing.height - 32; y += 16)
        for (int x = 32; x < drawing.width - 32; x += 16)
          if (const camera::CameraRay r = cams[v].ray(x + 0.5, y + 0.5);
              scene.intersect({r.origin, r.direction}))
            seen.push_back({x, y});
      if (seen.empty()) continue;
      const auto [cx, cy] = seen[(size_t(d) * 7919) % seen.size()];
      for (int y = 0; y < dab.height; ++y)
        for (int x = 0; x < dab.width; ++x) {
          float* p = dab.at(x, y);
          p[0] = 0.8f, p[1] = 0.3f, p[2] = 0.1f;
          p[3] = (x - cx) * (x - cx) + (y - cy) * (y - cy) <= 32 * 32 ? 1.0f : 0.0f;
        }
      const samples::SourceId source = samples::SourceId(100 + d);
      start = std::chrono::steady_clock::now();
      const auto dabSamples =
          orBadInput(capture::captureSnapshot(*s.atlas, scene, cams[v], dab, source, "dab"));
      capture.push_back(1e3 * secondsSince(start));
      start = std::chrono::steady_clock::now();
      store.setSource(source, dabSamples);
      auto next = compress::ImageRepresentation::update(*current, lwr, bake, {}, &stats);
      if (!next) throw BadInput{"update cancelled"};
      update.push_back(1e3 * secondsSince(start));
      baked.push_back(stats.bakedCharts);
      current = std::move(next);
    }
    figures["dab_update_ms"] = median(update);
    figures["dab_update_ms_worst"] =
        update.empty() ? 0.0 : *std::max_element(update.begin(), update.end());
    figures["dab_capture_ms"] = median(capture);
    figures["dab_charts_baked"] = median(baked);
    const auto scratch = compress::ImageRepresentation::bake(lwr, bake);
    if (!scratch) throw BadInput{"bake cancelled"};
    figures["dab_updates_identical_to_bake"] = sameBake(*current, *scratch);
    for (int d = 0; d < dabs; ++d) store.removeSource(samples::SourceId(100 + d));
  }

  return {{"benchmark", "image"},
          {"machine", machineDescription()},
          {"inputs",
           {{"mesh", options.mesh.string()},
            {"views", options.views.string()},
            {"cells", options.cells},
            {"directions", options.directions},
            {"pixels_per_sample", bake.layout.maxPixelsPerSample},
            {"quick", options.quick}}},
          {"figures", figures}};
}

}  // namespace aspect::cli
