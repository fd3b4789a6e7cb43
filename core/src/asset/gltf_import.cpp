#include "aspect/asset/gltf_import.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "aspect/asset/gltf_export.h"
#include "aspect/util/input_file.h"

namespace aspect::asset {
namespace {

// Largest asset read: far past any export (the fish with PNG pages is 85 MB).
constexpr InputLimit kAssetFileLimit{4 * kGiB, "an asset"};

// Keeps tinygltf from decoding images (Aspect decodes them through OpenImageIO).
bool keepImageBytes(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                    const unsigned char*, int, void*) {
  return true;
}

struct Reader {
  const tinygltf::Model& model;
  std::string name;

  Error fail(const std::string& what) const { return Error{name + ": " + what}; }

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
  const std::string& bytes = *content;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keepImageBytes, nullptr);
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  std::string err, warn;
  const std::string folder = path.has_parent_path() ? path.parent_path().string() : ".";
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool loaded =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           unsigned(bytes.size()), folder)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()),
                                          folder);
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
    if (ext.at("version").get<int>() != kExtensionVersion)
      return r.fail(std::string(kExtensionName) + " version " +
                    std::to_string(ext.at("version").get<int>()) + " (this Aspect reads " +
                    std::to_string(kExtensionVersion) + ")");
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

    out.chartCount = ext.at("charts").at("count").get<int>();
    out.cellCount = ext.at("cells").at("count").get<long>();
    if (out.chartCount < 1 || out.cellCount < 0) return r.fail("no charts in the extension");
    for (auto [key, count, to] : {std::tuple<const char*, long, std::vector<float>*>{
                                      "charts", out.chartCount, &out.chartTable},
                                  {"cells", out.cellCount, &out.cellTable}}) {
      auto table = r.view(ext.at(key).at("bufferView").get<int>(), key);
      if (!table) return table.error();
      const size_t need = size_t(count) * 8 * sizeof(float);
      if (size_t(count) > table->size() / (8 * sizeof(float)))
        return r.fail(std::string(key) + ": the buffer view is too short for its count");
      to->resize(size_t(count) * 8);
      std::memcpy(to->data(), table->data(), need);
      for (float f : *to)
        if (!std::isfinite(f)) return r.fail(std::string(key) + ": not a finite number");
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
    out.layerWidth = ext.at("layerSize").at(0).get<int>();
    out.layerHeight = ext.at("layerSize").at(1).get<int>();
    out.vertexShader = ext.at("shader").at("vertex").get<std::string>();
    out.fragmentShader = ext.at("shader").at("fragment").get<std::string>();

    auto imageOfTexture = [&](int texture, const std::string& what) -> Expected<io::ImageRGBA> {
      if (texture < 0 || texture >= int(model.textures.size()))
        return r.fail(what + ": no texture " + std::to_string(texture));
      const int source = model.textures[size_t(texture)].source;
      if (source < 0 || source >= int(model.images.size()))
        return r.fail(what + ": the texture has no image");
      const tinygltf::Image& image = model.images[size_t(source)];
      if (image.bufferView < 0) return r.fail(what + ": the image is not embedded");
      auto data = r.view(image.bufferView, what);
      if (!data) return data.error();
      return io::decodeImage(*data, name + " (" + what + ")");
    };
    const nlohmann::json& pages = ext.at("pages");
    for (size_t p = 0; p < pages.size(); ++p) {
      auto page = imageOfTexture(pages[p].at("index").get<int>(), "page " + std::to_string(p));
      if (!page) return page.error();
      if (page->width > out.layerWidth || page->height > out.layerHeight)
        return r.fail("page " + std::to_string(p) + " is larger than layerSize");
      out.pages.push_back(std::move(*page));
    }
    if (out.pages.empty()) return r.fail("the extension has no pages");
    if (model.materials.empty() ||
        model.materials[0].pbrMetallicRoughness.baseColorTexture.index < 0)
      return r.fail("the asset has no base colour texture");
    auto fallback = imageOfTexture(model.materials[0].pbrMetallicRoughness.baseColorTexture.index,
                                   "base colour");
    if (!fallback) return fallback.error();
    out.fallback = std::move(*fallback);
  } catch (const nlohmann::json::exception& e) {
    return r.fail(std::string(kExtensionName) + " is malformed: " + e.what());
  }

  // The tables against each other and the pages: what the shader reads stays in range.
  for (int c = 0; c < out.chartCount; ++c) {
    const float* t = out.chartTable.data() + size_t(c) * 8;
    const int n = int(t[3]), m = int(t[4]), page = int(t[2]);
    if (n == 0) continue;
    const std::string where = "chart " + std::to_string(c) + ": ";
    if (n < 0 || n > 1024 || m < 1 || m > 1024 || !(t[5] >= 1.0f && t[5] <= 4.0f))
      return r.fail(where + "cells, directions or radius out of range");
    if (page < 0 || page >= int(out.pages.size()) || t[0] < 0 || t[1] < 0 ||
        long(t[0]) + long(n) * m > out.pages[size_t(page)].width ||
        long(t[1]) + long(n) * m > out.pages[size_t(page)].height)
      return r.fail(where + "its tile lies outside its page");
    if (t[6] < 0 || long(t[6]) + long(n) * n > out.cellCount)
      return r.fail(where + "its cells run past the cell table");
  }
  if (!model.nodes.empty() && model.nodes[0].translation.size() == 3)
    out.translation = Vec3(model.nodes[0].translation[0], model.nodes[0].translation[1],
                           model.nodes[0].translation[2]);
  if (!out.translation.allFinite()) return r.fail("the node's translation is not finite");
  return out;
}

}  // namespace aspect::asset
