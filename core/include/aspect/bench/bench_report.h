#pragma once
// What every benchmark shares, the command line's (`aspect bench`) and the editor's
// (`aspect-editor --bench`): one JSON object {"benchmark", "machine", "inputs", "figures"} with
// every peer or baseline measured in the same run, and the timing helpers that fill it.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstddef>
#include <functional>

namespace aspect::bench {

// The CPU, its logical cores, the host, the compiler, the build type and Embree's version.
nlohmann::json machineDescription();

// Runs `body` until at least `minSeconds` have passed (and at least once, after one warm-up run);
// returns seconds per run.
double secondsPerRun(const std::function<void()>& body, double minSeconds);

// Seconds since `start` on the steady clock.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Resident set size of this process in bytes (from /proc/self/statm).
size_t residentBytes();
// The most this process has had resident since it started its program (VmHWM in
// /proc/self/status; unlike getrusage's, not carried over from a parent across exec).
size_t peakResidentBytes();

}  // namespace aspect::bench
