#include "aspect/asset/gltf_export.h"

#include <Imath/half.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "aspect/io/image_io.h"
#include "aspect/shaders/shader_sources.h"
#include "aspect/util/atomic_file.h"

namespace aspect::asset {
namespace {

// glTF's enumerations (the specification's numbers).
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

// A tinygltf::Value from JSON, for the extension object (tinygltf's own tree type).
tinygltf::Value toValue(const nlohmann::json& j) {
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (const auto& [key, value] : j.items()) o[key] = toValue(value);
    return tinygltf::Value(std::move(o));
  }
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& value : j) a.push_back(toValue(value));
    return tinygltf::Value(std::move(a));
  }
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer()) return tinygltf::Value(j.get<int>());
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  return tinygltf::Value();
}

// The model's one buffer, filled view by view, each view 4-byte aligned.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }
  int addView(const void* data, size_t bytes, int target = 0) {
    std::vector<unsigned char>& buffer = model_.buffers[0].data;
    buffer.resize((buffer.size() + 3) & ~size_t(3), 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return int(model_.bufferViews.size()) - 1;
  }
  // An accessor over a new view of `values` (count elements of `type`, float or uint32).
  template <class T>
  int addAccessor(const std::vector<T>& values, int type, int componentType, size_t count,
                  int target, bool bounds = false) {
    tinygltf::Accessor accessor;
    accessor.bufferView = addView(values.data(), values.size() * sizeof(T), target);
    accessor.componentType = componentType;
    accessor.type = type;
    accessor.count = count;
    if (bounds) {  // POSITION's are required: exactly the values' extremes
      const size_t width = values.size() / std::max<size_t>(count, 1);
      accessor.minValues.assign(width, std::numeric_limits<double>::infinity());
      accessor.maxValues.assign(width, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < values.size(); ++i) {
        accessor.minValues[i % width] = std::min(accessor.minValues[i % width], double(values[i]));
        accessor.maxValues[i % width] = std::max(accessor.maxValues[i % width], double(values[i]));
      }
    }
    model_.accessors.push_back(accessor);
    return int(model_.accessors.size()) - 1;
  }
  int addImage(const std::string& bytes, const std::string& mimeType, const std::string& name) {
    tinygltf::Image image;
    image.name = name;
    image.mimeType = mimeType;
    image.bufferView = addView(bytes.data(), bytes.size());
    model_.images.push_back(image);
    return int(model_.images.size()) - 1;
  }

 private:
  tinygltf::Model& model_;
};

std::string lowercaseExtension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace

