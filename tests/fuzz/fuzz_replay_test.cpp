// Every fuzz target on its committed seeds, its fixture's seeds and every input a fuzzer ever
// found a defect with (tests/fuzz/regressions/<target>/), in the ordinary build: a defect once
// fixed stays fixed even where clang and libFuzzer are not installed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> filesIn(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) return files;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool run(const Target& target, std::string_view bytes) {
  return target.run({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
}

class FuzzReplay : public testing::TestWithParam<Target> {};

TEST_P(FuzzReplay, SeedsAndRegressions) {
  const Target& target = GetParam();
  int inputs = 0, accepted = 0;
  for (const char* kind : {"seeds", "regressions"})
    for (const fs::path& file : filesIn(fs::path(ASPECT_FUZZ_DIR) / kind / target.name)) {
      // A failed check stops the program: the last line printed names the input.
      std::fprintf(stderr, "replaying %s\n", file.c_str());
      accepted += run(target, readFile(file));
      ++inputs;
    }
  // The fixture's seeds reach the sidecars or pages only if they are accepted.
  if (target.fixtureSeeds)
    for (const std::string& seed : target.fixtureSeeds()) {
      EXPECT_TRUE(run(target, seed)) << "the fixture refuses its own seed:\n" << seed;
      ++inputs;
    }
  RecordProperty("inputs", inputs);
  RecordProperty("accepted", accepted);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, testing::ValuesIn(kTargets),
                         [](const testing::TestParamInfo<Target>& param) {
                           return std::string(param.param.name);
                         });

}  // namespace
}  // namespace aspect::fuzz
