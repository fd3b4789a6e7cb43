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

size_t mappedBytes() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * size_t(::sysconf(_SC_PAGESIZE));
}

}  // namespace

size_t allocatableBytes() {
  size_t bytes = systemAvailableBytes();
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
  while (bytes >= 1000.0 && unit < 5) {
    bytes /= 1000.0;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof text,
                unit == 0    ? "%.0f %s"
                : bytes < 10 ? "%.1f %s"
                             : "%.0f %s",
                bytes, units[unit]);
  return text;
}

}  // namespace aspect
