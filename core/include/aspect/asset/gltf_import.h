#pragma once
// Reading an asset that exportGltf wrote (or any glTF 2.0 asset carrying the
// ASPECT_view_dependent_texture extension on its first primitive) back into what a renderer
// needs: `aspect render --asset` draws it with its own shader, so that export and import are
// checked against each other. Everything is validated: a damaged or foreign file is refused with
// the file and the problem named, never read past its buffers.

#include <filesystem>
#include <string>
#include <vector>

#include "aspect/io/image_io.h"
#include "aspect/util/expected.h"
#include "aspect/util/math.h"

namespace aspect::asset {

struct ImportedAsset {
  // Per vertex, in the mesh's own coordinates (the node's translation places it in the world).
  std::vector<float> positions;                               // 3 a vertex
  std::vector<float> grid01, grid23, chartWeights, chartIds;  // 4 a vertex; chart -1: none
  std::vector<float> uv;                                      // 2 a vertex (the fallback's)
  std::vector<uint32_t> indices;                              // 3 a triangle
  Vec3 translation = Vec3::Zero();
  std::vector<io::ImageRGBA> pages;  // linear colour / colorScale, as stored
  io::ImageRGBA fallback;            // linear
  std::vector<float> chartTable;     // 8 floats a chart (see asset.frag)
  std::vector<float> cellTable;      // 8 floats a cell
  int chartCount = 0;
  long cellCount = 0;
  int layerWidth = 0, layerHeight = 0;
  float colorScale = 1.0f;
  Vec3 holeColour = Vec3(0.5, 0.0, 0.5);
  std::string vertexShader, fragmentShader;

  size_t vertexCount() const { return positions.size() / 3; }
};

Expected<ImportedAsset> importGltf(const std::filesystem::path& path);

}  // namespace aspect::asset
