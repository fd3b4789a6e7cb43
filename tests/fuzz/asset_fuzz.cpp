// An exported asset (.glb or .gltf) read by asset::importGltf, the way `aspect render --asset`
// reads it: accepted or refused by name, never read past its buffers. The seeds are a small
// asset of the cube exported both ways (asset/gltf_export.h), and once with its pages as a
// wavelet, made once by the fixture.

#include <cmath>
#include <memory>
#include <string>

#include "aspect/asset/gltf_export.h"
#include "aspect/asset/gltf_import.h"
#include "aspect/capture/snapshot.h"
#include "aspect/raycast/ray_scene.h"
#include "aspect/util/check.h"
#include "fuzz_support.h"

namespace aspect::fuzz {
namespace {

namespace fs = std::filesystem;

struct AssetFixture {
  std::vector<std::string> saved;
  fs::path glb, gltf;

  AssetFixture() {
    silenceLog();
    auto mesh = mesh::parseObj(std::string(kCubeObj), "cube.obj").value();
    const auto surface = subd::LimitSurface::create(mesh).value();
    const auto atlas = manifold::Atlas::create(surface);
    const auto scene = raycast::RayScene::create(raycast::Tessellation::build(surface)).value();
    samples::SampleStore store(atlas);
    io::ImageRGBA picture(32, 24);
    for (size_t i = 0; i < picture.pixels.size(); ++i) picture.pixels[i] = (i % 4 == 3) ? 1 : 0.4f;
    const auto camera =
        camera::Camera::lookAt(Vec3(1.2, 1.6, 4.0), Vec3::Zero(), Vec3::UnitY(), 40.0, 32, 24);
    auto captured = capture::captureSnapshot(atlas, scene, camera.value(), picture, 1, "view");
    ASPECT_CHECK(store.setSource(1, captured.value()));
    const reconstruct::Reconstructor lwr(store);
    compress::BakeOptions options;
    options.layout.fixedCells = 2;
    options.layout.fixedDirections = 2;
    options.layout.pageSize = 16;  // several pages
    options.fitIterations = 1;
    const auto rep = compress::ImageRepresentation::bake(lwr, options);
    ASPECT_CHECK(rep.has_value());
    raycast::TessellationOptions coarse;
    coarse.minSegmentsPerEdge = 2;
    const drawable::ChartMesh chartMesh =
        drawable::ChartMesh::build(atlas, raycast::Tessellation::build(surface, coarse));
    asset::ExportOptions exportOptions;
    exportOptions.format = asset::PageFormat::Png;
    exportOptions.fallback.texelsPerTile = 2;
    exportOptions.fallback.gutter = 1;
    const fs::path folder = scratchFolder() / "asset";
    fs::create_directories(folder);
    for (const char* name : {"seed.glb", "seed.gltf", "wavelet.glb"}) {
      // The third carries its pages as a wavelet (the importer decodes it).
      exportOptions.representation = std::string(name) == "wavelet.glb"
                                         ? asset::AssetRepresentation::Wavelet
                                         : asset::AssetRepresentation::Image;
      const Status written = asset::exportGltf(*rep, chartMesh, folder / name, exportOptions);
      ASPECT_CHECK_MSG(written.ok(), written.error().message);
      saved.push_back(readFile(folder / name));
    }
    glb = folder / "fuzz.glb";
    gltf = folder / "fuzz.gltf";
  }
};

const AssetFixture& fixture() {
  static const AssetFixture f;
  return f;
}

}  // namespace

std::vector<std::string> assetFixtureSeeds() {
  return fixture().saved;
}

bool assetTarget(Bytes input) {
  const AssetFixture& f = fixture();
  // The importer tells the two forms apart by content; the name only needs to be the file's.
  const fs::path& path = input.size() >= 4 && asText(input).substr(0, 4) == "glTF" ? f.glb : f.gltf;
  writeFile(path, asText(input));
  auto imported = asset::importGltf(path);
  if (!imported) return refused(imported.error(), path.string());
  const asset::ImportedAsset& a = *imported;
  ASPECT_CHECK(a.positions.size() % 3 == 0 && !a.indices.empty());
  for (uint32_t i : a.indices) ASPECT_CHECK(i < a.vertexCount());
  ASPECT_CHECK(a.chartTable.size() == size_t(a.chartCount) * 8);
  ASPECT_CHECK(a.cellTable.size() == size_t(a.cellCount) * 8);
  return true;
}

}  // namespace aspect::fuzz
