#include "aspect/asset/gltf_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "aspect/asset/gltf_import.h"
#include "aspect/capture/snapshot.h"
#include "aspect/io/image_io.h"
#include "test_scene.h"

namespace aspect::asset {
namespace {

namespace fs = std::filesystem;

io::ImageRGBA patternImage(int w, int h, int seed) {
  io::ImageRGBA image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.at(x, y);
      const double u = double(x) / w, v = double(y) / h;
      p[0] = float(0.5 + 0.4 * std::sin(11.0 * u + seed + 5.0 * v));
      p[1] = float(0.5 + 0.4 * std::sin(9.0 * v * (1 + 0.1 * seed)));
      p[2] = float(0.5 + 0.3 * std::sin(0.2 * (x + 2 * y) + seed));
      p[3] = 1.0f;
    }
  return image;
}

// The cube seen from three sides, baked at a small fixed layout, and its display mesh.
struct BakedCube {
  test::SurfaceScene s{"cube.obj"};
  samples::SampleStore store{*s.atlas};
  std::optional<compress::ImageRepresentation> rep;
  std::optional<drawable::ChartMesh> mesh;
  BakedCube() {
    const Bounds3 b = s.scene->tessellation().bounds();
    for (int i = 0; i < 3; ++i) {
      const double a = (-50 + 50 * i) * kPi / 180;
      const Vec3 dir(std::sin(a), 0.4, std::cos(a));
      const camera::Camera cam = camera::Camera::lookAt(b.center() + 2.0 * b.diagonal() * dir,
                                                        b.center(), Vec3::UnitY(), 35.0, 96, 72)
                                     .value();
      auto captured = capture::captureSnapshot(*s.atlas, *s.scene, cam, patternImage(96, 72, i),
                                               samples::SourceId(i + 1), "view");
      EXPECT_TRUE(captured.ok());
      EXPECT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
    }
    const reconstruct::Reconstructor lwr(store);
    compress::BakeOptions options;
    options.layout.fixedCells = 6;
    options.layout.fixedDirections = 5;
    rep = compress::ImageRepresentation::bake(lwr, options);
    mesh =
        drawable::ChartMesh::buildForDisplay(*s.atlas, {}, drawable::kDisplayRelativeTolerance, 4);
  }
};

BakedCube& cube() {
  static BakedCube baked;
  return baked;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "aspect-asset-tests";
  fs::create_directories(dir);
  return dir / name;
}

TEST(GltfExport, ImportGivesBackTheRepresentationsTablesAndPages) {
  const BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  const fs::path path = scratch("tables.gltf");
  ExportOptions options;
  options.format = PageFormat::Png;
  ExportStats stats;
  ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, path, options, {}, &stats).ok());
  auto imported = importGltf(path);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const ImportedAsset& a = *imported;
  EXPECT_EQ(a.chartCount, c.rep->chartCount());
  EXPECT_EQ(a.vertexCount(), c.mesh->vertices().size());
  EXPECT_EQ(a.indices, c.mesh->indices());
  EXPECT_EQ(a.translation, c.mesh->origin());
  size_t differing = 0;
  for (size_t i = 0; i < a.vertexCount(); ++i) {
    const drawable::ChartVertex& v = c.mesh->vertices()[i];
    for (int k = 0; k < 3; ++k) differing += a.positions[i * 3 + size_t(k)] != v.position[k];
    for (int k = 0; k < drawable::kChartsPerVertex; ++k) {
      const std::vector<float>& grid = k < 2 ? a.grid01 : a.grid23;
      differing += grid[i * 4 + size_t(k % 2) * 2] != v.grid[k][0];
      differing += grid[i * 4 + size_t(k % 2) * 2 + 1] != v.grid[k][1];
      differing += a.chartWeights[i * 4 + size_t(k)] != v.weight[k];
      differing += a.chartIds[i * 4 + size_t(k)] != float(v.chart[k]);
    }
  }
  EXPECT_EQ(differing, 0u);
  long cell = 0;
  for (int chart = 0; chart < c.rep->chartCount(); ++chart) {
    const compress::ChartLayout& L = c.rep->chart(chart);
    const float* t = a.chartTable.data() + size_t(chart) * 8;
    EXPECT_EQ(t[0], float(L.x));
    EXPECT_EQ(t[1], float(L.y));
    EXPECT_EQ(t[2], float(L.page));
    EXPECT_EQ(t[3], float(L.cells));
    EXPECT_EQ(t[4], float(L.directions));
    EXPECT_EQ(t[5], L.radius);
    EXPECT_EQ(t[6], float(cell));
    for (int cy = 0; cy < L.cells; ++cy)
      for (int cx = 0; cx < L.cells; ++cx, ++cell) {
        const float* f = a.cellTable.data() + size_t(cell) * 8;
        const manifold::Frame& frame = c.rep->cellFrame(chart, cx, cy);
        EXPECT_FLOAT_EQ(f[0], float(frame.T.x()));
        EXPECT_FLOAT_EQ(f[6], float(frame.N.z()));
        EXPECT_EQ(f[3] > 0.5f, c.rep->cellEmpty(chart, cx, cy));
      }
  }
  EXPECT_EQ(cell, a.cellCount);
  // PNG pages hold colour / colorScale in 8-bit sRGB: within half a code of it.
  ASSERT_EQ(int(a.pages.size()), c.rep->pageCount());
  double worst = 0.0;
  for (int p = 0; p < c.rep->pageCount(); ++p) {
    ASSERT_EQ(a.pages[size_t(p)].width, c.rep->pageWidth(p));
    ASSERT_EQ(a.pages[size_t(p)].height, c.rep->pageHeight(p));
    const std::vector<float>& want = c.rep->page(p);
    for (size_t i = 0; i < want.size() / 3; ++i)
      for (int k = 0; k < 3; ++k) {
        const float stored = a.pages[size_t(p)].pixels[i * 4 + size_t(k)] * a.colorScale;
        const double code = std::abs(io::linearToSrgb(std::min(1.0f, want[i * 3 + k])) -
                                     io::linearToSrgb(std::min(1.0f, stored)));
        worst = std::max(worst, code);
      }
  }
  EXPECT_LE(worst, 0.5 / 255 + 1e-6);
  EXPECT_FALSE(a.vertexShader.empty());
  EXPECT_FALSE(a.fragmentShader.empty());
}

