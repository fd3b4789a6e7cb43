#pragma once
// Files are never left half-written: write a temporary beside the target, fsync, then rename.

#include <filesystem>
#include <functional>
#include <string_view>

#include "aspect/util/expected.h"

namespace aspect {

// Writes `bytes` to `path` atomically.
Status writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// Calls `write(tempPath)` to produce the file under a temporary name, then renames it onto `path`.
// If `write` fails, the temporary is removed and `path` is untouched.
Status replaceFileAtomically(const std::filesystem::path& path,
                             const std::function<Status(const std::filesystem::path&)>& write);

}  // namespace aspect
