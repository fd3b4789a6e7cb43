// An image representation's layout file, read beside the pages of a representation baked once
// (the cube, two views), so that a layout naming those pages by their hashes is assembled and
// looked up.

#include <cmath>
#include <memory>

#include "aspect/capture/snapshot.h"
#include "aspect/compress/image_representation_file.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

namespace fs = std::filesystem;

io::ImageRGBA stripes(int w, int h) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      p[0] = (x / 4) % 2 ? 0.8f : 0.1f;
      p[1] = float(y) / float(h);
      p[2] = 0.4f;
      p[3] = 1.0f;
    }
  return image;
}

struct LayoutFixture {
  std::unique_ptr<subd::LimitSurface> surface;
  std::unique_ptr<manifold::Atlas> atlas;
  fs::path folder, layout;
  std::vector<std::string> savedLayouts;

  LayoutFixture() {
    silenceLog();
    auto mesh = mesh::parseObj(std::string(kCubeObj), "cube.obj").value();
    surface = std::make_unique<subd::LimitSurface>(subd::LimitSurface::create(mesh).value());
    atlas = std::make_unique<manifold::Atlas>(manifold::Atlas::create(*surface));
    const auto scene = raycast::RayScene::create(raycast::Tessellation::build(*surface)).value();
    samples::SampleStore store(*atlas);
    samples::SourceId source = 1;
    for (const Vec3& eye : {Vec3(1.2, 1.6, 4.0), Vec3(-4.0, 0.8, -1.6)}) {
      const auto camera = camera::Camera::lookAt(eye, Vec3::Zero(), Vec3::UnitY(), 40.0, 64, 48);
      auto captured =
          capture::captureSnapshot(*atlas, scene, camera.value(), stripes(64, 48), source, "view");
      ASPECT_CHECK(store.setSource(source++, captured.value()));
    }
    const reconstruct::Reconstructor lwr(store);
    compress::BakeOptions options;
    options.layout.fixedCells = 3;
    options.layout.fixedDirections = 3;
    options.layout.pageSize = 40;  // several pages
    options.fitIterations = 2;
    const auto rep = compress::ImageRepresentation::bake(lwr, options);
    ASPECT_CHECK(rep.has_value());
    folder = scratchFolder() / "layout";
    fs::create_directories(folder);
    for (const auto& [name, format] :
         {std::pair{"exr", compress::PixelFormat::Exr}, {"png", compress::PixelFormat::Png}}) {
      const fs::path path = folder / (std::string(name) + ".json");
      const Status written = compress::writeImageRepresentation(*rep, path, {format, 90, "key"});
      ASPECT_CHECK_MSG(written.ok(), written.error().message);
      savedLayouts.push_back(readFile(path));
    }
    layout = folder / "fuzz.json";
  }
};

const LayoutFixture& fixture() {
  static const LayoutFixture f;
  return f;
}

// Lookups read the pages where the layout says the tiles are: they must stay inside them.
void checkLookups(const compress::ImageRepresentation& rep) {
  for (int chart = 0; chart < rep.chartCount(); ++chart)
    for (const Vec2& st : {Vec2(0.0, 0.0), Vec2(0.3, -0.2), Vec2(-0.5, 0.45)}) {
      const auto value = rep.radianceInChart(chart, st, Vec3(0.36, 0.48, 0.8));
      ASPECT_CHECK_MSG(!value || value->allFinite(), "a non-finite lookup");
    }
}

}  // namespace

std::vector<std::string> layoutFixtureSeeds() {
  return fixture().savedLayouts;
}

bool layoutTarget(Bytes input) {
  const LayoutFixture& f = fixture();
  writeFile(f.layout, asText(input));
  auto info = compress::readImageRepresentationInfo(f.layout);
  if (!info) refused(info.error(), scratchFolder().string());
  auto rep = compress::readImageRepresentation(f.layout, *f.atlas);
  if (!rep) return refused(rep.error(), scratchFolder().string());
  ASPECT_CHECK(info.ok());
  checkLookups(*rep);
  return true;
}

}  // namespace aspect::fuzz
