#include "aspect/asset/gltf_import.h"

#include <Imath/half.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "aspect/asset/gltf_export.h"
#include "aspect/compress/wavelet_representation.h"
#include "aspect/util/input_file.h"

namespace aspect::asset {
namespace {

// Largest asset read: far past any export (the fish with PNG pages is 85 MB), and under a .glb's
// 32-bit length.
constexpr InputLimit kAssetFileLimit{2 * kGiB, "an asset"};
// Deepest nesting of JSON arrays and objects accepted: tinygltf turns extras and extensions into
// trees recursively, so a file of nothing but brackets would overflow the stack. Aspect's own
// assets nest 6 deep.
constexpr int kMaxJsonDepth = 64;
// Most atlas pages (GL's array textures have at least 256 layers, most 2048).
constexpr size_t kMaxPages = 2048;
// Largest texture side accepted (GL's limit on llvmpipe and most GPUs).
constexpr int kMaxTextureSide = 16384;

// Keeps tinygltf from decoding images (Aspect decodes them through OpenImageIO).
bool keepImageBytes(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                    const unsigned char*, int, void*) {
  return true;
}

// Assets are self-contained: tinygltf is not to open any file a URI names (a FIFO would block
// it, a huge file would be read without limit).
bool anyFileExists(const std::string&, void*) {
  return true;  // so that tinygltf asks to read it, and is told why not
}
std::string sameName(const std::string& path, void*) {
  return path;
}
bool refuseExternalRead(std::vector<unsigned char>*, std::string* err, const std::string& file,
                        void*) {
  if (err) *err = "refers to an external file (" + file + "); Aspect's assets embed everything";
  return false;
}
bool refuseWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// The deepest nesting of arrays and objects in JSON text (strings skipped).
int jsonDepth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

uint32_t little32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;  // glTF is little-endian, as is every machine Aspect builds on
}

// A .glb's framing, checked before tinygltf reads it (it trusts the chunk lengths too far): the
// header's length is the file's, the JSON chunk and the optional BIN chunk, headers included,
// lie inside it. Says what is wrong, or nothing; `json` is the JSON chunk.
std::optional<std::string> glbProblem(const std::string& bytes, std::string_view* json) {
  if (bytes.size() < 20) return "a .glb shorter than its headers";
  if (little32(bytes, 4) != 2) return "a .glb of version " + std::to_string(little32(bytes, 4));
  if (little32(bytes, 8) != bytes.size())
    return "its header says " + std::to_string(little32(bytes, 8)) + " bytes, the file has " +
           std::to_string(bytes.size()) + " (truncated?)";
  const size_t jsonLength = little32(bytes, 12);
  if (little32(bytes, 16) != 0x4E4F534Au) return "its first chunk is not JSON";
  if (jsonLength > bytes.size() - 20) return "its JSON chunk runs past the file";
  *json = std::string_view(bytes).substr(20, jsonLength);
  const size_t bin = 20 + ((jsonLength + 3) & ~size_t(3));
  if (bin >= bytes.size()) return std::nullopt;
  if (bytes.size() - bin < 8) return "a chunk header runs past the file";
  const size_t binLength = little32(bytes, bin);
  if (binLength > bytes.size() - bin - 8) return "its binary chunk runs past the file";
  return std::nullopt;
}

struct Reader {
  const tinygltf::Model& model;
  std::string name;

  Error fail(const std::string& what) const { return Error{name + ": " + what}; }

