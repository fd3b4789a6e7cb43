// The entry point of one libFuzzer program: ASPECT_FUZZ_TARGET (a compile definition) names the
// target in kTargets. When ASPECT_FUZZ_FIXTURE_SEEDS names a folder, the target's fixture seeds
// are written there first (scripts/fuzz.sh points it at the corpus).

#include <cstdlib>
#include <cstring>
#include <string>

#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace {

const aspect::fuzz::Target& target() {
  static const aspect::fuzz::Target* found = [] {
    for (const aspect::fuzz::Target& t : aspect::fuzz::kTargets)
      if (std::strcmp(t.name, ASPECT_FUZZ_TARGET) == 0) return &t;
    return static_cast<const aspect::fuzz::Target*>(nullptr);
  }();
  ASPECT_CHECK_MSG(found, "no fuzz target named " ASPECT_FUZZ_TARGET);
  return *found;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const aspect::fuzz::Target& t = target();
  const char* folder = std::getenv("ASPECT_FUZZ_FIXTURE_SEEDS");
  if (folder && *folder && t.fixtureSeeds) {
    int i = 0;
    for (const std::string& seed : t.fixtureSeeds())
      aspect::fuzz::writeFile(std::filesystem::path(folder) / ("fixture-" + std::to_string(i++)),
                              seed);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  target().run({data, size});
  return 0;
}
