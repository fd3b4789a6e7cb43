#pragma once
// Every input file is read through here, so that none can make Aspect read or allocate without
// bound: only regular files are read (a device or a FIFO may never end, `/dev/zero` least of all),
// and none larger than its kind's limit, checked before anything large is allocated.

#include <cstdint>
#include <filesystem>
#include <string>

#include "aspect/util/expected.h"

namespace aspect {

// What a kind of input may weigh. `noun` names one such file in messages ("a mesh file").
struct InputLimit {
  uint64_t bytes = 0;
  const char* noun = "a file";
};

inline constexpr uint64_t kMiB = uint64_t(1) << 20;
inline constexpr uint64_t kGiB = uint64_t(1) << 30;

// The limits, generous for real use (README, "The command line", lists them).
inline constexpr InputLimit kMeshFileLimit{2 * kGiB, "a mesh file"};
inline constexpr InputLimit kCameraFileLimit{1 * kMiB, "a camera file"};
inline constexpr InputLimit kImageFileLimit{4 * kGiB, "an image file"};
inline constexpr InputLimit kManifestFileLimit{64 * kMiB, "a project manifest"};
inline constexpr InputLimit kSamplesFileLimit{16 * kGiB, "a samples file"};
inline constexpr InputLimit kPointsFileLimit{1 * kMiB, "a points file"};

// "2 GiB", "1.5 MiB", "300 bytes".
std::string byteSizeText(uint64_t bytes);

// The size of `path` if it is a regular file within the limit; otherwise an error naming the
// file and the problem (missing, a directory, a device or FIFO, or too large with the limit).
Expected<uint64_t> checkInputFile(const std::filesystem::path& path, InputLimit limit);

// The whole content of `path` under the same rules. A file that grows past the limit while it is
// read is refused as well.
Expected<std::string> readInputFile(const std::filesystem::path& path, InputLimit limit);

}  // namespace aspect