  // A JSON number that is an integer in [lo, hi], or an error naming `what`.
  Expected<long> integer(const nlohmann::json& j, const std::string& what, long lo, long hi) const {
    if (!j.is_number()) return fail(what + " must be a number");
    const double v = j.get<double>();
    if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v))
      return fail(what + " must be a whole number from " + std::to_string(lo) + " to " +
                  std::to_string(hi));
    return long(v);
  }

  // The bytes of buffer view `index`, checked against its buffer.
  Expected<std::string_view> view(int index, const std::string& what) const {
    if (index < 0 || index >= int(model.bufferViews.size()))
      return fail(what + ": no buffer view " + std::to_string(index));
    const tinygltf::BufferView& v = model.bufferViews[size_t(index)];
    if (v.buffer < 0 || v.buffer >= int(model.buffers.size()))
      return fail(what + ": buffer view " + std::to_string(index) + " has no buffer");
    const std::vector<unsigned char>& data = model.buffers[size_t(v.buffer)].data;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      return fail(what + ": buffer view " + std::to_string(index) + " runs past its buffer");
    return std::string_view(reinterpret_cast<const char*>(data.data()) + v.byteOffset,
                            v.byteLength);
  }

  // An accessor's elements as floats, `width` components each (float components only).
  Expected<std::vector<float>> floats(int index, int width, const std::string& what) const {
    if (index < 0 || index >= int(model.accessors.size()))
      return fail(what + ": no accessor " + std::to_string(index));
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
        tinygltf::GetNumComponentsInType(uint32_t(a.type)) != width || a.sparse.isSparse)
      return fail(what + ": expected " + std::to_string(width) + " floats an element");
    auto bytes = view(a.bufferView, what);
    if (!bytes) return bytes.error();
    const tinygltf::BufferView& v = model.bufferViews[size_t(a.bufferView)];
    const size_t element = sizeof(float) * size_t(width);
    const size_t stride = v.byteStride ? v.byteStride : element;
    if (stride < element || a.byteOffset > bytes->size() ||
        (a.count > 0 && (a.count - 1) > (bytes->size() - a.byteOffset - element) / stride) ||
        (a.count > 0 && bytes->size() - a.byteOffset < element))
      return fail(what + ": accessor " + std::to_string(index) + " runs past its buffer view");
    std::vector<float> out(a.count * size_t(width));
    for (size_t i = 0; i < a.count; ++i)
      std::memcpy(out.data() + i * size_t(width), bytes->data() + a.byteOffset + i * stride,
                  element);
    for (float f : out)
      if (!std::isfinite(f)) return fail(what + ": not a finite number");
    return out;
  }

  Expected<std::vector<uint32_t>> indices(int index) const {
    const std::string what = "indices";
    if (index < 0 || index >= int(model.accessors.size())) return fail("the mesh has no indices");
    const tinygltf::Accessor& a = model.accessors[size_t(index)];
    const int size = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT     ? 4
                     : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                     : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                                 : 0;
    if (size == 0 || a.type != TINYGLTF_TYPE_SCALAR || a.sparse.isSparse)
      return fail("indices: expected unsigned integer scalars");
    auto bytes = view(a.bufferView, what);
    if (!bytes) return bytes.error();
    if (a.byteOffset > bytes->size() || a.count > (bytes->size() - a.byteOffset) / size_t(size))
      return fail("indices run past their buffer view");
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      uint32_t v = 0;
      std::memcpy(&v, bytes->data() + a.byteOffset + i * size_t(size), size_t(size));
      out[i] = v;
    }
    return out;
  }
};

}  // namespace

