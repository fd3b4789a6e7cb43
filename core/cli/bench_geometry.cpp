// aspect bench geometry: how fast the surface stack answers, against raw Embree on the same rays.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <random>
#include <sstream>

#include "aspect/camera/camera.h"
#include "aspect/mesh/primitives.h"
#include "aspect/raycast/ray_scene.h"
#include "bench.h"
#include "cli_support.h"

namespace aspect::cli {

using clock_type = std::chrono::steady_clock;

namespace {

// A generated mesh of about `size` control faces: a torus of quads, of triangles, or a double
// cone whose two apexes have valence `size`.
mesh::MeshData scalingMesh(const std::string& kind, int size) {
  if (kind == "valence") return mesh::bipyramidMeshData(size);
  const bool triangles = kind == "triangles";
  const int quads = triangles ? size / 2 : size;
  const int m = std::max(3, static_cast<int>(std::lround(std::sqrt(quads / 2.5))));
  return mesh::torusMeshData(m, std::max(3, quads / m), 3.0, 1.0,
                             triangles ? mesh::TorusFaces::Triangles : mesh::TorusFaces::Quads);
}

}  // namespace

nlohmann::json benchScalingRow(const std::string& kind, int size) {
  if (kind != "quads" && kind != "triangles" && kind != "valence")
    throw BadInput{"--scaling-row: unknown kind \"" + kind + "\" (quads, triangles, valence)"};
  if (size < 3 || size > 4'000'000)
    throw BadInput{"--scaling-row: size " + std::to_string(size) + " is outside 3..4000000"};
  mesh::MeshData data = scalingMesh(kind, size);
  nlohmann::json row = {{"kind", kind}, {"size", size}};
  // As a project command opens its mesh: validate, limit surface, atlas, tessellation, ray scene.
  const auto start = clock_type::now();
  auto step = clock_type::now();
  auto lap = [&](const char* name) {
    row[name] = secondsSince(step);
    step = clock_type::now();
  };
  mesh::ControlMesh mesh = orBadInput(mesh::ControlMesh::create(std::move(data), kind));
  lap("mesh_seconds");
  subd::LimitSurface limit = orBadInput(subd::LimitSurface::create(mesh));
  lap("limit_surface_seconds");
  manifold::Atlas atlas = manifold::Atlas::create(limit);
  lap("atlas_seconds");
  raycast::Tessellation tess = orBadInput(raycast::Tessellation::create(limit));
  lap("tessellation_seconds");
  row["faces"] = mesh.faceCount();
  row["ptex_faces"] = mesh.ptexFaceCount();
  row["triangles"] = tess.triangleCount();
  row["finest_segments_per_edge"] = tess.segmentsPerEdge();
  raycast::RayScene scene = orBadInput(raycast::RayScene::create(std::move(tess)));
  lap("ray_scene_seconds");
  row["open_seconds"] = secondsSince(start);
  row["atlas_bytes"] = atlas.memoryBytes();
  row["peak_rss_bytes"] = bench::peakResidentBytes();
  return row;
}

namespace {

// A scaling row that takes longer than this is stopped and reported as not finished (one
// vertex of valence 3,000 costs minutes in OpenSubdiv 3.5's irregular patches).
constexpr int kRowSeconds = 120;
// And one that needs more address space than this fails (a row must not take the machine's
// memory from everything else): half of this machine's 24 GiB.
constexpr rlim_t kRowBytes = rlim_t(12) << 30;

// Runs one scaling row in a child process of this program, so that its peak memory is its own.
nlohmann::json scalingRowInChild(const std::string& kind, int size) {
  const std::string row = kind + ":" + std::to_string(size);
  const char* argv[] = {"aspect", "bench", "geometry", "--scaling-row", row.c_str(), nullptr};
  int out[2];
  if (::pipe(out) != 0) return {{"kind", kind}, {"size", size}, {"error", "no pipe"}};
  // Its messages go to an unnamed file (unlinked at once; the child gets it as stderr through
  // dup2, which clears close-on-exec), whose last line explains a failure in the row.
  char messages[] = "/tmp/aspect-bench-row-XXXXXX";
  const int messagesFd = ::mkostemp(messages, O_CLOEXEC);
  if (messagesFd >= 0) ::unlink(messages);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  if (messagesFd >= 0) posix_spawn_file_actions_adddup2(&actions, messagesFd, STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr,
                                  const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned == 0) {
    const rlimit limit{kRowBytes, kRowBytes};
    ::prlimit(pid, RLIMIT_AS, &limit, nullptr);
  }
  ::close(out[1]);
  std::string text;
  char buffer[4096];
  const auto deadline = clock_type::now() + std::chrono::seconds(kRowSeconds);
  bool late = false;
  while (spawned == 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock_type::now());
    pollfd readable{out[0], POLLIN, 0};
    if (left.count() <= 0 || ::poll(&readable, 1, int(left.count())) == 0) {
      late = true;
      ::kill(pid, SIGKILL);
      break;
    }
    const ssize_t n = ::read(out[0], buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, size_t(n));
  }
  ::close(out[0]);
  if (spawned != 0) {
    if (messagesFd >= 0) ::close(messagesFd);
    return {{"kind", kind}, {"size", size}, {"error", "could not start"}};
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::string lastMessage;
  if (messagesFd >= 0) {
    std::string all;
    ssize_t n = 0;
    ::lseek(messagesFd, 0, SEEK_SET);
    while ((n = ::read(messagesFd, buffer, sizeof buffer)) > 0) all.append(buffer, size_t(n));
    ::close(messagesFd);
    std::istringstream lines(all);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) lastMessage = line;
  }
  if (late)
    return {{"kind", kind},
            {"size", size},
            {"error", "not finished within " + std::to_string(kRowSeconds) + " s"}};
  nlohmann::json result = nlohmann::json::parse(text, nullptr, false);
  // Exit status 2 is a refusal (bad input, such as a mesh that would exceed memory).
  const std::string prefix = "aspect: ";
  if (lastMessage.starts_with(prefix)) lastMessage.erase(0, prefix.size());
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2)
    return {{"kind", kind}, {"size", size}, {"error", "refused: " + lastMessage}};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !result.is_object()) {
    const std::string how = WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                              : "signal " + std::to_string(WTERMSIG(status));
    return {{"kind", kind},
            {"size", size},
            {"error", "failed (" + how + ", under a " + std::to_string(kRowBytes >> 30) +
                          " GiB limit): " + (lastMessage.empty() ? "no message" : lastMessage)}};
  }
  return result;
}