// One colour seen from every view: the base colour texture holds it wherever the views saw the
// surface, and every vertex's texture coordinates fall inside its own tile.
TEST(FallbackTexture, HoldsAConstantColourAndKeepsEachVertexInItsTile) {
  BakedCube& c = cube();
  samples::SampleStore store(*c.s.atlas);
  const Bounds3 b = c.s.scene->tessellation().bounds();
  io::ImageRGBA flat(96, 72);
  for (size_t i = 0; i < flat.pixels.size(); i += 4)
    flat.pixels[i] = 0.6f, flat.pixels[i + 1] = 0.3f, flat.pixels[i + 2] = 0.1f,
    flat.pixels[i + 3] = 1.0f;
  for (int i = 0; i < 4; ++i) {
    const double a = (45 + 90 * i) * kPi / 180;
    const Vec3 dir(std::sin(a), 0.5, std::cos(a));
    const camera::Camera cam = camera::Camera::lookAt(b.center() + 2.0 * b.diagonal() * dir,
                                                      b.center(), Vec3::UnitY(), 35.0, 96, 72)
                                   .value();
    auto captured =
        capture::captureSnapshot(*c.s.atlas, *c.s.scene, cam, flat, samples::SourceId(i + 1), "v");
    ASSERT_TRUE(captured.ok());
    ASSERT_TRUE(store.setSource(samples::SourceId(i + 1), *captured));
  }
  const reconstruct::Reconstructor lwr(store);
  auto rep = compress::ImageRepresentation::bake(lwr);
  ASSERT_TRUE(rep);
  FallbackTextureOptions options;
  auto texture = bakeFallbackTexture(*rep, *c.mesh, options);
  ASSERT_TRUE(texture.ok()) << texture.error().message;
  long seen = 0, off = 0;
  for (int y = 0; y < texture->image.height; ++y)
    for (int x = 0; x < texture->image.width; ++x) {
      const float* p = texture->image.at(x, y);
      if (p[0] == float(options.holeColour.x()) && p[1] == 0.0f) continue;  // unseen (the bottom)
      ++seen;
      off += std::abs(p[0] - 0.6f) > 2e-3f || std::abs(p[1] - 0.3f) > 2e-3f ||
             std::abs(p[2] - 0.1f) > 2e-3f;
    }
  EXPECT_GT(seen, long(texture->image.width) * texture->image.height / 2);
  EXPECT_EQ(off, 0);
  // The tiles are (inner + 2 gutter) texels square; a vertex's coordinates stay inside the inner
  // part of one of them.
  const int side = options.texelsPerTile + 2 * options.gutter;
  size_t outside = 0;
  for (size_t i = 0; i < c.mesh->vertices().size(); ++i) {
    const double x = texture->uv[i * 2] * texture->image.width;
    const double y = texture->uv[i * 2 + 1] * texture->image.height;
    const double tx = std::fmod(x, side), ty = std::fmod(y, side);
    outside += tx < options.gutter - 1e-3 || tx > side - options.gutter + 1e-3 ||
               ty < options.gutter - 1e-3 || ty > side - options.gutter + 1e-3;
  }
  EXPECT_EQ(outside, 0u);
}

