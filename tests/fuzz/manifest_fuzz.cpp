// A project manifest, read by Project::load beside a fixed sidecar folder (the cube, an image and
// samples), so that a manifest naming the right hashes reaches the sidecars too.

#include "aspect/project/project.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

namespace fs = std::filesystem;

struct ProjectFixture {
  fs::path manifest;
  std::string savedManifest;  // as Project::save wrote it: every sidecar present and matching

  ProjectFixture() {
    const fs::path folder = scratchFolder() / "manifest";
    fs::create_directories(folder);
    writeFile(folder / "cube.obj", kCubeObj);
    // The project never decodes images; any bytes are an image to it.
    writeFile(folder / "front.png", "not decoded by the project, only hashed");
    auto project = project::Project::create(folder / "cube.obj").value();
    const auto camera =
        camera::Camera::lookAt({0.5, 1.0, 4.0}, Vec3::Zero(), Vec3::UnitY(), 40.0, 64, 48).value();
    project::View* front = project.addView("front", camera).value();
    front->image = folder / "front.png";
    front->weight = 0.5f;
    for (uint32_t i = 0; i < 3; ++i) {
      samples::Sample s;
      s.chart = i;
      s.s = 0.25f * float(i);
      s.t = 0.5f;
      s.direction = 12345u * i;
      s.rgb[0] = s.rgb[1] = s.rgb[2] = 0.5f;
      s.source = front->source;
      front->samples.push_back(s);
    }
    (void)project.addView("unpainted", camera).value();
    manifest = folder / "project.aspect";
    const Status saved = project.save(manifest);
    ASPECT_CHECK_MSG(saved.ok(), saved.error().message);
    savedManifest = readFile(manifest);
  }
};

const ProjectFixture& fixture() {
  static const ProjectFixture f;
  return f;
}

}  // namespace

std::vector<std::string> manifestFixtureSeeds() {
  return {fixture().savedManifest};
}

bool manifestTarget(Bytes input) {
  const ProjectFixture& f = fixture();
  writeFile(f.manifest, asText(input));
  auto project = project::Project::load(f.manifest);
  if (!project) return refused(project.error(), scratchFolder().string());
  for (const project::View& v : project->views()) {
    ASPECT_CHECK(project::isValidViewName(v.name));
    ASPECT_CHECK(v.source != 0);
    for (const samples::Sample& s : v.samples) ASPECT_CHECK_EQ(s.source, v.source);
  }
  return true;
}

}  // namespace aspect::fuzz
