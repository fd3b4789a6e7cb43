#include "aspect/asset/gltf_export.h"

#include <Imath/half.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "aspect/asset/gltf_import.h"
#include "aspect/capture/snapshot.h"
#include "aspect/compress/wavelet_representation.h"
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

// A .glb's JSON and binary chunk, and a .glb written from them (the tests' surgery on assets).
struct Glb {
  nlohmann::json json;
  std::string bin;
};
Glb readGlb(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string glb((std::istreambuf_iterator<char>(in)), {});
  uint32_t jsonLength = 0, binLength = 0;
  std::memcpy(&jsonLength, glb.data() + 12, 4);
  const size_t binStart = 20 + jsonLength;
  std::memcpy(&binLength, glb.data() + binStart, 4);
  return {nlohmann::json::parse(glb.substr(20, jsonLength)), glb.substr(binStart + 8, binLength)};
}
void writeGlb(const fs::path& path, const Glb& glb) {
  std::string json = glb.json.dump();
  json.resize((json.size() + 3) & ~size_t(3), ' ');
  const uint32_t header[] = {0x46546C67u, 2u, uint32_t(28 + json.size() + glb.bin.size()),
                             uint32_t(json.size()), 0x4E4F534Au};
  const uint32_t binHeader[] = {uint32_t(glb.bin.size()), 0x004E4942u};
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(header), sizeof header);
  out << json;
  out.write(reinterpret_cast<const char*>(binHeader), sizeof binHeader);
  out << glb.bin;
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
        // Half floats: unit vectors to within 2^-11.
        EXPECT_NEAR(f[0], frame.T.x(), 1.0 / 2048);
        EXPECT_NEAR(f[6], frame.N.z(), 1.0 / 2048);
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

// An asset of the extension's version 1, whose cell frames were floats, still reads, to the same
// frames (as exact as version 2's halves allow).
TEST(GltfImport, ReadsVersionOneWithFloatCellFrames) {
  const BakedCube& c = cube();
  ExportOptions options;
  options.format = PageFormat::Png;
  const fs::path v2 = scratch("v2.glb");
  ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, v2, options).ok());
  Glb glb = readGlb(v2);
  // The cells rewritten as floats, in a view of their own at the end of the binary chunk.
  nlohmann::json& ext = glb.json["meshes"][0]["primitives"][0]["extensions"][kExtensionName];
  const nlohmann::json& halves = glb.json["bufferViews"][ext["cells"]["bufferView"].get<int>()];
  const size_t count = ext["cells"]["count"].get<size_t>() * 8;
  std::vector<float> floats(count);
  for (size_t i = 0; i < count; ++i) {
    uint16_t bits;
    std::memcpy(&bits, glb.bin.data() + halves["byteOffset"].get<size_t>() + 2 * i, 2);
    Imath::half h;
    h.setBits(bits);
    floats[i] = float(h);
  }
  glb.json["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", glb.bin.size()}, {"byteLength", count * sizeof(float)}});
  glb.bin.append(reinterpret_cast<const char*>(floats.data()), count * sizeof(float));
  glb.json["buffers"][0]["byteLength"] = glb.bin.size();
  ext["cells"]["bufferView"] = glb.json["bufferViews"].size() - 1;
  auto write = [&](const fs::path& path, int version) {
    ext["version"] = version;
    writeGlb(path, glb);
  };
  const fs::path v1 = scratch("v1.glb");
  write(v1, 1);
  auto fromV1 = importGltf(v1), fromV2 = importGltf(v2);
  ASSERT_TRUE(fromV1.ok()) << fromV1.error().message;
  ASSERT_TRUE(fromV2.ok()) << fromV2.error().message;
  EXPECT_EQ(fromV1->cellTable, fromV2->cellTable);
  EXPECT_EQ(fromV1->chartTable, fromV2->chartTable);
  // The version is what tells the two apart: the same floats read as halves are another table.
  write(v1, 2);
  auto misread = importGltf(v1);
  EXPECT_TRUE(!misread.ok() || misread->cellTable != fromV2->cellTable);
}

