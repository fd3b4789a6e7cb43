// aspect bench geometry: how fast the surface stack answers, against raw Embree on the same rays.

#include <tbb/task_arena.h>

#include <atomic>
#include <random>

#include "aspect/camera/camera.h"
#include "aspect/mesh/primitives.h"
#include "aspect/raycast/ray_scene.h"
#include "bench.h"
#include "cli_support.h"

namespace aspect::cli {

using clock_type = std::chrono::steady_clock;

nlohmann::json benchGeometry(const BenchOptions& options) {
  const double minSeconds = options.quick ? 0.05 : 0.6;
  LoadedSurface s = loadSurface(options.mesh);
  nlohmann::json figures;

  // Limit evaluation: random (ptex, u, v), position and first derivatives.
  const int queries = options.quick ? 50000 : 1000000;
  std::vector<subd::PtexCoord> points(queries);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (auto& p : points) {
    do p = {int(rng() % s.mesh().ptexFaceCount()), U(rng), U(rng)};
    while (!s.limit->hasSurface(p.face));
  }
  std::vector<subd::LimitPoint> evaluated(queries);
  for (int threads : {1, 2}) {
    const double t = inArena(threads, [&] {
      return secondsPerRun([&] { s.limit->evaluate(points, evaluated); }, minSeconds);
    });
    figures[threads == 1 ? "limit_evaluations_per_second"
                         : "limit_evaluations_per_second_2_threads"] = queries / t;
  }

  // Ray casting: one coherent camera, the same tessellation and rays for both figures.
  auto tessStart = clock_type::now();
  raycast::Tessellation tess = raycast::Tessellation::build(*s.limit);
  const double tessSeconds = secondsSince(tessStart);
  const int triangles = tess.triangleCount(), segments = tess.segmentsPerEdge();
  const Bounds3 surfaceBounds = tess.bounds();
  raycast::RayScene scene = orBadInput(raycast::RayScene::create(std::move(tess)));
  const int size = options.quick ? 256 : 1024;
  const camera::Camera cam = camera::framingCamera(surfaceBounds, size, size);
  const double rays = double(size) * size;
  int64_t hits = 0;
  std::atomic<double> checksum{0.0};
  for (int threads : {1, 2}) {
    const std::string suffix = threads == 1 ? "" : "_2_threads";
    const double raw = inArena(threads, [&] {
      return secondsPerRun([&] { hits = scene.castImageRaw(cam); }, minSeconds);
    });
    const double toCharts = inArena(threads, [&] {
      return secondsPerRun(
          [&] {
            scene.castImage(cam, [&](const raycast::TileHits& tile) {
              double local = 0;
              for (const auto& hit : tile.hits) {
                if (!hit) continue;
                for (const manifold::ChartPoint& c : s.atlas->chartsAt(hit->ptex))
                  local += c.weight * c.st.x();
              }
              checksum.fetch_add(local, std::memory_order_relaxed);
              return true;
            });
          },
          minSeconds);
    });
    figures["rays_per_second_raw_embree" + suffix] = rays / raw;
    figures["rays_per_second_to_charts" + suffix] = rays / toCharts;
    figures["cast_to_charts_vs_raw_embree" + suffix] = raw / toCharts;
  }
  figures["tessellation_seconds"] = tessSeconds;

  // Atlas build for a 20,000-face control mesh.
  const size_t rssBefore = residentBytes();
  auto start = clock_type::now();
  mesh::ControlMesh big = orBadInput(
      mesh::ControlMesh::create(mesh::torusMeshData(100, 200, 3.0, 1.0), "torus 100x200"));
  const double meshSeconds = secondsSince(start);
  start = clock_type::now();
  subd::LimitSurface bigLimit = orBadInput(subd::LimitSurface::create(big));
  const double limitSeconds = secondsSince(start);
  start = clock_type::now();
  manifold::Atlas bigAtlas = manifold::Atlas::create(bigLimit);
  const double atlasSeconds = secondsSince(start);
  const size_t rssAfter = residentBytes();
  figures["atlas_20k"] = {
      {"faces", big.faceCount()},
      {"charts", bigAtlas.chartCount()},
      {"mesh_validation_seconds", meshSeconds},
      {"limit_surface_seconds", limitSeconds},
      {"atlas_build_seconds", atlasSeconds},
      {"atlas_bytes", bigAtlas.memoryBytes()},
      {"mesh_limit_atlas_resident_bytes", rssAfter > rssBefore ? rssAfter - rssBefore : 0},
  };

  return {{"benchmark", "geometry"},
          {"machine", machineDescription()},
          {"inputs",
           {{"mesh", options.mesh.string()},
            {"faces", s.mesh().faceCount()},
            {"ptex_faces", s.mesh().ptexFaceCount()},
            {"limit_queries", queries},
            {"image", {size, size}},
            {"rays_per_image", rays},
            {"hits_per_image", hits},
            {"tessellation_triangles", triangles},
            {"tessellation_segments_per_edge", segments},
            {"quick", options.quick},
            {"checksum", checksum.load()}}},
          {"figures", figures}};
}

}  // namespace aspect::cli