Expected<ImportedAsset> importGltf(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto content = readInputFile(path, kAssetFileLimit);
  if (!content) return content.error();
  std::string& bytes = *content;
  const size_t size = bytes.size();
  const bool binary = size >= 4 && bytes.compare(0, 4, "glTF") == 0;
  std::string_view json = bytes;
  if (binary)
    if (auto problem = glbProblem(bytes, &json))
      return Error{name + ": not a readable glTF asset: " + *problem};
  if (jsonDepth(json) > kMaxJsonDepth)
    return Error{name + ": not a readable glTF asset: its JSON nests deeper than " +
                 std::to_string(kMaxJsonDepth) + " levels"};
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keepImageBytes, nullptr);
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  loader.SetFsCallbacks({anyFileExists, sameName, refuseExternalRead, refuseWrite, nullptr});
  std::string err, warn;
  bool loaded = false;
  bytes.append(16, '\0');  // slack past the end, whatever a reader's arithmetic does
  try {
    loaded =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             unsigned(size), "")
               : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(size), "");
  } catch (const std::exception& e) {  // tinygltf's own checks throw on some damage
    loaded = false;
    err = e.what();
  }
  if (!loaded) {
    std::string reason = err.empty() ? "not a glTF 2.0 asset" : err;
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    std::replace(reason.begin(), reason.end(), '\n', ';');
    return Error{name + ": not a readable glTF asset: " + reason};
  }
  const Reader r{model, name};
  if (model.meshes.empty() || model.meshes[0].primitives.empty())
    return r.fail("the asset has no mesh");
  const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
  if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1)
    return r.fail("the mesh is not made of triangles");
  nlohmann::json ext;
  try {
    const nlohmann::json all = nlohmann::json::parse(primitive.extensions_json_string.empty()
                                                         ? std::string("{}")
                                                         : primitive.extensions_json_string);
    if (!all.contains(kExtensionName))
      return r.fail(std::string("the mesh has no ") + kExtensionName +
                    " extension (not an asset Aspect exported)");
    ext = all.at(kExtensionName);
  } catch (const nlohmann::json::exception& e) {
    return r.fail(std::string("the extension cannot be read: ") + e.what());
  }

  ImportedAsset out;
  try {
    auto version = r.integer(ext.at("version"), "the extension's version", 0, 1 << 30);
    if (!version) return version.error();
    if (*version != kExtensionVersion && *version != 1)
      return r.fail(std::string(kExtensionName) + " version " + std::to_string(*version) +
                    " (this Aspect reads 1 to " + std::to_string(kExtensionVersion) + ")");
    // Version 1 stored the cell frames as floats, version 2 as half floats.
    const bool halfCells = *version >= 2;
    const nlohmann::json& attributes = ext.at("attributes");
    auto attribute = [&](const std::string& semantic, int width, std::vector<float>& to) -> Status {
      const auto it = primitive.attributes.find(semantic);
      if (it == primitive.attributes.end()) return r.fail("the mesh has no " + semantic);
      auto values = r.floats(it->second, width, semantic);
      if (!values) return values.error();
      to = std::move(*values);
      return {};
    };
    for (auto [semantic, width, to] :
         {std::tuple<std::string, int, std::vector<float>*>{"POSITION", 3, &out.positions},
          {"TEXCOORD_0", 2, &out.uv},
          {attributes.at("grid01").get<std::string>(), 4, &out.grid01},
          {attributes.at("grid23").get<std::string>(), 4, &out.grid23},
          {attributes.at("chartWeights").get<std::string>(), 4, &out.chartWeights},
          {attributes.at("chartIds").get<std::string>(), 4, &out.chartIds}})
      if (Status s = attribute(semantic, width, *to); !s.ok()) return s.error();
    const size_t nv = out.vertexCount();
    for (const std::vector<float>* a :
         {&out.uv, &out.grid01, &out.grid23, &out.chartWeights, &out.chartIds})
      if (a->size() / (a == &out.uv ? 2 : 4) != nv)
        return r.fail("the mesh's attributes have different vertex counts");
    auto indices = r.indices(primitive.indices);
    if (!indices) return indices.error();
    out.indices = std::move(*indices);
    if (out.indices.empty() || out.indices.size() % 3 != 0)
      return r.fail("the mesh's indices do not make whole triangles");
    for (uint32_t i : out.indices)
      if (i >= nv) return r.fail("an index points past the mesh's vertices");

    // Counts and indices travel as floats in the tables (exact below 2^24).
    constexpr long kMaxIndex = 1L << 24;
    auto charts = r.integer(ext.at("charts").at("count"), "the chart count", 1, kMaxIndex);
    if (!charts) return charts.error();
    auto cells = r.integer(ext.at("cells").at("count"), "the cell count", 0, kMaxIndex);
    if (!cells) return cells.error();
    out.chartCount = int(*charts);
    out.cellCount = *cells;
    for (auto [key, count, to] : {std::tuple<const char*, long, std::vector<float>*>{
                                      "charts", out.chartCount, &out.chartTable},
                                  {"cells", out.cellCount, &out.cellTable}}) {
      auto index =
          r.integer(ext.at(key).at("bufferView"), std::string(key) + "'s buffer view", 0, 1 << 30);
      if (!index) return index.error();
      auto table = r.view(int(*index), key);
      if (!table) return table.error();
      const bool halves = halfCells && to == &out.cellTable;
      const size_t entryBytes = 8 * (halves ? sizeof(uint16_t) : sizeof(float));
      if (size_t(count) > table->size() / entryBytes)
        return r.fail(std::string(key) + ": the buffer view is too short for its count");
      to->resize(size_t(count) * 8);
      if (count > 0 && !halves) std::memcpy(to->data(), table->data(), to->size() * sizeof(float));
      for (size_t i = 0; halves && i < to->size(); ++i) {
        uint16_t bits;
        std::memcpy(&bits, table->data() + i * sizeof(bits), sizeof(bits));
        Imath::half h;
        h.setBits(bits);
        (*to)[i] = float(h);
      }
      for (float f : *to)
        if (!(std::abs(f) <= float(kMaxIndex)))
          return r.fail(std::string(key) + ": a value that is not finite or is past 2^24");
    }
    for (float c : out.chartIds)
      if (c != -1.0f && !(c >= 0.0f && c < float(out.chartCount) && c == std::floor(c)))
        return r.fail("a vertex names a chart that is not in the extension's table");

    out.colorScale = ext.at("colorScale").get<float>();
    if (!(out.colorScale > 0.0f) || !std::isfinite(out.colorScale))
      return r.fail("colorScale must be a positive number");
    const nlohmann::json& hole = ext.at("holeColor");
    out.holeColour =
        Vec3(hole.at(0).get<double>(), hole.at(1).get<double>(), hole.at(2).get<double>());
    auto layerWidth = r.integer(ext.at("layerSize").at(0), "layerSize", 1, kMaxTextureSide);
    if (!layerWidth) return layerWidth.error();
    auto layerHeight = r.integer(ext.at("layerSize").at(1), "layerSize", 1, kMaxTextureSide);
    if (!layerHeight) return layerHeight.error();
    out.layerWidth = int(*layerWidth);
    out.layerHeight = int(*layerHeight);
    out.vertexShader = ext.at("shader").at("vertex").get<std::string>();
    out.fragmentShader = ext.at("shader").at("fragment").get<std::string>();

    // Each image is decoded once at most: a small file naming one large image many times
    // would otherwise take memory without bound.
    std::vector<uint8_t> decoded(model.images.size(), 0);
    auto imageOfTexture = [&](long texture, const std::string& what) -> Expected<io::ImageRGBA> {
      if (texture < 0 || texture >= long(model.textures.size()))
        return r.fail(what + ": no texture " + std::to_string(texture));
      const int source = model.textures[size_t(texture)].source;
      if (source < 0 || source >= int(model.images.size()))
        return r.fail(what + ": the texture has no image");
      if (decoded[size_t(source)]++) return r.fail(what + ": its image is used twice");
      const tinygltf::Image& image = model.images[size_t(source)];
      if (image.bufferView < 0) return r.fail(what + ": the image is not embedded");
      auto data = r.view(image.bufferView, what);
      if (!data) return data.error();
      return io::decodeImage(*data, name + " (" + what + ")");
    };
    if (ext.contains("wavelet") == ext.contains("pages"))
      return r.fail("the extension must carry its pages as either pages or wavelet");
    if (ext.contains("wavelet")) {
      // The pages as the wavelet's stored form: decoded here, checked against the chart table
      // below like image pages, and kept as images would be (linear colour / colorScale).
      auto index =
          r.integer(ext.at("wavelet").at("bufferView"), "the wavelet's buffer view", 0, 1 << 30);
      if (!index) return index.error();
      auto data = r.view(int(*index), "the wavelet");
      if (!data) return data.error();
      auto pageCount = r.integer(ext.at("wavelet").at("pageCount"), "the wavelet's page count", 1,
                                 long(kMaxPages));
      if (!pageCount) return pageCount.error();
      // Pages past the extension's own counts are refused before anything is decoded.
      compress::WaveletRepresentation::PageLimits limits;
      limits.pages = int(*pageCount);
      limits.width = out.layerWidth;
      limits.height = out.layerHeight;
      auto waveletPages = compress::WaveletRepresentation::decodePages(
          *data, out.chartCount, name + " (its wavelet)", limits);
      if (!waveletPages) return waveletPages.error();
      const compress::WaveletRepresentation::Pages* stored = &*waveletPages;
      if (long(stored->pageSizes.size()) != *pageCount)
        return r.fail("the wavelet holds " + std::to_string(stored->pageSizes.size()) +
                      " pages, not its pageCount " + std::to_string(*pageCount));
      for (size_t c = 0; c < stored->charts.size(); ++c) {
        const compress::ChartLayout& L = stored->charts[c];
        const float* t = out.chartTable.data() + c * 8;
        const bool same = L.cells == 0 ? t[3] == 0.0f
                                       : t[0] == float(L.x) && t[1] == float(L.y) &&
                                             t[2] == float(L.page) && t[3] == float(L.cells) &&
                                             t[4] == float(L.directions) && t[5] == L.radius;
        if (!same)
          return r.fail("chart " + std::to_string(c) +
                        ": the wavelet's layout differs from the chart table");
      }
      for (size_t p = 0; p < stored->pages.size(); ++p) {
        const auto [width, height] = stored->pageSizes[p];
        if (width > out.layerWidth || height > out.layerHeight)
          return r.fail("page " + std::to_string(p) + " is larger than layerSize");
        io::ImageRGBA page(width, height);
        const std::vector<float>& rgb = stored->pages[p];
        for (size_t i = 0; i < size_t(width) * height; ++i) {
          for (int ch = 0; ch < 3; ++ch)
            page.pixels[i * 4 + ch] = std::min(rgb[i * 3 + ch] / out.colorScale, 1.0f);
          page.pixels[i * 4 + 3] = 1.0f;
        }
        out.pages.push_back(std::move(page));
      }
    }
    const nlohmann::json& pages = ext.contains("pages") ? ext.at("pages") : nlohmann::json();
    if (ext.contains("pages") && (!pages.is_array() || pages.empty() || pages.size() > kMaxPages))
      return r.fail("the extension's pages must be 1 to " + std::to_string(kMaxPages) +
                    " textures");
    for (size_t p = 0; p < (pages.is_array() ? pages.size() : 0); ++p) {
      const std::string what = "page " + std::to_string(p);
      auto texture = r.integer(pages[p].at("index"), what + "'s texture", 0, 1 << 30);
      if (!texture) return texture.error();
      auto page = imageOfTexture(*texture, what);
      if (!page) return page.error();
      if (page->width > out.layerWidth || page->height > out.layerHeight)
        return r.fail(what + " is larger than layerSize");
      out.pages.push_back(std::move(*page));
    }
    if (model.materials.empty() ||
        model.materials[0].pbrMetallicRoughness.baseColorTexture.index < 0)
      return r.fail("the asset has no base colour texture");
    auto fallback = imageOfTexture(model.materials[0].pbrMetallicRoughness.baseColorTexture.index,
                                   "base colour");
    if (!fallback) return fallback.error();
    if (fallback->width > kMaxTextureSide || fallback->height > kMaxTextureSide)
      return r.fail("the base colour texture is larger than " + std::to_string(kMaxTextureSide));
    out.fallback = std::move(*fallback);
  } catch (const nlohmann::json::exception& e) {
    return r.fail(std::string(kExtensionName) + " is malformed: " + e.what());
  }

  // The tables against each other and the pages: what the shader reads stays in range. (Every
  // table value is finite and within 2^24 of 0, checked above, so the conversions are exact.)
  if (!std::isfinite(out.colorScale) || !out.holeColour.allFinite())
    return r.fail("colorScale and holeColor must be finite");
  for (int c = 0; c < out.chartCount; ++c) {
    const float* t = out.chartTable.data() + size_t(c) * 8;
    const std::string where = "chart " + std::to_string(c) + ": ";
    for (int k : {0, 1, 2, 3, 4, 6})
      if (t[k] != std::floor(t[k])) return r.fail(where + "a table entry is not a whole number");
    const long n = long(t[3]), m = long(t[4]), page = long(t[2]);
    if (n == 0) continue;
    if (n < 0 || n > 1024 || m < 1 || m > 1024 || !(t[5] >= 1.0f && t[5] <= 4.0f))
      return r.fail(where + "cells, directions or radius out of range");
    if (page < 0 || page >= long(out.pages.size()) || t[0] < 0 || t[1] < 0 ||
        long(t[0]) + n * m > out.pages[size_t(page)].width ||
        long(t[1]) + n * m > out.pages[size_t(page)].height)
      return r.fail(where + "its tile lies outside its page");
    if (t[6] < 0 || long(t[6]) + n * n > out.cellCount)
      return r.fail(where + "its cells run past the cell table");
  }

  if (!model.nodes.empty() && model.nodes[0].translation.size() == 3)
    out.translation = Vec3(model.nodes[0].translation[0], model.nodes[0].translation[1],
                           model.nodes[0].translation[2]);
  if (!out.translation.allFinite()) return r.fail("the node's translation is not finite");
  return out;
}

}  // namespace aspect::asset