// The wavelet form carries the pages as the wavelet's stored form: the importer decodes the
// pages WaveletRepresentation::decode gives, and the file is smaller than with PNG pages.
TEST(GltfExport, AWaveletAssetCarriesTheWaveletsPages) {
  const BakedCube& c = cube();
  ASSERT_TRUE(c.rep);
  ExportOptions options;
  options.representation = AssetRepresentation::Wavelet;
  options.wavelet.step = 0.064;
  const fs::path path = scratch("wavelet.glb");
  ExportStats stats;
  ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, path, options, {}, &stats).ok());
  ExportOptions png;
  png.format = PageFormat::Png;
  ExportStats pngStats;
  ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, scratch("png.glb"), png, {}, &pngStats).ok());
  EXPECT_LT(stats.pageBytes, pngStats.pageBytes);
  EXPECT_LT(stats.fileBytes, pngStats.fileBytes);

  auto imported = importGltf(path);
  ASSERT_TRUE(imported.ok()) << imported.error().message;
  const ImportedAsset& a = *imported;
  const auto wavelet = compress::WaveletRepresentation::compress(*c.rep, options.wavelet);
  ASSERT_TRUE(wavelet.ok());
  const compress::ImageRepresentation decoded = wavelet->decode();
  ASSERT_EQ(int(a.pages.size()), decoded.pageCount());
  double worst = 0.0, fromImage = 0.0;
  long values = 0;
  for (int p = 0; p < decoded.pageCount(); ++p) {
    ASSERT_EQ(a.pages[size_t(p)].width, decoded.pageWidth(p));
    ASSERT_EQ(a.pages[size_t(p)].height, decoded.pageHeight(p));
    const std::vector<float>& want = decoded.page(p);
    for (size_t i = 0; i < want.size() / 3; ++i)
      for (int k = 0; k < 3; ++k) {
        const float stored = a.pages[size_t(p)].pixels[i * 4 + size_t(k)] * a.colorScale;
        worst = std::max(worst, double(std::abs(stored - want[i * 3 + k])));
      }
  }
  EXPECT_LE(worst, 1e-5 * a.colorScale);
  // Against the bake's own pixels, in the cells that saw something (the wavelet fills empty
  // ones with the chart's mean, where the bake holds none).
  for (int chart = 0; chart < c.rep->chartCount(); ++chart) {
    const compress::ChartLayout& L = c.rep->chart(chart);
    for (int cy = 0; cy < L.cells; ++cy)
      for (int cx = 0; cx < L.cells; ++cx) {
        if (c.rep->cellEmpty(chart, cx, cy)) continue;
        for (int j = 0; j < L.directions; ++j)
          for (int i = 0; i < L.directions; ++i) {
            const int px = cx * L.directions + i, py = cy * L.directions + j;
            const Vec3f want = c.rep->pixel(chart, px, py);
            const float* got = a.pages[size_t(L.page)].at(L.x + px, L.y + py);
            for (int k = 0; k < 3; ++k) {
              const double d = got[k] * a.colorScale - want[k];
              fromImage += d * d;
              ++values;
            }
          }
      }
  }
  // And the wavelet did drop something (the pages are not the bake's own), within about a step
  // (RMS, linear).
  const double rms = std::sqrt(fromImage / double(std::max(values, 1L)));
  EXPECT_GT(rms, 1e-4);
  EXPECT_LT(rms, 0.064);

  // A damaged stored form is refused by name, and so is a layout that disagrees with the table.
  std::ifstream glb(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(glb)), {});
  glb.close();
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, bytes.data() + 12, 4);
  const nlohmann::json j = nlohmann::json::parse(bytes.substr(20, jsonLength));
  const nlohmann::json& ext = j["meshes"][0]["primitives"][0]["extensions"][kExtensionName];
  ASSERT_TRUE(ext.contains("wavelet"));
  ASSERT_FALSE(ext.contains("pages"));
  const int view = ext["wavelet"]["bufferView"];
  const size_t at =
      20 + ((jsonLength + 3) & ~3u) + 8 + j["bufferViews"][view]["byteOffset"].get<size_t>();
  const size_t length = j["bufferViews"][view]["byteLength"].get<size_t>();
  std::string damaged = bytes;
  damaged[at + length / 2] = char(damaged[at + length / 2] ^ 0x5a);
  const fs::path bad = scratch("wavelet-damaged.glb");
  std::ofstream(bad, std::ios::binary) << damaged;
  auto refused = importGltf(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find(bad.string() + " (its wavelet)"), std::string::npos)
      << refused.error().message;
  // Pages past the extension's pageCount or layerSize: refused before they are decoded.
  Glb edited = readGlb(path);
  nlohmann::json& wext = edited.json["meshes"][0]["primitives"][0]["extensions"][kExtensionName];
  wext["wavelet"]["pageCount"] = wext["wavelet"]["pageCount"].get<int>() + 1;
  writeGlb(bad, edited);
  refused = importGltf(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("not its pageCount"), std::string::npos)
      << refused.error().message;
  wext["wavelet"]["pageCount"] = wext["wavelet"]["pageCount"].get<int>() - 1;
  wext["layerSize"][0] = wext["layerSize"][0].get<int>() - 1;
  writeGlb(bad, edited);
  refused = importGltf(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("allowed"), std::string::npos) << refused.error().message;

  std::string foreign = bytes;
  foreign.replace(at, 4, "ASPX");
  std::ofstream(bad, std::ios::binary) << foreign;
  refused = importGltf(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("not an Aspect wavelet"), std::string::npos)
      << refused.error().message;
  const int charts = ext["charts"]["bufferView"];
  const size_t table =
      20 + ((jsonLength + 3) & ~3u) + 8 + j["bufferViews"][charts]["byteOffset"].get<size_t>();
  std::string moved = bytes;
  for (int chart = 0; chart < c.rep->chartCount(); ++chart)
    if (c.rep->chart(chart).cells > 0) {
      const float x = float(c.rep->chart(chart).x + 1);
      std::memcpy(moved.data() + table + size_t(chart) * 32, &x, 4);
      break;
    }
  std::ofstream(bad, std::ios::binary) << moved;
  refused = importGltf(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("layout differs from the chart table"), std::string::npos)
      << refused.error().message;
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
  // part of one of them (which one, and which way up, the test below checks).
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

