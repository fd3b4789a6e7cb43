#pragma once
// Benchmarks print one JSON object: {"benchmark", "machine", "inputs", "figures"}, with every peer
// or baseline measured in the same run.

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <functional>

namespace aspect::cli {

struct BenchOptions {
  std::filesystem::path mesh;  // the main input mesh
  bool quick = false;          // fewer repetitions (CI smoke runs)
};

nlohmann::json machineDescription();

// Runs `body` until at least `minSeconds` have passed (and at least once); returns seconds per run.
double secondsPerRun(const std::function<void()>& body, double minSeconds);

// Resident set size of this process in bytes (from /proc/self/statm).
size_t residentBytes();

nlohmann::json benchGeometry(const BenchOptions& options);
// `views`: a folder with NAME.camera.json and NAME.png for the fish's nine views, and between/.
nlohmann::json benchReconstruct(const BenchOptions& options, const std::filesystem::path& views);

}  // namespace aspect::cli
