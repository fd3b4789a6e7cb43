#pragma once
// The fuzz targets: each reads one input the way Aspect reads that kind of file and checks what
// must hold of any input (no crash, no leak, no hang, and every refusal names the file). The
// bodies are plain functions so that one libFuzzer program per target (libfuzzer_main.cpp, built
// with ASPECT_FUZZ under clang) and an ordinary test (fuzz_replay_test.cpp, in every build)
// run the same code: the test replays the committed seeds and every input a fuzzer ever crashed
// on (tests/fuzz/seeds/<target>/, tests/fuzz/regressions/<target>/).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace aspect::fuzz {

using Bytes = std::span<const uint8_t>;

// Each returns whether Aspect accepted the input (refusing it is as good an outcome).
bool objTarget(Bytes input);       // an OBJ mesh with tags: parse, validate, limit surface, repair
bool cameraTarget(Bytes input);    // camera JSON: parse, rays, JSON round trip
bool manifestTarget(Bytes input);  // a project manifest, beside a fixed sidecar folder
bool samplesTarget(Bytes input);   // a samples sidecar, named by a manifest that matches it
bool imageTarget(Bytes input);     // an image file read by io::readImage (OpenImageIO)
bool layoutTarget(Bytes input);    // an image representation layout, beside fixed pages
bool strokesTarget(Bytes input);   // strokes JSON: parse, paint onto a layer, JSON round trip
bool pointsTarget(Bytes input);    // picked points JSON: parse, solve a camera
bool assetTarget(Bytes input);     // an exported glTF asset read by asset::importGltf
bool waveletTarget(Bytes input);   // a wavelet representation's stored form (its body)

// Inputs only a target's fixture can make because they name its files by content hash (a valid
// manifest, layout or samples file), all of which it accepts. The replay test runs them, and the
// libFuzzer programs write them into the corpus at start (see libfuzzer_main.cpp).
std::vector<std::string> manifestFixtureSeeds();
std::vector<std::string> samplesFixtureSeeds();
std::vector<std::string> layoutFixtureSeeds();
std::vector<std::string> assetFixtureSeeds();
std::vector<std::string> waveletFixtureSeeds();

struct Target {
  const char* name;  // the folder names under tests/fuzz/ and the program `<name>_fuzz`
  bool (*run)(Bytes input);
  std::vector<std::string> (*fixtureSeeds)();  // or nullptr
};

inline constexpr Target kTargets[] = {
    {"obj", objTarget, nullptr},
    {"camera", cameraTarget, nullptr},
    {"manifest", manifestTarget, manifestFixtureSeeds},
    {"samples", samplesTarget, samplesFixtureSeeds},
    {"image", imageTarget, nullptr},
    {"layout", layoutTarget, layoutFixtureSeeds},
    {"strokes", strokesTarget, nullptr},
    {"points", pointsTarget, nullptr},
    {"asset", assetTarget, assetFixtureSeeds},
    {"wavelet", waveletTarget, waveletFixtureSeeds},
};

}  // namespace aspect::fuzz