// The texel at each vertex's coordinates holds the hemisphere mean at the vertex's own surface
// point (found from its face chart's grid coordinates): the right tile, the right way up.
TEST(FallbackTexture, EachVertexReadsTheMeanAtItsOwnPoint) {
  BakedCube& c = cube();
  FallbackTextureOptions options;
  auto texture = bakeFallbackTexture(*c.rep, *c.mesh, options);
  ASSERT_TRUE(texture.ok()) << texture.error().message;
  const HemisphereMean mean(*c.rep);
  const manifold::Atlas& atlas = *c.s.atlas;
  long compared = 0, close = 0;
  double largest = 0.0;
  for (size_t i = 0; i < c.mesh->vertices().size(); ++i) {
    const drawable::ChartVertex& v = c.mesh->vertices()[i];
    int slot = 0;
    while (slot < drawable::kChartsPerVertex &&
           (v.chart[slot] < 0 || atlas.kind(v.chart[slot]) != manifold::ChartKind::Face))
      ++slot;
    ASSERT_LT(slot, drawable::kChartsPerVertex);
    const Vec2 st =
        compress::chartFromGrid(atlas, v.chart[slot], Vec2(v.grid[slot][0], v.grid[slot][1]));
    const auto corner = atlas.cornerFromChart(v.chart[slot], st);
    if (!corner) continue;
    const auto want = mean.at(*corner);
    if (!want) continue;
    const int x =
        std::clamp(int(texture->uv[i * 2] * texture->image.width), 0, texture->image.width - 1);
    const int y = std::clamp(int(texture->uv[i * 2 + 1] * texture->image.height), 0,
                             texture->image.height - 1);
    const float* p = texture->image.at(x, y);
    const double d = (Vec3(p[0], p[1], p[2]) - *want).cwiseAbs().maxCoeff();
    largest = std::max(largest, d);
    ++compared;
    close += d < 0.03;  // half a texel away at most, on a smooth mean
  }
  EXPECT_GT(compared, long(c.mesh->vertices().size() / 2));
  EXPECT_GE(double(close), 0.98 * double(compared)) << "largest difference " << largest;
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
  changed[nlohmann::json::json_pointer(ext + "/cells/count")] = 1 << 20;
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
  changed = asset;
  changed[nlohmann::json::json_pointer(ext + "/layerSize/0")] = 1e300;
  refused("layer", changed, "layerSize must be a whole number");
  changed = asset;
  changed["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] =
      changed[nlohmann::json::json_pointer(ext + "/pages/0/index")];  // a page's image
  refused("twice", changed, "used twice");
  changed = asset;
  changed["buffers"][0]["uri"] = "/dev/zero";  // would never end; not opened at all
  refused("external", changed, "external file");
  changed = asset;
  changed["images"][1].erase("bufferView");
  changed["images"][1]["uri"] = "/dev/zero";
  refused("image", changed, "not embedded");
  changed = asset;
  std::string deep = "1";
  for (int i = 0; i < 200; ++i) deep = "[" + deep + "]";
  changed["extras"] = nlohmann::json::parse(deep);
  refused("deep", changed, "nests deeper");
  // Tables whose entries point outside the pages or the cell table, through the buffer itself.
  auto withTable = [&](const std::string& name, int entry, float value,
                       const std::string& problem) {
    const fs::path base = scratch(name + ".glb");
    ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, base, options).ok());
    std::ifstream glb(base, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(glb)), {});
    glb.close();
    uint32_t jsonLength = 0;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    const nlohmann::json j = nlohmann::json::parse(bytes.substr(20, jsonLength));
    const int view =
        j["meshes"][0]["primitives"][0]["extensions"][kExtensionName]["charts"]["bufferView"];
    const size_t bin = 20 + ((jsonLength + 3) & ~3u) + 8;
    const size_t at = bin + j["bufferViews"][view]["byteOffset"].get<size_t>();
    for (int chart = 0; chart < c.rep->chartCount(); ++chart)
      if (c.rep->chart(chart).cells > 0) {
        std::memcpy(bytes.data() + at + (size_t(chart) * 8 + size_t(entry)) * 4, &value, 4);
        break;
      }
    std::ofstream(base, std::ios::binary) << bytes;
    auto imported = importGltf(base);
    ASSERT_FALSE(imported.ok()) << name;
    EXPECT_NE(imported.error().message.find(problem), std::string::npos)
        << name << ": " << imported.error().message;
  };
  withTable("tile", 0, 1e6f, "outside its page");
  withTable("huge", 0, 1e30f, "past 2^24");
  withTable("first-cell", 6, 1e6f, "past the cell table");
  withTable("directions", 4, 0.0f, "out of range");
  withTable("fraction", 3, 2.5f, "not a whole number");
  // A .glb whose binary chunk claims more than the file holds, and one cut inside a chunk
  // header.
  {
    const fs::path base = scratch("framing.glb");
    ASSERT_TRUE(exportGltf(*c.rep, *c.mesh, base, options).ok());
    std::ifstream glb(base, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(glb)), {});
    glb.close();
    uint32_t jsonLength = 0;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    const size_t bin = 20 + ((jsonLength + 3) & ~3u);
    std::string longer = bytes;
    const uint32_t claim = uint32_t(bytes.size() - bin);  // 8 more than there is
    std::memcpy(longer.data() + bin, &claim, 4);
    std::ofstream(base, std::ios::binary) << longer;
    auto imported = importGltf(base);
    ASSERT_FALSE(imported.ok());
    EXPECT_NE(imported.error().message.find("binary chunk runs past"), std::string::npos)
        << imported.error().message;
    // A buffer of length 0 beside a binary chunk (tinygltf throws on it).
    nlohmann::json j = nlohmann::json::parse(bytes.substr(20, jsonLength));
    j["buffers"][0]["byteLength"] = 0;
    std::string text = j.dump();
    ASSERT_LE(text.size(), jsonLength);
    text.resize(jsonLength, ' ');
    std::string empty = bytes;
    empty.replace(20, jsonLength, text);
    std::ofstream(base, std::ios::binary) << empty;
    imported = importGltf(base);
    ASSERT_FALSE(imported.ok());
    EXPECT_NE(imported.error().message.find("not a readable glTF asset"), std::string::npos)
        << imported.error().message;
    std::string cut = bytes.substr(0, bin + 4);
    const uint32_t length = uint32_t(cut.size());
    std::memcpy(cut.data() + 8, &length, 4);
    std::ofstream(base, std::ios::binary) << cut;
    imported = importGltf(base);
    ASSERT_FALSE(imported.ok());
    EXPECT_NE(imported.error().message.find("chunk header runs past"), std::string::npos)
        << imported.error().message;
  }
  const fs::path cut = scratch("cut.gltf");
  std::ofstream(cut) << asset.dump().substr(0, 200);
  auto truncated = importGltf(cut);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message.find("not a readable glTF asset"), std::string::npos)
      << truncated.error().message;
}

}  // namespace
}  // namespace aspect::asset
