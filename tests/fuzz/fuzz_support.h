#pragma once
// What the fuzz targets share: a scratch folder for the inputs that Aspect only reads from files,
// and the checks every target makes of a refusal.

#include <filesystem>
#include <string>
#include <string_view>

#include "aspect/util/expected.h"
#include "fuzz_targets.h"

namespace aspect::fuzz {

// A folder of this process's own (under /dev/shm when there is one, so writing an input per run
// costs no disk), removed when the process exits normally. Created on first use.
const std::filesystem::path& scratchFolder();

// Replaces `path` with exactly `bytes`; a failure to write is a broken fixture (stops).
void writeFile(const std::filesystem::path& path, std::string_view bytes);
std::string readFile(const std::filesystem::path& path);

inline std::string_view asText(Bytes input) {
  return {reinterpret_cast<const char*>(input.data()), input.size()};
}

// Warnings about fuzzed files would flood the output: the library's log is silenced once.
void silenceLog();

// The unit cube (examples/cube.obj without its comments), for the fixtures that need a mesh.
inline constexpr std::string_view kCubeObj =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// A refusal must say which file it is about: its message starts with `name` (or, for files that
// name others, with the scratch folder that holds them all). Checks that and returns false, so a
// target can `return refused(result.error(), name);`.
bool refused(const Error& error, std::string_view name);

}  // namespace aspect::fuzz
