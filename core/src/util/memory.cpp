#include "aspect/util/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>

namespace aspect {

namespace {

// MemAvailable in bytes, or SIZE_MAX when /proc/meminfo does not say.
size_t systemAvailableBytes() {
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);)
    if (line.starts_with("MemAvailable:")) return size_t(std::stoull(line.substr(13))) * 1024;
  return std::numeric_limits<size_t>::max();
}

// What the process's cgroup (v2) still allows (memory.max less memory.current), or SIZE_MAX: in
// a container MemAvailable is the host's.
size_t cgroupAllowedBytes() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(self, line))
    if (line.starts_with("0::")) path = line.substr(3);
  if (path.empty()) return std::numeric_limits<size_t>::max();
  const std::string dir = "/sys/fs/cgroup" + (path == "/" ? std::string() : path);
  std::ifstream maxFile(dir + "/memory.max"), currentFile(dir + "/memory.current");
  std::string max;
  size_t current = 0;
  if (!(maxFile >> max) || max == "max" || !(currentFile >> current))
    return std::numeric_limits<size_t>::max();
  const size_t cap = size_t(std::stoull(max));
  return cap > current ? cap - current : 0;
}

size_t mappedBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * size_t(::sysconf(_SC_PAGESIZE));
}

}  // namespace

size_t allocatableBytes() {
  size_t bytes = std::min(systemAvailableBytes(), cgroupAllowedBytes());
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const size_t cap = size_t(limit.rlim_cur), mapped = mappedBytes();
    bytes = std::min(bytes, cap > mapped ? cap - mapped : size_t(0));
  }
  return bytes;
}

std::string formatBytes(double bytes) {
  const char* units[] = {"bytes", "KB", "MB", "GB", "TB", "PB"};
  int unit = 0;
  while (bytes >= 999.5 && unit < 5) {  // what would print as 1000 takes the next unit
    bytes /= 1000.0;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof text, unit == 0 || bytes >= 9.95 ? "%.0f %s" : "%.1f %s", bytes,
                units[unit]);
  return text;
}

}  // namespace aspect
