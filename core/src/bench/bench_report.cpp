#include "aspect/bench/bench_report.h"

#include <embree3/rtcore_config.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <thread>

namespace aspect::bench {

nlohmann::json machineDescription() {
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  return {{"cpu", cpu},
          {"logical_cores", std::thread::hardware_concurrency()},
          {"host", host},
          {"compiler", __VERSION__},
          {"build_type", ASPECT_BUILD_TYPE},
          {"embree", RTC_VERSION_STRING}};
}

double secondsPerRun(const std::function<void()>& body, double minSeconds) {
  using clock = std::chrono::steady_clock;
  body();  // warm up: first-touch pages, caches, lazy initialisation
  int runs = 0;
  const auto start = clock::now();
  double elapsed = 0;
  do {
    body();
    ++runs;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed < minSeconds);
  return elapsed / runs;
}

size_t peakResidentBytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.starts_with("VmHWM:")) return size_t(std::stoull(line.substr(6))) * 1024;  // kB
  return 0;
}

size_t residentBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * size_t(::sysconf(_SC_PAGESIZE));
}

}  // namespace aspect::bench
