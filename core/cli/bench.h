#pragma once
// Benchmarks print one JSON object: {"benchmark", "machine", "inputs", "figures"}, with every peer
// or baseline measured in the same run.

#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include "aspect/bench/bench_report.h"
#include "aspect/io/image_io.h"

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace aspect::cli {

struct BenchOptions {
  std::filesystem::path mesh;  // the main input mesh
  bool quick = false;          // fewer repetitions (CI smoke runs)
};

using bench::machineDescription;
using bench::residentBytes;
using bench::secondsPerRun;
using bench::secondsSince;

// Runs `f` on `threads` worker threads (a oneTBB arena) and returns its result.
template <class F>
auto inArena(int threads, F&& f) {
  tbb::task_arena arena(threads);
  return arena.execute(std::forward<F>(f));
}

nlohmann::json benchGeometry(const BenchOptions& options);
// One row of benchGeometry's scaling table (run by it in a child process): a generated mesh of
// `kind` quads, triangles or valence and `size` faces (or the valence), opened step by step.
nlohmann::json benchScalingRow(const std::string& kind, int size);
// `views`: a folder with NAME.camera.json and NAME.png for the fish's nine views, and between/.
nlohmann::json benchReconstruct(const BenchOptions& options, const std::filesystem::path& views);

struct ImageBenchOptions {
  std::filesystem::path mesh;     // the fish
  std::filesystem::path views;    // its nine views, with between/
  int cells = 0, directions = 0;  // the layout (0: from the samples, as `aspect bake`)
  double pixelsPerSample = 0.0;   // the layout's budget (0: the default, as `aspect bake`)
  bool quick = false;
};
nlohmann::json benchImage(const ImageBenchOptions& options);

struct SyntheticBenchOptions {
  std::filesystem::path mesh;        // the bumpy sphere
  std::filesystem::path experiment;  // snapshots/, novel/, torus-*.camera.json
  std::filesystem::path torusMesh;   // empty: no torus
  std::vector<std::string> materials = {"plastic", "metal", "textured"};
  std::filesystem::path pictures;  // empty: none
  bool quick = false;
};
nlohmann::json benchSynthetic(const SyntheticBenchOptions& options);

// Pictures side by side, `columns` to a row, over a dark grey (alpha composited).
io::ImageRGBA pictureSheet(const std::vector<const io::ImageRGBA*>& images, int columns);

struct CompressBenchOptions {
  std::filesystem::path fishMesh, fishViews;     // the fish and its nine views, with between/
  std::filesystem::path sphereMesh, experiment;  // the bumpy sphere and its snapshots/ and novel/
  std::filesystem::path torusMesh;               // empty: no torus (cameras in `experiment`)
  std::vector<std::string> materials = {"plastic", "metal", "textured"};
  std::filesystem::path pictures;  // empty: none
  bool quick = false;
};
nlohmann::json benchCompress(const CompressBenchOptions& options);

}  // namespace aspect::cli