// The scaling table: time and peak memory of opening generated meshes from 1,000 to 1,000,000
// control faces (quads, and triangles), and of one vertex of valence 100 to 10,000.
void addScalingTable(nlohmann::json& figures, bool quick) {
  std::vector<std::pair<std::string, int>> rows;
  const std::vector<int> sizes =
      quick ? std::vector<int>{1000} : std::vector<int>{1000, 10000, 100000, 1000000};
  for (const char* kind : {"quads", "triangles"})
    for (int size : sizes) rows.emplace_back(kind, size);
  for (int valence : quick ? std::vector<int>{100} : std::vector<int>{100, 1000, 10000})
    rows.emplace_back("valence", valence);
  nlohmann::json table = nlohmann::json::array();
  for (const auto& [kind, size] : rows) {
    std::fprintf(stderr, "bench geometry: opening %s %d\n", kind.c_str(), size);
    table.push_back(scalingRowInChild(kind, size));
  }
  figures["scaling"] = table;
  auto find = [&](const std::string& kind, int size) -> const nlohmann::json* {
    for (const auto& row : table)
      if (row["kind"] == kind && row["size"] == size && !row.contains("error")) return &row;
    return nullptr;
  };
  const nlohmann::json* q10k = find("quads", 10000);
  const nlohmann::json* q100k = find("quads", 100000);
  if (q100k) {
    figures["open_seconds_100k"] = (*q100k)["open_seconds"];
    figures["peak_rss_bytes_100k"] = (*q100k)["peak_rss_bytes"];
  }
  if (q10k && q100k)
    figures["open_seconds_100k / open_seconds_10k"] =
        (*q100k)["open_seconds"].get<double>() / (*q10k)["open_seconds"].get<double>();
  for (int valence : {100, 1000, 10000})
    if (const nlohmann::json* v = find("valence", valence))
      figures["open_seconds_valence_" + std::to_string(valence)] = (*v)["open_seconds"];
}

}  // namespace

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

  addScalingTable(figures, options.quick);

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
