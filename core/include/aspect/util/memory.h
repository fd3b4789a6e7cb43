#pragma once
// How much more memory this process can have, so that work that would exceed it is refused
// with the limit named before anything is allocated, instead of ending in the kernel's OOM kill
// or std::bad_alloc halfway through.

#include <cstddef>
#include <string>

namespace aspect {

// The smallest of the system's available memory (/proc/meminfo MemAvailable, which counts
// reclaimable caches), what the process's cgroup still allows (memory.max less memory.current)
// and the address-space limit (RLIMIT_AS) less what the process already maps. SIZE_MAX when
// none is known.
size_t allocatableBytes();

// "1.3 GB", "640 MB", "12 KB": decimal units, two or three significant digits.
std::string formatBytes(double bytes);

}  // namespace aspect
