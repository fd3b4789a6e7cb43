// A samples sidecar as Project::load reads it. The input is the sidecar's bytes; the manifest
// beside it is made to agree with them (the count from the header, the checksum from the
// trailer, the source from the first record), so the reader goes past its cross-checks and
// into the records.

#include <nlohmann/json.hpp>

#include <cstring>
#include <limits>

#include "aspect/project/project.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SamplesFixture {
  fs::path manifest, samples;
  json view;                   // the view as saved, "samples" re-pointed at `samples`
  std::string mesh, settings;  // the saved manifest's "mesh" and "settings", as JSON
  std::vector<std::string> savedSidecars;

  SamplesFixture() {
    const fs::path folder = scratchFolder() / "samples";
    fs::create_directories(folder);
    writeFile(folder / "cube.obj", kCubeObj);
    auto project = project::Project::create(folder / "cube.obj").value();
    const auto camera =
        camera::Camera::lookAt({0.5, 1.0, 4.0}, Vec3::Zero(), Vec3::UnitY(), 40.0, 64, 48).value();
    project::View* added = project.addView("view", camera).value();
    for (uint32_t i = 0; i < 4; ++i) {
      samples::Sample s;
      s.chart = 3 * i;
      s.s = 0.1f * float(i);
      s.t = -0.2f;
      s.direction = 0x9e3779b9u * i;
      s.rgb[0] = 1.5f;
      s.rgb[1] = 0.25f * float(i);
      s.source = added->source;
      added->samples.push_back(s);
    }
    manifest = folder / "project.aspect";
    const Status saved = project.save(manifest);
    ASPECT_CHECK_MSG(saved.ok(), saved.error().message);
    const json j = json::parse(readFile(manifest));
    view = j.at("views").at(0);
    savedSidecars.push_back(readFile(project::sidecarFolder(manifest) /
                                     view.at("samples").at("file").get<std::string>()));
    samples = project::sidecarFolder(manifest) / "samples-0000000000000000.bin";
    view["samples"]["file"] = samples.filename().string();
    mesh = j.at("mesh").dump();
    settings = j.at("settings").dump();
  }
};

const SamplesFixture& fixture() {
  static const SamplesFixture f;
  return f;
}

uint64_t littleEndian64(std::string_view bytes, size_t at) {
  uint64_t v = 0;
  if (bytes.size() >= at + 8) std::memcpy(&v, bytes.data() + at, 8);
  return v;
}

}  // namespace

std::vector<std::string> samplesFixtureSeeds() {
  return fixture().savedSidecars;
}

bool samplesTarget(Bytes input) {
  const SamplesFixture& f = fixture();
  const std::string_view bytes = asText(input);
  writeFile(f.samples, bytes);
  // Header: magic (8), version (4), record size (4), count (8); then records; then the checksum.
  const uint64_t count = littleEndian64(bytes, 16);
  const uint64_t checksum = bytes.size() >= 8 ? littleEndian64(bytes, bytes.size() - 8) : 0;
  uint16_t source = 1;
  if (bytes.size() >= 24 + sizeof(samples::Sample))
    std::memcpy(&source, bytes.data() + 24 + offsetof(samples::Sample, source), 2);
  json view = f.view;
  view["source"] = source == 0 ? 1 : source;
  view["samples"]["count"] = count <= uint64_t(std::numeric_limits<int64_t>::max()) ? count : 0;
  view["samples"]["checksum"] = project::hashHex(checksum);
  writeFile(f.manifest, R"({"format": "aspect-project", "version": )" +
                            std::to_string(project::kFormatVersion) + R"(, "mesh": )" + f.mesh +
                            R"(, "settings": )" + f.settings + R"(, "views": [)" + view.dump() +
                            "]}");
  auto project = project::Project::load(f.manifest);
  if (!project) return refused(project.error(), scratchFolder().string());
  ASPECT_CHECK_EQ(project->views().size(), 1u);
  const project::View& v = project->views()[0];
  ASPECT_CHECK_EQ(v.samples.size(), count);
  for (const samples::Sample& s : v.samples) {
    ASPECT_CHECK_EQ(s.source, v.source);
    ASPECT_CHECK_EQ(s.reserved, 0);
  }
  return true;
}

}  // namespace aspect::fuzz