Status exportGltf(const compress::ImageRepresentation& rep, const drawable::ChartMesh& mesh,
                  const std::filesystem::path& output, const ExportOptions& options,
                  const ProgressCallback& progress, ExportStats* stats) {
  const std::string name = output.string();
  const std::string fileType = lowercaseExtension(output);
  if (fileType != ".glb" && fileType != ".gltf")
    return Error{name + ": an asset is written as .glb or .gltf (got '" +
                 output.extension().string() + "')"};
  if (options.format == PageFormat::Jpeg && (options.quality < 1 || options.quality > 100))
    return Error{name + ": JPEG quality must be 1 to 100 (got " + std::to_string(options.quality) +
                 ")"};
  if (rep.pageCount() == 0) return Error{name + ": the representation has no pixels to export"};
  if (mesh.triangleCount() == 0) return Error{name + ": the mesh has no triangles to export"};
  auto report = [&](double fraction) { return !progress || progress(fraction); };
  const auto cancelled = [&] { return Error{name + ": export cancelled"}; };

  ExportStats s;
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  BufferWriter buffer(model);

  // The fallback texture first: it fails on a mesh that is not over the representation's atlas.
  auto fallback = bakeFallbackTexture(rep, mesh, options.fallback);
  if (!fallback) return Error{name + ": " + fallback.error().message};
  if (!report(0.2)) return cancelled();

  // Geometry, one view per attribute.
  const std::vector<drawable::ChartVertex>& vertices = mesh.vertices();
  const size_t nv = vertices.size();
  std::vector<float> positions, grid01, grid23, weights, charts;
  positions.reserve(nv * 3);
  for (const drawable::ChartVertex& v : vertices) {
    positions.insert(positions.end(), v.position, v.position + 3);
    grid01.insert(grid01.end(), {v.grid[0][0], v.grid[0][1], v.grid[1][0], v.grid[1][1]});
    grid23.insert(grid23.end(), {v.grid[2][0], v.grid[2][1], v.grid[3][0], v.grid[3][1]});
    weights.insert(weights.end(), v.weight, v.weight + drawable::kChartsPerVertex);
    for (int k = 0; k < drawable::kChartsPerVertex; ++k) charts.push_back(float(v.chart[k]));
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      buffer.addAccessor(positions, TINYGLTF_TYPE_VEC3, kFloat, nv, kArrayBuffer, true);
  primitive.attributes["TEXCOORD_0"] =
      buffer.addAccessor(fallback->uv, TINYGLTF_TYPE_VEC2, kFloat, nv, kArrayBuffer);
  primitive.attributes["_ASPECT_GRID01"] =
      buffer.addAccessor(grid01, TINYGLTF_TYPE_VEC4, kFloat, nv, kArrayBuffer);
  primitive.attributes["_ASPECT_GRID23"] =
      buffer.addAccessor(grid23, TINYGLTF_TYPE_VEC4, kFloat, nv, kArrayBuffer);
  primitive.attributes["_ASPECT_WEIGHTS"] =
      buffer.addAccessor(weights, TINYGLTF_TYPE_VEC4, kFloat, nv, kArrayBuffer);
  primitive.attributes["_ASPECT_CHARTS"] =
      buffer.addAccessor(charts, TINYGLTF_TYPE_VEC4, kFloat, nv, kArrayBuffer);
  primitive.indices = buffer.addAccessor(mesh.indices(), TINYGLTF_TYPE_SCALAR, kUnsignedInt,
                                         mesh.indices().size(), kElementArrayBuffer);
  primitive.material = 0;

  // Samplers: the fallback filtered as any texture; the pages bilinear without mipmaps, since
  // the shader computes its own texel positions inside each cell's square.
  tinygltf::Sampler smooth, pages;
  smooth.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  smooth.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  pages.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  pages.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  for (tinygltf::Sampler* sampler : {&smooth, &pages}) {
    sampler->wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler->wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  }
  model.samplers = {smooth};
  if (options.representation == AssetRepresentation::Image) model.samplers.push_back(pages);

  // Images: the fallback, then the pages, 8-bit sRGB (colour / colorScale: the function is
  // linear light and may pass 1, as a highlight does).
  const bool jpeg = options.format == PageFormat::Jpeg;
  const std::string ext = jpeg ? ".jpg" : ".png", mime = jpeg ? "image/jpeg" : "image/png";
  io::WriteOptions write;
  write.jpegQuality = options.quality;
  // Neighbouring pixels of a page belong to different directions and cells: full chroma.
  write.jpegSubsampleChroma = false;
  {
    io::WriteOptions fallbackWrite = write;
    fallbackWrite.jpegSubsampleChroma = true;
    auto bytes = io::encodeImage(fallback->image, ext, fallbackWrite);
    if (!bytes) return Error{name + ": the fallback texture: " + bytes.error().message};
    s.fallbackBytes = bytes->size();
    buffer.addImage(*bytes, mime, "fallback");
    tinygltf::Texture texture;
    texture.sampler = 0;
    texture.source = 0;
    texture.name = "fallback";
    model.textures.push_back(texture);
  }
  // The pages as images, or as a wavelet: its stored form, and the pages a reader decodes from
  // it (the colour scale is theirs, so that a reader's 8-bit textures clip nothing).
  const bool wavelet = options.representation == AssetRepresentation::Wavelet;
  std::string waveletBytes;
  std::vector<std::vector<float>> decodedPages;
  if (wavelet) {
    auto compressed = compress::WaveletRepresentation::compress(
        rep, options.wavelet, [&](double f) { return report(0.2 + 0.5 * f); });
    if (!compressed)
      return compressed.error().message == "cancelled"
                 ? cancelled()
                 : Error{name + ": " + compressed.error().message};
    waveletBytes = compressed->serialize();
    auto decoded =
        compress::WaveletRepresentation::decodePages(waveletBytes, rep.chartCount(), name);
    if (!decoded) return decoded.error();
    decodedPages = std::move(decoded->pages);
    if (!report(0.9)) return cancelled();
  }
  float largest = 0.0f;
  for (int p = 0; p < rep.pageCount(); ++p)
    for (float v : wavelet ? decodedPages[size_t(p)] : rep.page(p)) largest = std::max(largest, v);
  s.colorScale = std::max(1.0f, largest);
  nlohmann::json pageTextures = nlohmann::json::array();
  int layerWidth = 0, layerHeight = 0;
  if (wavelet) {
    for (int p = 0; p < rep.pageCount(); ++p) {
      layerWidth = std::max(layerWidth, rep.pageWidth(p));
      layerHeight = std::max(layerHeight, rep.pageHeight(p));
    }
    s.pageBytes = waveletBytes.size();
  }
  for (int p = 0; p < rep.pageCount() && !wavelet; ++p) {
    io::ImageRGBA image(rep.pageWidth(p), rep.pageHeight(p));
    const std::vector<float>& pixels = rep.page(p);
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
      for (int c = 0; c < 3; ++c) image.pixels[i * 4 + c] = pixels[i * 3 + c] / s.colorScale;
      image.pixels[i * 4 + 3] = 1.0f;
    }
    auto bytes = io::encodeImage(image, ext, write);
    if (!bytes) return Error{name + ": page " + std::to_string(p) + ": " + bytes.error().message};
    s.pageBytes += bytes->size();
    tinygltf::Texture texture;
    texture.sampler = 1;
    texture.source = buffer.addImage(*bytes, mime, "page " + std::to_string(p));
    texture.name = "page " + std::to_string(p);
    model.textures.push_back(texture);
    pageTextures.push_back({{"index", int(model.textures.size()) - 1}});
    layerWidth = std::max(layerWidth, image.width);
    layerHeight = std::max(layerHeight, image.height);
    if (!report(0.2 + 0.7 * (p + 1) / rep.pageCount())) return cancelled();
  }

  // The chart and cell tables, as the shader reads them (RGBA float texels).
  std::vector<float> chartTable, cellTable;
  long cells = 0;
  for (int c = 0; c < rep.chartCount(); ++c) {
    const compress::ChartLayout& L = rep.chart(c);
    chartTable.insert(chartTable.end(), {float(L.x), float(L.y), float(L.page), float(L.cells),
                                         float(L.directions), L.radius, float(cells), 0.0f});
    for (int cy = 0; cy < L.cells; ++cy)
      for (int cx = 0; cx < L.cells; ++cx) {
        const manifold::Frame& f = rep.cellFrame(c, cx, cy);
        cellTable.insert(cellTable.end(), {float(f.T.x()), float(f.T.y()), float(f.T.z()),
                                           rep.cellEmpty(c, cx, cy) ? 1.0f : 0.0f, float(f.N.x()),
                                           float(f.N.y()), float(f.N.z()), 0.0f});
      }
    cells += long(L.cells) * L.cells;
  }
  // Counts and first cells travel as floats, exact below 2^24 (and so does a viewer's texture).
  if (cells >= (1L << 24) || rep.chartCount() >= (1 << 24))
    return Error{name + ": " + std::to_string(cells) + " cells in " +
                 std::to_string(rep.chartCount()) +
                 " charts: the asset's tables hold at most 2^24 of each (fewer --cells)"};
  if (cellTable.empty()) cellTable.assign(8, 0.0f);  // a buffer view is never empty
  // The frames as half floats: unit vectors to within 2^-11 (a direction off by 0.03 degrees,
  // a few thousandths of a page pixel), half the bytes of the largest table.
  std::vector<uint16_t> cellHalves(cellTable.size());
  for (size_t i = 0; i < cellTable.size(); ++i) cellHalves[i] = Imath::half(cellTable[i]).bits();
  const int chartView = buffer.addView(chartTable.data(), chartTable.size() * sizeof(float));
  const int cellView = buffer.addView(cellHalves.data(), cellHalves.size() * sizeof(uint16_t));

  nlohmann::json extension = {{"version", kExtensionVersion},
                              {"layerSize", {layerWidth, layerHeight}},
                              {"colorScale", s.colorScale},
                              {"holeColor",
                               {options.fallback.holeColour.x(), options.fallback.holeColour.y(),
                                options.fallback.holeColour.z()}},
                              {"charts", {{"bufferView", chartView}, {"count", rep.chartCount()}}},
                              {"cells", {{"bufferView", cellView}, {"count", cells}}},
                              {"attributes",
                               {{"grid01", "_ASPECT_GRID01"},
                                {"grid23", "_ASPECT_GRID23"},
                                {"chartWeights", "_ASPECT_WEIGHTS"},
                                {"chartIds", "_ASPECT_CHARTS"}}},
                              {"shader",
                               {{"vertex", std::string(shaders::shaderSource("asset.vert"))},
                                {"fragment", std::string(shaders::shaderSource("asset.frag"))}}}};
  if (wavelet)
    extension["wavelet"] = {
        {"bufferView", buffer.addView(waveletBytes.data(), waveletBytes.size())},
        {"filter", compress::waveletName(options.wavelet.wavelet)},
        {"pageCount", rep.pageCount()}};
  else
    extension["pages"] = pageTextures;

  tinygltf::Material material;
  material.name = "view-dependent";
  material.pbrMetallicRoughness.baseColorTexture.index = 0;
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  material.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  model.materials.push_back(material);
  model.extensionsUsed = {"KHR_materials_unlit", kExtensionName};

  // On the primitive, beside the material: KHR_materials_unlit wants to be a material's only
  // extension, and the data describes this primitive's vertices.
  primitive.extensions[kExtensionName] = toValue(extension);
  tinygltf::Mesh gltfMesh;
  gltfMesh.name = "surface";
  gltfMesh.primitives.push_back(primitive);
  model.meshes.push_back(gltfMesh);
  tinygltf::Node node;
  node.name = "surface";
  node.mesh = 0;
  const Vec3& origin = mesh.origin();
  if (origin != Vec3::Zero()) node.translation = {origin.x(), origin.y(), origin.z()};
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, fileType == ".glb"))
    return Error{name + ": could not serialise the asset"};
  if (!report(0.95)) return cancelled();
  const std::string bytes = stream.str();
  if (Status written = writeFileAtomically(output, bytes); !written.ok()) return written;

  s.fileBytes = bytes.size();
  s.pages = rep.pageCount();
  s.triangles = mesh.triangleCount();
  s.vertices = int(nv);
  s.charts = rep.chartCount();
  s.cells = cells;
  s.fallbackWidth = fallback->image.width;
  s.fallbackHeight = fallback->image.height;
  if (stats) *stats = s;
  report(1.0);
  return {};
}

}  // namespace aspect::asset
