// aspect bench reconstruct: capture, binning and reconstruction on the fish and its nine drawings,
// with raw Embree on the same rays and a plain nearest-sample lookup as the baselines.

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <mutex>
#include <random>

#include "aspect/capture/snapshot.h"
#include "aspect/io/image_metrics.h"
#include "aspect/reconstruct/reconstructor.h"
#include "aspect/reconstruct/reference_reconstructor.h"
#include "aspect/render/reconstruction_render.h"
#include "bench.h"
#include "bench_fish.h"
#include "cli_support.h"

namespace aspect::cli {
namespace {

using clock_type = std::chrono::steady_clock;

}  // namespace

nlohmann::json benchReconstruct(const BenchOptions& options, const std::filesystem::path& views) {
  const double minSeconds = options.quick ? 0.05 : 0.5;
  LoadedSurface s = loadSurface(options.mesh);
  raycast::RayScene scene =
      orBadInput(raycast::RayScene::create(raycast::Tessellation::build(*s.limit)));
  nlohmann::json figures;

  // Capture every drawing; time the capture against raw Embree on the same camera rays.
  std::vector<camera::Camera> cams;
  std::vector<io::ImageRGBA> images;
  std::vector<std::vector<samples::Sample>> captured;
  double pixels = 0, captureSeconds[2] = {0, 0}, rawSeconds[2] = {0, 0};
  for (const char* name : kFishViews) {
    const auto base = views / name;
    cams.push_back(orBadInput(camera::Camera::load(base.string() + ".camera.json")));
    images.push_back(orBadInput(io::readImage(base.string() + ".png")));
    const samples::SourceId source = samples::SourceId(captured.size() + 1);
    std::vector<samples::Sample> out;
    for (int threads : {1, 2}) {
      captureSeconds[threads - 1] += inArena(threads, [&] {
        return secondsPerRun(
            [&] {
              out = orBadInput(capture::captureSnapshot(*s.atlas, scene, cams.back(), images.back(),
                                                        source, name));
            },
            minSeconds);
      });
      rawSeconds[threads - 1] += inArena(threads, [&] {
        return secondsPerRun([&] { scene.castImageRaw(cams.back()); }, minSeconds);
      });
    }
    pixels += double(cams.back().width()) * cams.back().height();
    captured.push_back(std::move(out));
  }
  for (int threads : {1, 2}) {
    const std::string suffix = threads == 1 ? "_1_thread" : "_2_threads";
    figures["capture_pixels_per_second" + suffix] = pixels / captureSeconds[threads - 1];
    figures["raw_embree_rays_per_second" + suffix] = pixels / rawSeconds[threads - 1];
    figures["capture_vs_raw_embree" + suffix] =
        rawSeconds[threads - 1] / captureSeconds[threads - 1];
  }

  // Binning all nine views, then replacing one (what an editor does when a drawing changes).
  auto start = clock_type::now();
  samples::SampleStore store(*s.atlas);
  for (size_t i = 0; i < captured.size(); ++i)
    store.setSource(samples::SourceId(i + 1), captured[i]);
  figures["bin_all_views_seconds"] = secondsSince(start);
  figures["replace_one_view_seconds"] =
      secondsPerRun([&] { store.setSource(5, captured[4]); }, minSeconds);
  const samples::StoreStatistics stats = store.statistics();
  figures["samples"] = stats.samples;
  figures["bytes_per_sample"] = stats.bytesPerSample();
  figures["bytes_per_sample_record"] = sizeof(samples::BinnedSample);
  figures["direction_bins"] = store.bins().count();
  figures["filled_pairs"] = stats.filledPairs;
  figures["direct_pairs"] = stats.directPairs;

  const std::vector<SurfaceQuery> queries =
      betweenQueries(scene, views, options.quick ? 5000 : 100000);

  const reconstruct::Reconstructor reconstructor(store);
  std::atomic<long> holes{0};
  auto queryRate = [&](int threads, const reconstruct::ReconstructOptions& o) {
    const double t = inArena(threads, [&] {
      return secondsPerRun(
          [&] {
            tbb::parallel_for(size_t(0), queries.size(), [&](size_t i) {
              if (!reconstructor.radiance(queries[i].ptex, queries[i].outgoing, o)) ++holes;
            });
          },
          minSeconds);
    });
    return double(queries.size()) / t;
  };
  for (int k : {1, 4}) {
    reconstruct::ReconstructOptions o;
    o.samplesPerDirection = k;
    nlohmann::json rates;
    for (int threads : {1, 2})
      rates[threads == 1 ? "1_thread" : "2_threads"] = queryRate(threads, o);
    figures["queries_per_second_k" + std::to_string(k)] = rates;
    if (k == 4) {
      figures["lwr_queries_per_second_k4_1_thread"] = rates["1_thread"];
      figures["lwr_queries_per_second_k4_2_threads"] = rates["2_threads"];
    }
    o.yiq = true;
    figures["queries_per_second_k" + std::to_string(k) + "_yiq_2_threads"] = queryRate(2, o);
    o.yiq = false;
    o.fit = reconstruct::FitModel::Linear;
    figures["queries_per_second_k" + std::to_string(k) + "_linear_2_threads"] = queryRate(2, o);
  }
  figures["query_holes"] = holes.load();

  // The plain implementation of the same rules, on a part of the queries: its speed, and the
  // largest difference of any colour channel between its answers and the fast one's.
  {
    const reconstruct::ReferenceReconstructor reference(store);
    reconstruct::ReconstructOptions o;
    o.samplesPerDirection = 4;
    const size_t n = std::min(queries.size(), size_t(options.quick ? 1000 : 20000));
    std::vector<std::optional<Vec3>> answers(n);
    const double t = inArena(1, [&] {
      return secondsPerRun(
          [&] {
            for (size_t i = 0; i < n; ++i)
              answers[i] = reference.radiance(queries[i].ptex, queries[i].outgoing, o);
          },
          minSeconds);
    });
    double largest = 0.0;
    long mismatched = 0;
    for (size_t i = 0; i < n; ++i) {
      const auto fast = reconstructor.radiance(queries[i].ptex, queries[i].outgoing, o);
      if (fast.has_value() != answers[i].has_value())
        ++mismatched;
      else if (fast)
        largest = std::max(largest, (*fast - *answers[i]).cwiseAbs().maxCoeff());
    }
    figures["reference_queries_per_second_k4_1_thread"] = double(n) / t;
    figures["largest_difference_from_reference_k4"] = largest;
    figures["answers_only_one_gives_k4"] = mismatched;
  }

  // LWR against a plain lookup (the nearest bin's sample closest on the surface), one chart per
  // query, one thread: the cost of the regression over what a texture fetch-like lookup costs.
  std::vector<std::pair<manifold::ChartPoint, Vec3>> chartQueries;
  for (const SurfaceQuery& q : queries)
    chartQueries.push_back({s.atlas->chartsAt(q.ptex).items[0], q.outgoing});
  Vec3 sink = Vec3::Zero();
  const double lookup = inArena(1, [&] {
    return secondsPerRun(
        [&] {
          for (const auto& [cp, d] : chartQueries)
            sink += reconstructor.nearestSample(cp.chart, cp.st, d).value_or(Vec3::Zero());
        },
        minSeconds);
  });
  for (int k : {1, 4}) {
    reconstruct::ReconstructOptions o;
    o.samplesPerDirection = k;
    const double lwr = inArena(1, [&] {
      return secondsPerRun(
          [&] {
            for (const auto& [cp, d] : chartQueries)
              sink += reconstructor.radianceInChart(cp.chart, cp.st, d, o).value_or(Vec3::Zero());
          },
          minSeconds);
    });
    figures["lwr_vs_plain_lookup_time_k" + std::to_string(k)] = lwr / lookup;
  }
  figures["plain_lookups_per_second_1_thread"] = double(chartQueries.size()) / lookup;

  // A 512 x 512 render of an in-between view, and the fidelity at the imported views.
  // 512 x 512 from the same eye with the same vertical field of view and square pixels.
  nlohmann::json betweenJson =
      orBadInput(
          camera::Camera::load((views / "between" / kFishBetween[0]).string() + ".camera.json"))
          .toJson();
  betweenJson["width"] = 512;
  betweenJson["height"] = 512;
  const camera::Camera between =
      orBadInput(camera::Camera::fromJson(betweenJson, "512 x 512 view"));
  for (int k : {1, 4}) {
    render::ReconstructionRenderOptions o;
    o.reconstruct.samplesPerDirection = k;
    render::ReconstructionRenderStats renderStats;
    const double t = secondsPerRun(
        [&] { render::renderReconstruction(reconstructor, scene, between, o, {}, &renderStats); },
        minSeconds);
    figures["render_512_seconds_k" + std::to_string(k)] = t;
    figures["render_512_holes_k" + std::to_string(k)] = renderStats.holes;
  }
  double worst = std::numeric_limits<double>::infinity();
  int finite = 0;
  for (size_t i = 0; i < cams.size(); ++i) {
    const auto image = render::renderReconstruction(reconstructor, scene, cams[i]);
    io::CompareOptions compare;
    compare.silhouetteMargin = 2;
    const io::ImageComparison c = orBadInput(io::compareImages(*image, images[i], compare));
    worst = std::min(worst, c.psnr);
    if (std::isfinite(c.psnr)) ++finite;
  }
  // PSNR is infinite where the reproduction is exact; JSON has no infinity, so say so in words.
  figures["psnr_imported_views_k1_min"] =
      std::isfinite(worst) ? nlohmann::json(worst) : nlohmann::json("inf");
  figures["psnr_imported_views_k1_exact"] = int(cams.size()) - finite;

  return {{"benchmark", "reconstruct"},
          {"machine", machineDescription()},
          {"inputs",
           {{"mesh", options.mesh.string()},
            {"views", views.string()},
            {"imported_views", cams.size()},
            {"charts", s.atlas->chartCount()},
            {"queries", queries.size()},
            {"render", {between.width(), between.height()}},
            {"quick", options.quick},
            {"checksum", sink.sum()}}},
          {"figures", figures}};
}

}  // namespace aspect::cli