// A damaged or foreign asset is refused with the file and the problem named.
TEST(GltfImport, RefusesDamagedAssets) {
  const BakedCube& c = cube();
  const fs::path good = scratch("good.gltf");
  ExportOptions options;
  options.format = PageFormat::Png;
  ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, good, options).ok());
  std::ifstream in(good);
  const nlohmann::json asset = nlohmann::json::parse(in);
  auto refused = [&](const std::string& name, const nlohmann::json& changed,
                     const std::string& problem) {
    const fs::path path = scratch(name + ".gltf");
    std::ofstream(path) << changed.dump();
    auto imported = importGltf(path);
    ASSERT_FALSE(imported.ok()) << name;
    EXPECT_NE(imported.error().message.find(path.string()), std::string::npos)
        << imported.error().message;
    EXPECT_NE(imported.error().message.find(problem), std::string::npos)
        << name << ": " << imported.error().message;
  };
  const std::string ext = std::string("/meshes/0/primitives/0/extensions/") + kExtensionName;
  nlohmann::json changed = asset;
  changed[nlohmann::json::json_pointer(ext + "/version")] = 7;
  refused("version", changed, "version 7");
  changed = asset;
  changed[nlohmann::json::json_pointer(ext + "/cells/count")] = 1 << 30;
  refused("cells", changed, "too short for its count");
  changed = asset;
  changed[nlohmann::json::json_pointer(ext + "/charts/count")] = 2;
  refused("charts", changed, "names a chart that is not in");
  changed = asset;
  changed[nlohmann::json::json_pointer(ext + "/colorScale")] = -1;
  refused("scale", changed, "colorScale");
  changed = asset;
  changed[nlohmann::json::json_pointer(ext)].erase("shader");
  refused("shader", changed, "malformed");
  changed = asset;
  changed["meshes"][0]["primitives"][0].erase("extensions");
  refused("plain", changed, "not an asset Aspect exported");
  changed = asset;
  changed["accessors"][0]["count"] = 1 << 28;
  refused("accessor", changed, "past its buffer");
  const fs::path cut = scratch("cut.gltf");
  std::ofstream(cut) << asset.dump().substr(0, 200);
  auto truncated = importGltf(cut);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message.find("not a readable glTF asset"), std::string::npos)
      << truncated.error().message;
}

}  // namespace
}  // namespace aspect::asset
